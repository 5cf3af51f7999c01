#pragma once
// The per-hit shortcut for plans whose compiled program is nothing but texture(file,
// u, v) lookups stored into roots (`texture(...) * diffuse(N)` and the like): the plan
// then reads the resident texels itself and skips the evaluator and OIIO.
//
// It gives what the evaluator gives (texture.h) where the two are the same
// computation: bilinear interpolation of MIP level 0 at x = s W - 0.5, y = t H - 0.5
// with zero derivatives, the filtering of the reference README 1.3. So a lookup is
// taken over only when it has no explicit derivatives, no blur, "linear"
// interpolation, no colour conversion, wrap modes periodic, clamp or black (or the
// file's own default, read from OIIO), and the file's level 0 is resident
// (TextureCache::level0). Anything else keeps the evaluator. The results equal
// OIIO's bilinear up to float rounding (tests/render/test_plan_textures.cpp).
#include <cstdint>
#include <optional>
#include <vector>

#include "eval/evaluator.h"
#include "eval/texture.h"
#include "render/closure_plan.h"

namespace cl::render {

class PlanTextures {
public:
    // The shortcut for `program`, or nothing when some instruction needs the evaluator.
    static std::optional<PlanTextures> recognise(const eval::Program& program);

    // Fills values[3 * root + c] for every stored channel (the evaluator's scrub of
    // non-finite values included). Returns false, touching nothing, when (u, v) is
    // not finite: the caller then runs the evaluator.
    bool run(float u, float v, float* values) const;
    // The same at the n points' (u, v), point i's values to out + i * stride; the
    // points it does not take are appended to `declined`, their values untouched.
    void run(const ShadingPoint* const* points, size_t n, float* out, size_t stride,
             std::vector<uint32_t>& declined) const;

private:
    static constexpr size_t kMaxLookups = 8;  // more: the evaluator
    enum class WrapMode : uint8_t { Periodic, Clamp, Black };
    struct Lookup {
        eval::TextureCache::Planes planes;
        WrapMode swrap = WrapMode::Black, twrap = WrapMode::Black;
        int channels = 3;         // 1 or 3 results
        float fill = 0;
        uint32_t dest[3] = {0, 0, 0};  // the program registers it writes
        // Each result's plane of `planes`, null for the fill value.
        const float* chan[3] = {nullptr, nullptr, nullptr};
    };
    struct Store {
        uint32_t out;  // 3 * root + channel
        uint32_t src;  // 3 * lookup + channel: the value's index in a point's results
    };
    // One lookup's channels at (u, v) to res; false beyond exact texel range.
    // kRgb: the lookup has three results, all read from planes (no fill value), so
    // the channel loop is unrolled with no per-channel test.
    template <bool kRgb>
    static bool lookup(const Lookup& lk, float u, float v, float* res);
    std::vector<Lookup> lookups_;
    std::vector<Store> stores_;
    // Every texel read and every fill value is finite and at most kBound in magnitude,
    // so no bilinear result (weights in [0, 1], summing to 1 up to rounding) can be
    // NaN or Inf: the stores then skip the evaluator's scrub, which would return them
    // unchanged.
    static constexpr float kBound = 1e30f;
    bool bounded_ = false;
    // One bounded lookup whose results are stored in order, to values 0 .. channels - 1
    // (texture(...) * closure): a point's lookup then writes its values itself, with no
    // result row and no store loop (and writes nothing when it declines the point).
    bool direct_ = false;
    bool direct_rgb_ = false;  // direct_, and its lookup reads three planes (Lookup kRgb)
};

}  // namespace cl::render
