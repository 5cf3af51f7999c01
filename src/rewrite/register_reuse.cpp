#include "rewrite/register_reuse.h"

#include <algorithm>
#include <vector>

namespace cl::rw::detail {

namespace {

constexpr uint32_t kIndexMask = (1u << kOperandIndexBits) - 1;

bool is_register(uint32_t operand) { return (operand >> kOperandIndexBits) == kOperandRegister; }

// Calls f on every register field of `in` (dst, register operands, register closure
// arguments), each once, and stores what f returns in its place.
template <class F>
void map_registers(PInstr& in, std::span<uint32_t> pargs, F&& f) {
    auto operand = [&](uint16_t& x) {
        if (is_register(x)) x = uint16_t(f(x));
    };
    auto arg = [&](uint32_t& a) {
        if (!(a & kPArgConst) && is_register(a)) a = f(a & kIndexMask);
    };
    switch (in.op) {
        case POp::Jump: case POp::End: return;  // no register
        case POp::StoreSlot: case POp::StoreField: case POp::Guard: operand(in.src[0]); return;  // no dst
        case POp::Option: case POp::Global: case POp::Walk: case POp::NullClosure: break;
        case POp::Branch: case POp::Convert: case POp::Move: case POp::ScaleBegin: case POp::ScaleEnd:
            operand(in.src[0]);  // Branch: src[1] is a select; ScaleEnd also reads its dst
            break;
        case POp::Same: case POp::AddClosures: case POp::LayerClosures:
            operand(in.src[0]);
            operand(in.src[1]);
            break;
        case POp::Term: {
            uint32_t a = uint32_t(in.a);
            arg(a);
            in.a = int32_t(a);
            break;
        }
        case POp::Closure: {
            const uint32_t at = uint32_t(in.src[0]) | uint32_t(in.src[1]) << 16;
            for (uint32_t& a : pargs.subspan(at, in.n)) arg(a);
            break;
        }
        default:  // Call and the folds: n operands
            for (uint8_t i = 0; i < in.n; ++i) operand(in.src[i]);
            break;
    }
    in.dst = uint16_t(f(in.dst));
}

}  // namespace

uint32_t reuse_registers(std::span<PInstr> code, std::span<uint32_t> pargs, uint16_t* result, uint32_t nregs) {
    if (nregs == 0) return 0;
    // The live range of each register: its first and last access.
    constexpr uint32_t kUnused = ~0u;
    std::vector<uint32_t> first(nregs, kUnused), last(nregs, 0);
    auto touch = [&](uint32_t r, uint32_t at) {
        if (first[r] == kUnused) first[r] = at;
        last[r] = at;
    };
    for (uint32_t i = 0; i < code.size(); ++i)
        map_registers(code[i], pargs, [&](uint32_t r) {
            touch(r, i);
            return r;
        });
    if (result && is_register(*result)) touch(*result, uint32_t(code.size()));
    // Registers in order of first access (positions only grow, so that is register
    // creation order at each position), each to the lowest one free by then.
    std::vector<uint32_t> order;
    for (uint32_t r = 0; r < nregs; ++r)
        if (first[r] != kUnused) order.push_back(r);
    std::stable_sort(order.begin(), order.end(), [&](uint32_t a, uint32_t b) { return first[a] < first[b]; });
    std::vector<uint32_t> to(nregs, 0), busy_until;  // busy_until: per new register
    for (uint32_t r : order) {
        uint32_t n = 0;
        while (n < busy_until.size() && busy_until[n] >= first[r]) ++n;
        if (n == busy_until.size()) busy_until.push_back(0);
        busy_until[n] = last[r];
        to[r] = n;
    }
    for (PInstr& in : code) map_registers(in, pargs, [&](uint32_t r) { return to[r]; });
    if (result && is_register(*result)) *result = uint16_t(to[*result]);
    return uint32_t(busy_until.size());
}

}  // namespace cl::rw::detail
