// Register reuse of built programs (register_reuse.h): registers whose live ranges do
// not overlap share one, an instruction's destination never shares with its own
// operands, and closure arguments and a program's result are renamed with the code.
// That the renamed programs compute what the walk computes, term for term, is checked
// by test_realise_programs, test_template_optimise and test_value_file.
#include <catch2/catch.hpp>

#include <algorithm>
#include <vector>

#include "fast_path_check.h"
#include "rewrite/register_reuse.h"
#include "rewrite/value_file.h"

using namespace cl;
using namespace cl::rw;
using namespace cl::rw::detail;
using namespace cl::rw::test;

namespace {

constexpr uint16_t reg(uint32_t i) { return operand(kOperandRegister, i); }
constexpr uint16_t constant(uint32_t i) { return operand(kOperandConst, i); }

PInstr instr(POp op, uint16_t dst, std::initializer_list<uint16_t> src) {
    PInstr in;
    in.op = op;
    in.dst = dst;
    in.n = uint8_t(src.size());
    std::copy(src.begin(), src.end(), in.src);
    return in;
}

}  // namespace

TEST_CASE("registers live at different times share one; an instruction's operands are never its destination") {
    // r0 = k0 + k1; r1 = r0 * k0; r2 = k0 - k1; r3 = r1 + r2; field 0 = r3.
    std::vector<PInstr> code = {instr(POp::Add, 0, {constant(0), constant(1)}), instr(POp::Mul, 1, {reg(0), constant(0)}),
                                instr(POp::Sub, 2, {constant(0), constant(1)}), instr(POp::Add, 3, {reg(1), reg(2)}),
                                instr(POp::StoreField, 0, {reg(3)})};
    REQUIRE(reuse_registers(code, {}, nullptr, 4) == 3);
    // r0 ends where r1 starts: both are read or written by the Mul, so they differ.
    // r2 starts after r0's last use and takes its register; r3 is written by the Add
    // that reads r1 and r2, so it gets a third one.
    CHECK(code[0].dst == 0);
    CHECK(code[1].src[0] == reg(0));
    CHECK(code[1].dst == 1);
    CHECK(code[2].dst == 0);
    CHECK(code[3].src[0] == reg(1));
    CHECK(code[3].src[1] == reg(0));
    CHECK(code[3].dst == 2);
    CHECK(code[4].src[0] == reg(2));
    // Constants and what has no register stay as they were.
    CHECK(code[0].src[0] == constant(0));
    CHECK(code[0].src[1] == constant(1));
    CHECK(code[4].dst == 0);
}

TEST_CASE("register reuse renames closure arguments and the result, and keeps what is live at the end") {
    // r0 = term of k0; r1 = k1 * k1; r2 = closure(r0, r1, "str"); r3 = null; r4 = r2 + r3 (result).
    std::vector<PInstr> code = {instr(POp::Term, 0, {}), instr(POp::Mul, 1, {constant(1), constant(1)}),
                                instr(POp::Closure, 2, {}), instr(POp::NullClosure, 3, {}),
                                instr(POp::AddClosures, 4, {reg(2), reg(3)})};
    code[0].a = int32_t(constant(0));
    code[0].n = 0;
    code[1].n = 2;
    code[2].n = 3;
    code[2].src[0] = 1;  // the closure's arguments start at pargs[1]
    code[2].src[1] = 0;
    code[3].n = 0;
    code[4].n = 0;
    std::vector<uint32_t> pargs = {reg(7), reg(0), reg(1), kPArgConst | 5u};
    uint16_t result = reg(4);
    REQUIRE(reuse_registers(code, pargs, &result, 5) == 3);
    // r0 and r1 die at the closure, which writes r2: three at once. r3 is written after
    // them and takes r0's register, r4 after r2 and r3, so it takes r1's.
    CHECK(code[0].dst == 0);
    CHECK(code[0].a == int32_t(constant(0)));
    CHECK(code[1].dst == 1);
    CHECK(code[2].dst == 2);
    CHECK(pargs[1] == reg(0));
    CHECK(pargs[2] == reg(1));
    CHECK(pargs[3] == (kPArgConst | 5u));
    CHECK(pargs[0] == reg(7));  // another program's argument: not this one's
    CHECK(code[3].dst == 0);
    CHECK(code[4].src[0] == reg(2));
    CHECK(code[4].src[1] == reg(0));
    CHECK(code[4].dst == 1);
    CHECK(result == reg(1));

    // Without the result counted as read at the end, nothing would keep r4 apart
    // from what comes after: with it, r4 is live to the end.
    std::vector<PInstr> tail = {instr(POp::NullClosure, 0, {}), instr(POp::NullClosure, 1, {})};
    uint16_t first = reg(0);
    REQUIRE(reuse_registers(tail, {}, &first, 2) == 2);
    CHECK(tail[1].dst == 1);
    CHECK(first == reg(0));
}

TEST_CASE("the shipped rule sets' programs use few registers, none an operand of its own instruction") {
    SourceManager sm;
    Diagnostics diag(sm);
    for (const char* name : kShippedTargets) {
        INFO(name);
        auto rs = shipped_rule_set(name, sm, diag);
        // One register per template node needed up to 126 (metallic_roughness);
        // at most this many values of a program are live at once.
        CHECK(rs->pregisters > 0);
        CHECK(rs->pregisters <= 16);
        for (const PInstr& in : rs->pcode) {
            const uint8_t n = in.op == POp::Same || in.op == POp::AddClosures || in.op == POp::LayerClosures ? 2
                              : in.op == POp::Convert || in.op == POp::Move || in.op == POp::ScaleBegin      ? 1
                              : in.op >= POp::Add && in.op <= POp::MixT                                     ? in.n
                                                                                                            : 0;
            for (uint8_t i = 0; i < n; ++i)
                if (file_index(in.src[i]) < rs->pregisters) CHECK(in.src[i] != in.dst);
        }
    }
}
