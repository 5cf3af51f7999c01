#pragma once
// Register reuse for built programs (template_program.cpp).
//
// The builder gives every template node of a program its own register, so a program
// of n nodes writes n values of the value file, 24 bytes each: the realisation of
// metallic_roughness's Surface touched 44 registers (17 cache lines), where 13 do.
// A rewrite starts with those lines cold (the caller's work between rewrites evicts
// them), so each one cost a miss. This pass renames the registers of one program so
// that two whose live ranges do not overlap share one.
//
// A register's live range is the span of instruction positions from its first access
// to its last (either a read or a write); the program's result counts as read at the
// end. Every jump of a program goes forward (a select's branch and jump, a zero
// scale's skip), so along any run the positions only grow: a register whose range
// ends before another's begins is done with before the other is first touched.
// Ranges are closed, so an instruction's destination never shares a register with
// one of its own operands (a fold writes its destination lane by lane and may leave
// the rest to run_call, which reads the operands again).
#include <cstdint>
#include <span>

#include "rewrite/rule_set.h"

namespace cl::rw::detail {

// Renames the registers of `code` (operands in bank form, rule_set.h; dst a register
// index) and of the closure arguments in `pargs` that its Closure instructions read,
// and *result when given (a program whose result is read after it runs). `nregs` is
// the number of registers the code uses now; returns the number it uses after.
uint32_t reuse_registers(std::span<PInstr> code, std::span<uint32_t> pargs, uint16_t* result, uint32_t nregs);

}  // namespace cl::rw::detail
