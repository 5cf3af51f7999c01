#pragma once
// The batched evaluator of the function graph, shared by the baker and the tracer.
// CONTRACT (written by the lead; the eval stage implements it, the render stage uses it).
#include <cstddef>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "algebra/material.h"
#include "core/source_manager.h"

namespace cl::eval {

// Structure-of-arrays inputs for n shading points. A null pointer means "all zero"
// (for N a null pointer means (0,0,1)). Triples are three separate arrays x, y, z.
struct Inputs {
    size_t n = 0;
    const float* u = nullptr;
    const float* v = nullptr;
    const float* P[3] = {nullptr, nullptr, nullptr};
    const float* N[3] = {nullptr, nullptr, nullptr};
    const float* Ng[3] = {nullptr, nullptr, nullptr};
    const float* I[3] = {nullptr, nullptr, nullptr};
    const float* dPdu[3] = {nullptr, nullptr, nullptr};
    const float* dPdv[3] = {nullptr, nullptr, nullptr};
    float time = 0.0f;
};

class TextureCache;  // wraps one OIIO TextureSystem per process (texture.h)

// The u (or v) coordinate of the centre of texel i in a row of `res` texels: the
// exact float the baker samples at, which texture() recognises to copy texels of a
// file of that resolution instead of filtering them (texture.h).
inline float texel_center(int i, int res) { return (static_cast<float>(i) + 0.5f) / static_cast<float>(res); }

// Options of a compiled program.
struct CompileOptions {
    // Roots where texture() file names may resolve. Empty: the shader's folder and
    // the current folder. A name that escapes every root (../) is an error.
    std::vector<std::string> texture_roots;
    TextureCache* textures = nullptr;  // null: the process-wide cache
    // Names the files of error locations; null: Material::source_path.
    const SourceManager* sources = nullptr;
};

// A linear register program compiled from the function terms that `roots` depend
// on. Each root becomes an output with 1 (int/float) or 3 (triple) channels.
class Program {
public:
    // Throws std::runtime_error with a "file:line:col: ..." message for an
    // unsupported built-in, a closure root, or a texture that cannot be opened.
    static Program compile(const Material& m, std::span<const TermId> roots, const CompileOptions& opt = {});
    size_t root_count() const;
    int root_channels(size_t i) const;  // 1 or 3
    // Instruction count and register count, and a listing (for tests and --trace).
    size_t instruction_count() const;
    size_t register_count() const;
    std::string listing() const;
    ~Program();
    Program(Program&&) noexcept;
    Program& operator=(Program&&) noexcept;

    struct Impl;
    Impl* impl() const { return impl_.get(); }

private:
    Program();
    std::unique_ptr<Impl> impl_;
};

// Per-thread scratch; reusing one across calls avoids allocation.
class Evaluator {
public:
    Evaluator();
    ~Evaluator();
    // Evaluates all roots at in.n points. out[i][c] points to in.n floats for
    // channel c of root i (c < root_channels(i)). Inputs larger than the internal
    // batch size are processed in chunks. Results are never NaN: NaN becomes 0 and
    // +-Inf is clamped to +-FLT_MAX, counted in nonfinite_count(). The output arrays
    // must not overlap the input arrays (outputs may be written before the last
    // input is read).
    void run(const Program& p, const Inputs& in, std::span<float* const[3]> out);
    size_t nonfinite_count() const { return nonfinite_; }
    // The same, per root of the last program run (0 for a root never run).
    size_t nonfinite_count(size_t root) const { return root < per_root_.size() ? per_root_[root] : 0; }
    void reset_counts() { nonfinite_ = 0, per_root_.assign(per_root_.size(), 0); }

private:
    struct Scratch;
    std::unique_ptr<Scratch> s_;
    size_t nonfinite_ = 0;
    std::vector<size_t> per_root_;
};

}  // namespace cl::eval
