#pragma once
// Validation of a simplified material: the scene is rendered with its first object's
// material replaced by the original, then by the simplified material, each as two
// independent half-spp passes (four seeds in all). The statistics are those of
// metrics::bias_and_noise (metrics/image_error.h), the one implementation the trade
// study uses too: relMSE and RMSE of the two-pass means, the noise of each mean, and the
// noise-free bias from the cross product of independent differences, with its
// standard error, so that bias is told apart from Monte Carlo noise.
#include <memory>

#include "metrics/image_error.h"
#include "render/renderer.h"
#include "render/scene.h"

namespace cl::render {

struct ValidationResult {
    metrics::BiasNoise error;           // reference = original, test = simplified
    ImageRgb original, simplified;      // the two-pass means
    ImageRgb error_map;                 // metrics::false_colour_error of the means
    double seconds = 0;
    uint64_t samples = 0;
};

// The false-colour map's full scale: relative error 0.25 shows as the brightest colour.
constexpr double kErrorMapScale = 0.25;

// Renders both materials on scene.objects[0] (restored afterwards). Throws
// std::runtime_error if the scene has no object or a material cannot be compiled.
ValidationResult validate_materials(Scene& scene, std::unique_ptr<Material> original,
                                    std::unique_ptr<Material> simplified, const RenderOptions& opt);

}  // namespace cl::render
