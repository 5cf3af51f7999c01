#pragma once
// Baking: closure arguments that vary over the surface are evaluated over the UV
// domain into EXR textures, and replaced by texture() lookups of those files.
//
// Typical use (the `simplify --bake` path of the rewriter):
//
//   cl::bake::BakeOptions opt;
//   opt.out_dir = "out";
//   opt.material_name = "brick";
//   opt.mesh_path = "brick.obj";            // optional
//   std::vector<cl::bake::BakeTarget> targets = {{albedo_term, "basecolor"}, {rough_term, "roughness"}};
//   cl::bake::BakeResult r = cl::bake::bake(material, targets, opt);   // throws BakeError
//   TermId new_root = cl::eval::substitute(material, material.root, r.substitution_map());
//   std::fputs(r.summary.report().c_str(), stderr);
//
// What happens to each target term (after partial evaluation: constant textures
// folded, see eval/partial_eval.h):
//   constant        -> substituted by the constant (no file), listed in summary.constants
//   uniform         -> kept as is (depends on shader parameters), listed in summary.kept
//   varying over UV -> baked over [0,1]^2, or over the UDIM tiles the mesh uses;
//                      when the baked texels all agree (more than one texel, the
//                      rule of eval/partial_eval.h: range <= 1e-4 * max(1, |mean|)
//                      per channel, no NaN/Inf), the mean replaces it, no file is
//                      written, and summary.constants lists it with `baked` set
//   position (P, N, I, ...) -> baked with P and N rasterised from the mesh in UV space
//                      (dPdu and dPdv from each triangle's UV map);
//                      without a mesh an error, or the planar approximation
//                      P = (u, v, 0), N = Ng = (0, 0, 1), I = (0, 0, -1),
//                      dPdu = (1, 0, 0), dPdv = (0, 1, 0) when
//                      BakeOptions::planar is set
// The substitute of a baked term is texture("<out_dir>/<material>_<name>.exr", u, v)
// ("<...>.<UDIM>.exr" for several tiles), built in the same Material with
// Material::call(Fn::Texture, ...), with the target's type (float or colour).
//
// Texel (x, y) of a W x H texture holds the value at u = (x + 0.5) / W, v = (y + 0.5)
// / H (eval::texel_center), which is where texture(file, u, v) reads it back: OIIO's
// t axis runs down the image, so row 0 is v = 0.
//
// Output: EXR through OpenImageIO. Half by default; float when the values need it
// (|x| > 65504, or more than 1% of the non-zero values below 2^-14, half's smallest
// normal, where half steps are coarser than 1/1024 of the value and gradients band);
// BakeOptions::format forces one (half then clamps to +-65504 and counts it).
// NaN and Inf are never written: NaN becomes 0 and +-Inf the largest finite value of
// the format; they are counted per texture and reported. Every file is written
// through a temporary and renamed (core/atomic_file.h), so a failed bake leaves no
// partial file. Results are identical for any thread count: texels are independent
// and the jitter of each sample is seeded by (tile, texel, sample) only.
#include <cstdint>
#include <stdexcept>
#include <string>
#include <unordered_map>
#include <vector>

#include "algebra/material.h"
#include "eval/evaluator.h"

namespace cl::bake {

// A bake that cannot be done (bad options, a resolution over the cap, a position-
// dependent argument without a mesh, an unreadable mesh, an I/O failure). The
// message names the cause; terms carry their "file:line:col". io() tells a failure
// to write (exit code 1) from bad input or options (exit code 2).
class BakeError : public std::runtime_error {
public:
    explicit BakeError(const std::string& msg, bool io = false) : std::runtime_error(msg), io_(io) {}
    bool io() const { return io_; }

private:
    bool io_;
};

enum class Compression : uint8_t { Zip, Piz, None };
enum class PixelFormat : uint8_t { Auto, Half, Float };
bool compression_from_name(const std::string& s, Compression& c);  // "zip", "piz", "none"
bool format_from_name(const std::string& s, PixelFormat& f);       // "auto", "half", "float"

struct BakeOptions {
    std::string out_dir = ".";
    std::string material_name = "material";  // file prefix: <material>_<target>.exr
    std::string source_label;                // metadata: the source material (file or name)
    std::string mesh_path;                   // OBJ; empty: the UV square [0,1]^2
    bool planar = false;                     // position-dependent terms without a mesh: planar approximation

    // Resolution, in order of precedence: `resolution` (exact, any size up to the
    // cap), else the smallest power of two that meets `texel_density` (texels per
    // world unit, needs a mesh) or `screen_size` (pixels across the object), else
    // `default_resolution`. Anything over `max_resolution` is refused.
    int resolution = 0;
    double texel_density = 0;
    int screen_size = 0;
    int default_resolution = 1024;
    int max_resolution = 8192;

    int spp = 1;        // samples per texel, stratified on a k x k grid, k = round(sqrt(spp))
    int padding = 4;    // texels of chart dilation around mesh UV islands (mesh bakes)
    Compression compression = Compression::Zip;
    PixelFormat format = PixelFormat::Auto;
    bool mipmap = false;  // tiled and MIP-mapped (OIIO make_texture) for a texture system
    int threads = 0;      // 0: all cores (TBB's default)
    bool progress = true; // a progress bar on stderr when it is a terminal
    bool fold_constant_bakes = true;  // a texture whose texels come out constant becomes a constant
    eval::CompileOptions compile;  // texture roots and cache for the inputs
};

struct BakeTarget {
    BakeTarget() = default;
    BakeTarget(TermId t, std::string n, std::string expr = {})
        : term(t), name(std::move(n)), expression(std::move(expr)) {}
    TermId term = kNoTerm;  // a function term (float or triple)
    std::string name;       // "basecolor", "roughness", ...: part of the file name
    std::string expression; // optional text for the metadata (else printed from the term)
};

struct BakedTexture {
    std::string name;
    TermId source = kNoTerm;
    TermId texture_term = kNoTerm;  // the texture() call that replaces it
    std::string path;               // the file as the texture term names it (<UDIM> for several tiles)
    std::vector<std::string> files; // the files written (one per UDIM tile)
    std::vector<int> udims;         // 1001, ...
    int width = 0, height = 0, channels = 0;
    bool is_float = false;
    std::string format_reason;      // why float or half
    size_t nonfinite = 0;           // NaN/Inf samples replaced (see the rule above)
    size_t clamped = 0;             // finite values clamped to the half range (format forced to half)
    std::string variation;          // "uv" or "position"
};

struct FoldedConstant {
    std::string name;
    TermId source = kNoTerm;
    TermId constant = kNoTerm;
    float value[3] = {0, 0, 0};
    bool baked = false;  // it varied in the graph but its baked texels came out constant
};

struct BakeSummary {
    std::vector<BakedTexture> textures;
    std::vector<FoldedConstant> constants;
    std::vector<std::string> kept;       // uniform targets left unbaked: "name (uniform)"
    std::vector<std::string> folded_textures;  // constant input files folded to values
    int resolution = 0;
    std::string resolution_reason;       // "--res", "texel density 40/unit", ...
    double seconds = 0;
    size_t texels = 0;                   // texels evaluated (covered ones, all tiles)
    size_t nonfinite = 0;                // over all textures
    std::string report() const;          // human-readable, for the CLI
};

struct BakeResult {
    // (original term, replacement) for every baked or folded target.
    std::vector<std::pair<TermId, TermId>> substitutions;
    BakeSummary summary;
    std::unordered_map<TermId, TermId> substitution_map() const {
        return {substitutions.begin(), substitutions.end()};
    }
};

// Bakes the targets of `m` (see the top of this file). Throws BakeError.
BakeResult bake(Material& m, const std::vector<BakeTarget>& targets, const BakeOptions& opt);

// The resolution bake() would use, with its reason; throws BakeError over the cap.
// `world_area` and `uv_area` describe the mesh (0 without one).
int choose_resolution(const BakeOptions& opt, double world_area, double uv_area, std::string* reason = nullptr);

}  // namespace cl::bake
