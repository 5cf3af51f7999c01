#pragma once
// The compiler behind Program::compile (internal to the eval stage): function DAG ->
// linear register program (program.h). compile.cpp: traversal and emission;
// compile_lookups.cpp: transform() by a matrix, noise and texture calls;
// compile_fuse.cpp: the peephole fusions and register allocation.
#include <fmt/format.h>

#include <cstdint>
#include <cstring>
#include <span>
#include <stdexcept>
#include <string>
#include <unordered_map>
#include <vector>

#include "eval/program.h"

namespace cl::eval::detail {

struct Val {
    int nch = 1;
    uint32_t r[3] = {0, 0, 0};  // virtual registers
    int str = -1;               // string constant id, or -1
    bool matrix = false;        // a matrix(...) term: its 16 kids hold the entries
};

enum class VKind : uint8_t { Temp, Const, Input };
struct VReg {
    VKind kind;
    uint32_t idx;  // Const: index into consts; Input: InputChannel
};

class Compiler {
public:
    Compiler(const Material& m, const CompileOptions& o, Program::Impl& p) : m_(m), opt_(o), p_(p) {
        for (uint32_t c = 0; c < kInCount; ++c) input_[c] = new_vreg(VKind::Input, c);
    }
    void compile(std::span<const TermId> roots);

private:
    // ---- errors ----------------------------------------------------------------
    std::string where(SourceLoc loc) const {
        std::string file;
        if (loc.valid() && opt_.sources && loc.file <= opt_.sources->file_count()) file = opt_.sources->name(loc.file);
        if (file.empty()) file = m_.source_path.empty() ? "<material>" : m_.source_path;
        if (!loc.valid()) return file;
        return fmt::format("{}:{}:{}", file, loc.line, loc.col);
    }
    [[noreturn]] void fail(SourceLoc loc, const std::string& msg) const {
        throw std::runtime_error(where(loc) + ": error: " + msg);
    }

    // ---- registers -------------------------------------------------------------
    uint32_t new_vreg(VKind k, uint32_t idx = 0) {
        vregs_.push_back({k, idx});
        return static_cast<uint32_t>(vregs_.size() - 1);
    }
    uint32_t temp() { return new_vreg(VKind::Temp); }
    // nch fresh temporaries as the destinations of `in`, and the value they hold (a
    // float is replicated into the three channel slots).
    Val outputs(Instr& in, int nch) {
        Val out;
        out.nch = nch;
        for (int c = 0; c < nch; ++c) out.r[c] = in.d[c] = temp();
        if (nch == 1) out.r[1] = out.r[2] = out.r[0];
        return out;
    }
    uint32_t konst(float v) {
        uint32_t b;
        std::memcpy(&b, &v, 4);
        auto it = const_by_bits_.find(b);
        if (it != const_by_bits_.end()) return it->second;
        p_.consts.push_back(v);
        uint32_t r = new_vreg(VKind::Const, static_cast<uint32_t>(p_.consts.size() - 1));
        const_by_bits_.emplace(b, r);
        return r;
    }
    static uint32_t reg(const Val& v, int c) { return v.nch == 3 ? v.r[c] : v.r[0]; }
    Val scalar_val(uint32_t r) {
        Val v;
        v.r[0] = v.r[1] = v.r[2] = r;
        return v;
    }
    Val triple_val(uint32_t a, uint32_t b, uint32_t c) {
        Val v;
        v.nch = 3;
        v.r[0] = a, v.r[1] = b, v.r[2] = c;
        return v;
    }
    Val zero_of(Type t) {
        Val v = scalar_val(input_[kInZero]);
        if (is_triple(t)) v.nch = 3;
        return v;
    }

    // ---- traversal and emission (compile.cpp) ------------------------------------
    std::vector<TermId> deps(TermId id) const;
    void visit(TermId root);
    Instr& push(Opc op) {
        code_.push_back(Instr{static_cast<uint16_t>(op)});
        return code_.back();
    }
    uint32_t scalar_op(uint16_t op, std::initializer_list<uint32_t> srcs);
    Val lanewise(uint16_t op, std::span<const Val> args, int nch);
    Val triple_op(Opc op, std::initializer_list<Val> args, int nout, uint32_t aux = 0);
    const std::string& str_arg(TermId call, size_t i, const char* what);
    void emit(TermId id);
    Val global(const Term& t);
    Val call(TermId id, const Term& t);
    Val global_of(GlobalId g);

    // ---- transform by a matrix, noise, textures (compile_lookups.cpp) -------------
    Val matrix_transform(const Term& t, TermId mat, TermId x_term, const Val& x);
    static bool invert4(const float m[16], double inv[16]);
    bool uniform_value(TermId id, float v[3]) const;
    void gabor_options(std::span<const TermId> kids, const std::vector<Val>& a, size_t i, GaborOptions& g);
    Val noise(TermId id, const Term& t, const std::vector<Val>& a);
    std::vector<std::string> roots() const;
    Val texture(TermId id, const Term& t, const std::vector<Val>& a, Fn fn);
    void texture_option(std::span<const TermId> kids, const std::vector<Val>& a, size_t i, bool env, Instr& in,
                        TextureOpDesc& d);

    // ---- fusion and register allocation (compile_fuse.cpp) --------------------------
    // How often each virtual register is read, and which instruction writes it (-1: none).
    struct UseCounts {
        std::vector<uint32_t> uses;
        std::vector<int64_t> producer;
    };
    UseCounts count_uses() const;
    int64_t sole_use_producer(const UseCounts& u, uint32_t x) const;
    void drop_dead(const std::vector<uint8_t>& dead);
    void fuse_mul_add();
    void fuse_mul_mul_add();
    void fuse_clamp();
    void fuse_stores();
    void mark_constant_sources();
    void allocate();

    const Material& m_;
    const CompileOptions& opt_;
    Program::Impl& p_;
    TextureCache* cache_ = nullptr;
    std::vector<Val> vals_;
    std::vector<uint8_t> done_;
    std::vector<VReg> vregs_;
    uint32_t input_[kInCount];
    std::unordered_map<uint32_t, uint32_t> const_by_bits_;
    std::vector<Instr> code_;
    std::vector<std::string> tex_where_;
};

}  // namespace cl::eval::detail
