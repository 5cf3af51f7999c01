#pragma once
// texture() and environment() lookups through one OpenImageIO TextureSystem per
// process (filtering, wrap modes, MIP-maps), with colour conversion to scene-linear
// (color.h) and a direct path for texel-exact lookups.
//
// Semantics (see also noise.h and algebra/scalar_kernels.h):
//  - Coordinates follow OIIO/OSL: s to the right, t downwards from the top row.
//  - The evaluator has no ray differentials: lookups are point samples (derivatives
//    0, so MIP level 0) unless the call passes explicit dsdx, dtdx, dsdy, dtdy. With
//    zero derivatives OIIO's "smartcubic" would always take its magnification branch
//    and B-spline blur every texel, so the default interpolation here is bilinear;
//    "interp" "cubic" (or "smartcubic" with explicit derivatives) gives OIIO's bicubic.
//  - A lookup whose points all sit exactly on the texel centres of MIP level 0
//    (bakes at the texture's own resolution) reads the texels instead of filtering
//    (the evaluator points its registers at the resident texel planes: no copy).
//    This is exactly OIIO's bilinear result: the test is that s * width - 0.5 and
//    t * height - 0.5, computed in float as OIIO computes them, are integers, so the
//    bilinear weights are exactly 1 and 0 (the baker's texel centres at power-of-two
//    sizes always are). It needs no blur, no explicit derivatives (so MIP level 0)
//    and linear or closest interpolation. One difference: a NaN or Inf neighbour
//    with weight 0 makes OIIO's result NaN (0 * Inf) but not the texel read here.
//  - Colour: the file's "oiio:ColorSpace" (or the "colorspace" option of the call)
//    is converted to scene-linear. Texels on the direct path are converted exactly;
//    filtered results are converted after filtering (exact for linear files, a
//    small error on the blend of non-linear texels).
//  - A file that cannot be opened is an error at compile time, unless the call
//    gives "missingcolor", which is then returned (OSL behaviour).
#include <array>
#include <cstddef>
#include <memory>
#include <string>
#include <vector>

#include <OpenImageIO/oiioversion.h>

OIIO_NAMESPACE_BEGIN
class TextureSystem;
OIIO_NAMESPACE_END

namespace cl::eval {

class ColorConfig;
class ColorTransform;

enum class Wrap : uint8_t { Default, Black, Clamp, Periodic, Mirror };
enum class Interp : uint8_t { Closest, Linear, Cubic, SmartCubic };

// The constant options of one texture() call (r: the third axis of texture3d()).
struct TextureOptions {
    Wrap swrap = Wrap::Default, twrap = Wrap::Default, rwrap = Wrap::Default;
    Interp interp = Interp::Linear;
    float sblur = 0, tblur = 0, swidth = 1, twidth = 1, rblur = 0, rwidth = 1;
    float fill = 0;
    int firstchannel = 0;
    bool has_missing = false;
    float missing[4] = {0, 0, 0, 1};  // missingcolor (rgb), missingalpha
    std::string colorspace;            // overrides the file's declared space when set
};

// Options that vary per point: n values each, or null for the constant of
// TextureOptions. OIIO takes its options per lookup, so these cost nothing extra.
struct LaneOptions {
    const float* sblur = nullptr;
    const float* tblur = nullptr;
    const float* rblur = nullptr;
    const float* swidth = nullptr;
    const float* twidth = nullptr;
    const float* rwidth = nullptr;
};

bool wrap_from_name(const std::string& name, Wrap& w);      // "black", "clamp", "periodic", "mirror", "default"
bool interp_from_name(const std::string& name, Interp& i);  // "closest", "linear", "cubic", "smartcubic"

// What is known about an opened file.
struct TextureInfo {
    std::string path;        // resolved path
    bool found = false;
    int width = 0, height = 0, depth = 1, channels = 0, levels = 0;
    bool full_window = true;  // data window == display window, origin 0 (needed by the direct path)
    std::string colorspace;  // declared ("oiio:ColorSpace"), may be empty
};

// Resolves `name` (from a shader) against the allowed roots. A relative name is
// tried in each root; an absolute one must lie inside a root. The result is a
// normalised path inside a root; symbolic links are resolved before the check.
// Returns false with `error` set when the name escapes every root ("../" or a link).
// A name that stays inside a root but does not exist resolves to the first root.
bool resolve_texture_path(const std::string& name, const std::vector<std::string>& roots, std::string& path,
                          std::string& error);

class TextureCache {
public:
    // color: the colour config; null means ColorConfig::process().
    explicit TextureCache(std::shared_ptr<const ColorConfig> color = nullptr);
    ~TextureCache();
    TextureCache(const TextureCache&) = delete;
    TextureCache& operator=(const TextureCache&) = delete;

    // The process-wide cache (one TextureSystem per process).
    static TextureCache& process();

    // Opens a resolved path (or finds it opened); returns its id. Never throws: a
    // missing file gives an id whose info().found is false.
    int open(const std::string& path);
    const TextureInfo& info(int id) const;
    // The colour conversion for file `id` under `opt` (null when none); throws
    // std::runtime_error for an unknown colour space.
    std::shared_ptr<const ColorTransform> color_transform(int id, const TextureOptions& opt) const;

    // n filtered lookups through OIIO; out[c] for c < nch. derivs: null, or dsdx,
    // dtdx, dsdy, dtdy arrays. Returns false with `error` set when OIIO fails.
    // lane: options that vary per point, or null.
    bool lookup(int id, const TextureOptions& opt, const ColorTransform* cc, size_t n, const float* s,
                const float* t, const float* const* derivs, int nch, float* const* out, std::string& error,
                const LaneOptions* lane = nullptr);
    // n volume lookups at points P (OIIO's texture3d: volume files such as OpenVDB
    // or a TIFF with depth; a 2-D file is its own single slice), point-sampled.
    bool lookup3d(int id, const TextureOptions& opt, const ColorTransform* cc, size_t n, const float* const P[3],
                  int nch, float* const* out, std::string& error, const LaneOptions* lane = nullptr);
    // n lookups by direction R (lat-long environment maps).
    bool environment(int id, const TextureOptions& opt, const ColorTransform* cc, size_t n, const float* const R[3],
                     int nch, float* const* out, std::string& error);

    // MIP level 0 of file `id` as one float plane per channel (width * height each,
    // row 0 first), converted by cc, held in memory after the first call (shared by
    // the direct path and the constant-texture test, so a file is decoded once).
    // Thread-safe; the planes live until invalidate_all(). channels == 0 when the
    // file is missing, too large (over 64 Mtexels) or has a data window that is not
    // the full image.
    struct Planes {
        const float* plane[4] = {nullptr, nullptr, nullptr, nullptr};
        int width = 0, height = 0, channels = 0;
    };
    Planes level0(int id, const ColorTransform* cc);
    // The largest |texel| of each plane of level0(id, nullptr) (the file as stored),
    // NaN for a plane that holds a NaN (Inf for one with an Inf); all 0 when the file
    // is not resident. Scanned once per file, on the first call, and kept with the
    // planes: the plans sharing a texture all read it (plan_textures.h), and a 64-
    // Mtexel file costs about 0.1 s to scan.
    std::array<float, 4> level0_magnitudes(int id);
    // How many files level0_magnitudes has scanned since construction (for tests).
    size_t magnitude_scans() const;

    // Whether the n lookups (s[i], t[i]) are the texel centres of columns x0 .. x0+n-1
    // of row y of a width x height level, in the exact sense above.
    static bool texel_exact(const float* s, const float* t, size_t n, int width, int height, int& x0, int& y);
    // Whether a lookup with these options may take the direct path at all.
    static bool direct_allowed(const TextureOptions& opt, bool has_derivs);

    // Drops the resident copies and the OIIO cache entries (for tests and benches
    // that rewrite a file under the same name).
    void invalidate_all();

    // Counters since construction: lanes served by the direct path and by OIIO.
    // The evaluator serves direct lanes itself and reports them with add_direct().
    size_t direct_lanes() const;
    size_t filtered_lanes() const;
    void add_direct(size_t n);

    OIIO::TextureSystem* system() const;

private:
    // The error of a failed lookup of `path`, naming the file whatever OIIO says.
    std::string lookup_error(const std::string& path, const char* what) const;
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

}  // namespace cl::eval
