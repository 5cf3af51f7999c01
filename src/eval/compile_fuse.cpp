// Program::compile, the last passes: peephole fusions over the instruction list (each
// keeps the roundings of the unfused operations) and register allocation.
#include <algorithm>

#include "eval/compiler.h"

namespace cl::eval::detail {

Compiler::UseCounts Compiler::count_uses() const {
    UseCounts u{std::vector<uint32_t>(vregs_.size(), 0), std::vector<int64_t>(vregs_.size(), -1)};
    for (size_t k = 0; k < code_.size(); ++k) {
        for (uint32_t s : code_[k].s) ++u.uses[s];
        for (uint32_t d : code_[k].d)
            if (d != 0) u.producer[d] = int64_t(k);
    }
    return u;
}

// The instruction writing x when x is a temporary read exactly once, so that a fusion
// may absorb it into its one reader; -1 otherwise.
int64_t Compiler::sole_use_producer(const UseCounts& u, uint32_t x) const {
    return vregs_[x].kind == VKind::Temp && u.uses[x] == 1 ? u.producer[x] : -1;
}

// Removes the instructions a fusion absorbed, keeping the order of the rest.
void Compiler::drop_dead(const std::vector<uint8_t>& dead) {
    std::vector<Instr> kept;
    kept.reserve(code_.size());
    for (size_t k = 0; k < code_.size(); ++k)
        if (!dead[k]) kept.push_back(code_[k]);
    code_ = std::move(kept);
}

// Add(Mul(a, b), c) -> MulAdd(a, b, c) when the product has no other use. Float
// addition commutes exactly, so Add(c, Mul(a, b)) fuses too. Registers are still
// virtual and written once, so a use count decides.
void Compiler::fuse_mul_add() {
    const UseCounts u = count_uses();
    auto is_op = [](const Instr& in, Fn fn) { return in.op == uint16_t(fn) && in.nargs == 2; };
    std::vector<uint8_t> dead(code_.size(), 0);
    bool any = false;
    for (Instr& add : code_) {
        if (!is_op(add, Fn::Add)) continue;
        for (int j = 0; j < 2; ++j) {
            const uint32_t x = add.s[j];
            const int64_t p = sole_use_producer(u, x);
            if (p < 0) continue;
            Instr& mul = code_[size_t(p)];
            if (!is_op(mul, Fn::Mul) || dead[size_t(p)]) continue;
            const uint32_t c = add.s[1 - j];
            add.op = uint16_t(Opc::MulAdd);
            add.nargs = 3;
            add.s[0] = mul.s[0], add.s[1] = mul.s[1], add.s[2] = c;
            dead[size_t(p)] = 1;
            any = true;
            break;
        }
    }
    if (any) drop_dead(dead);
}

// MulAdd(a, b, Mul(c, e)) -> MulMulAdd(a, b, c, e) when the product has no other
// use: a weighted sum of two values in one pass (the same roundings).
void Compiler::fuse_mul_mul_add() {
    const UseCounts u = count_uses();
    std::vector<uint8_t> dead(code_.size(), 0);
    bool any = false;
    for (Instr& ma : code_) {
        if (ma.op != uint16_t(Opc::MulAdd)) continue;
        const uint32_t x = ma.s[2];
        const int64_t p = sole_use_producer(u, x);
        if (p < 0) continue;
        const size_t k = size_t(p);
        const Instr& mul = code_[k];
        if (dead[k] || mul.op != uint16_t(Fn::Mul) || mul.nargs != 2) continue;
        ma.op = uint16_t(Opc::MulMulAdd);
        ma.nargs = 4;
        ma.s[2] = mul.s[0], ma.s[3] = mul.s[1];
        dead[k] = 1;
        any = true;
    }
    if (any) drop_dead(dead);
}

// Clamp(MulAdd(...), lo, hi) -> MulAddClamp, and the same for MulMulAdd, when the
// sum has no other use: the clamp is applied to the sum while it is still in a
// register (the same operations in the same order). The fused instruction takes
// the clamp's place, after everything both read.
void Compiler::fuse_clamp() {
    const UseCounts u = count_uses();
    std::vector<uint8_t> dead(code_.size(), 0);
    bool any = false;
    for (Instr& cl : code_) {
        if (cl.op != uint16_t(Fn::Clamp) || cl.nargs != 3) continue;
        const uint32_t x = cl.s[0];
        const int64_t p = sole_use_producer(u, x);
        if (p < 0) continue;
        const size_t k = size_t(p);
        const Instr& sum = code_[k];
        const bool two = sum.op == uint16_t(Opc::MulMulAdd);
        if (dead[k] || (sum.op != uint16_t(Opc::MulAdd) && !two)) continue;
        const uint32_t lo = cl.s[1], hi = cl.s[2];
        Instr f = sum;
        f.op = uint16_t(two ? Opc::MulMulAddClamp : Opc::MulAddClamp);
        f.nargs = two ? 6 : 5;
        f.s[two ? 4 : 3] = lo, f.s[two ? 5 : 4] = hi;
        f.d[0] = cl.d[0];
        cl = f;
        dead[k] = 1;
        any = true;
    }
    if (any) drop_dead(dead);
}

// A scalar op whose result only a Store reads writes the output itself, and the
// Store only checks it (one pass over the lanes instead of two). An op of the
// multiply-add family checks its results as it computes them (no pass at all), so
// its Store goes.
void Compiler::fuse_stores() {
    const UseCounts u = count_uses();
    std::vector<uint8_t> dead(code_.size(), 0);
    bool any = false;
    for (size_t k = 0; k < code_.size(); ++k) {
        Instr& st = code_[k];
        if (st.op != uint16_t(Opc::Store)) continue;
        const uint32_t x = st.s[0];
        const int64_t p = sole_use_producer(u, x);
        if (p < 0) continue;
        Instr& prod = code_[size_t(p)];
        if (!(prod.op < kFnEnd || is_affine(prod.op)) || prod.aux != 0) continue;
        prod.aux = st.aux + 1;
        st.op = uint16_t(Opc::StoreInPlace);
        if (is_affine(prod.op)) dead[k] = 1, any = true;
    }
    if (any) drop_dead(dead);
}

// Bit j of konst: source j holds one value in every lane (see program.h).
void Compiler::mark_constant_sources() {
    const uint32_t cbase = p_.temps, ibase = p_.input_base();
    auto uniform = [&](uint32_t r) {
        return (r >= cbase && r < ibase) || r == ibase + kInZero || r == ibase + kInOne || r == ibase + kInTime;
    };
    for (Instr& in : p_.code) {
        in.konst = 0;
        for (uint32_t j = 0; j < 12; ++j)
            if (uniform(in.s[j])) in.konst |= 1u << j;
    }
}

// ---- register allocation -----------------------------------------------------
// Linear scan over the instruction list: a temp's register is free after its
// last use. Destinations are allocated before sources are released, so an
// instruction never writes a register it reads (the loops use __restrict).
void Compiler::allocate() {
    const size_t nv = vregs_.size();
    std::vector<int64_t> last(nv, -1);
    auto srcs = [](const Instr& in) { return std::span<const uint32_t>(in.s, 12); };
    for (size_t k = 0; k < code_.size(); ++k)
        for (uint32_t s : srcs(code_[k])) last[s] = static_cast<int64_t>(k);
    std::vector<uint32_t> phys(nv, UINT32_MAX), free_list;
    uint32_t ntemp = 0;
    auto alloc = [&]() {
        if (!free_list.empty()) {
            uint32_t r = free_list.back();
            free_list.pop_back();
            return r;
        }
        return ntemp++;
    };
    std::vector<uint8_t> own(nv, 0);  // texture results: a register of their own, never released
    for (size_t k = 0; k < code_.size(); ++k) {
        Instr& in = code_[k];
        const bool texture = in.op == uint16_t(Opc::Texture);
        for (uint32_t& d : in.d)
            if (d != 0 && vregs_[d].kind == VKind::Temp && phys[d] == UINT32_MAX) {
                phys[d] = texture ? ntemp++ : alloc();
                own[d] = texture;
            }
        std::vector<uint32_t> release;
        for (uint32_t s : srcs(in))
            if (vregs_[s].kind == VKind::Temp && !own[s] && last[s] == int64_t(k)) release.push_back(s);
        for (uint32_t d : in.d)  // dead results
            if (d != 0 && vregs_[d].kind == VKind::Temp && !own[d] && last[d] < int64_t(k)) release.push_back(d);
        std::sort(release.begin(), release.end());
        release.erase(std::unique(release.begin(), release.end()), release.end());
        for (uint32_t r : release) free_list.push_back(phys[r]);
    }
    p_.temps = ntemp;
    const uint32_t cbase = ntemp, ibase = ntemp + static_cast<uint32_t>(p_.consts.size());
    auto map = [&](uint32_t v) -> uint32_t {
        switch (vregs_[v].kind) {
            case VKind::Temp: return phys[v];
            case VKind::Const: return cbase + vregs_[v].idx;
            case VKind::Input: return ibase + vregs_[v].idx;
        }
        return 0;
    };
    for (Instr& in : code_) {
        for (uint32_t& d : in.d) d = map(d);
        for (uint32_t& s : in.s) s = map(s);
    }
    p_.code = std::move(code_);
    p_.texture_where = std::move(tex_where_);
    mark_constant_sources();
}

}  // namespace cl::eval::detail
