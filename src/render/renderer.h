#pragma once
// Renders a World into a float image: 16x16 tiles spread over a TBB arena of the
// requested thread count, each traced as 8x8 pixel blocks whose rays go to Embree as
// packets, FTZ/DAZ set in every tracing thread, and one RNG stream per
// pixel (seeded by the render seed and the pixel index), so the image is bit-identical
// for any thread count. Each pixel is the mean of spp samples, uniformly placed in the
// pixel (box filter).
#include <cstdint>

#include "render/image.h"
#include "render/integrator.h"
#include "render/world.h"

namespace cl::render {

struct RenderOptions {
    int width = 0, height = 0, spp = 0;  // 0: the scene's film
    int threads = 0;                     // 0: all cores
    uint64_t seed = 0;                   // mixed with the scene's integrator seed
    bool progress = true;                // a progress bar when stderr is a terminal
    // Optional crop [x0, x1) x [y0, y1) of the full film (x1 == 0: the whole film). The
    // output image still has the full size; pixels outside are 0. Pixel values in the
    // crop equal those of a full render.
    int crop_x0 = 0, crop_y0 = 0, crop_x1 = 0, crop_y1 = 0;
    // Trace pixel after pixel and ray by ray (trace_path) instead of pixel blocks whose
    // rays go to Embree as packets: slower; the image is the same bit for bit (a test
    // holds the two to it).
    bool ray_by_ray = false;
};

struct RenderStats {
    double seconds = 0;
    uint64_t samples = 0;
    uint64_t rays = 0;
    uint64_t lobe_evals = 0;  // lobe evaluations by BSDF eval and sample, all threads
    uint64_t guarded = 0;  // sample values replaced because NaN, Inf or negative
    size_t nonfinite_args = 0;
    int threads = 0;
};

ImageRgb render(const World& world, const RenderOptions& opt, RenderStats* stats = nullptr);

}  // namespace cl::render
