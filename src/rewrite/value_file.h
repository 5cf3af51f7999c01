#pragma once
// Operands of built programs as offsets into the evaluator's value file (rule_set.h).
//
// relocate() (template_program.cpp) stores every operand, dst and realisation argument
// as the value's offset in 8-byte words, not its index: a Val is 24 bytes, so reading
// file[index] costs a multiply by 3 (one lea) before the scaled load, and the
// evaluator reads about two operands per instruction. With the offset, the read is one
// scaled load. 16-bit operands then reach 0xffff / 3 values (file_fits).
#include <cstddef>
#include <cstdint>

#include "rewrite/rule_set.h"

namespace cl::rw {

constexpr uint32_t kFileWord = 8;
constexpr uint32_t kValWords = sizeof(Val) / kFileWord;
static_assert(sizeof(Val) % kFileWord == 0, "a Val must be a whole number of file words");

// The operand of the value at `index` of the file, and back.
constexpr uint16_t file_offset(uint32_t index) { return uint16_t(index * kValWords); }
constexpr uint32_t file_index(uint16_t offset) { return offset / kValWords; }
// Whether a file of `size` values has an operand for each of them.
constexpr bool file_fits(size_t size) { return size * kValWords <= 0xffff; }

// The value at operand x of the file that starts at `file`.
inline Val& file_at(Val* file, uint16_t x) {
    return *reinterpret_cast<Val*>(reinterpret_cast<std::byte*>(file) + size_t(x) * kFileWord);
}
inline const Val& file_at(const Val* file, uint16_t x) {
    return *reinterpret_cast<const Val*>(reinterpret_cast<const std::byte*>(file) + size_t(x) * kFileWord);
}

}  // namespace cl::rw
