#pragma once
// Validation of a simplified material: the scene is rendered with its first object's
// material replaced by the original, then by the simplified material, each as two
// independent half-spp passes (four seeds in all), and the images are compared.
//
// With A, B the two-pass means and a1, a2 (b1, b2) the passes, per pixel and channel:
//   noise variance of A   var_A = (a1 - a2)^2 / 4   (unbiased for the mean of two passes)
//   MSE                   mean((A - B)^2)
//   relMSE                mean((A - B)^2 / (m^2 + 0.01)),  m = (A + B) / 2
//   noise part            mean(var_A + var_B), and the same over (A^2 + 0.01)
//   bias                  relMSE - its noise part (clamped at 0): the error that more
//                         samples would not remove, with its standard error over the
//                         pixels; --max-error fails when bias - 2 se exceeds it (i.e. the
//                         error is significantly above the threshold, not noise).
//   max error             max over pixels of max_rgb |A - B|
// The false-colour map shows |A - B| / (|A| + 0.01) per pixel (black 0 .. white >= scale).
#include <memory>

#include "render/renderer.h"
#include "render/scene.h"

namespace cl::render {

struct ValidationResult {
    double rel_mse = 0, rmse = 0, max_error = 0;
    double noise_rel_mse = 0, noise_mse = 0;
    double bias_rel_mse = 0, bias_rel_mse_se = 0, bias_rmse = 0;
    // Bias beyond noise at about 2 standard errors.
    bool bias_significant() const { return bias_rel_mse > 2.0 * bias_rel_mse_se; }
    bool exceeds(double max_rel_mse) const { return bias_rel_mse - 2.0 * bias_rel_mse_se > max_rel_mse; }
    int max_x = 0, max_y = 0;
    ImageRgb original, simplified, error_map;
    double seconds = 0;
    uint64_t samples = 0;
};

// Renders both materials on scene.objects[0] (restored afterwards). Throws
// std::runtime_error if the scene has no object or a material cannot be compiled.
ValidationResult validate_materials(Scene& scene, std::unique_ptr<Material> original,
                                    std::unique_ptr<Material> simplified, const RenderOptions& opt);

// False-colour image of the relative error (a perceptually ordered ramp).
ImageRgb false_colour_error(const ImageRgb& a, const ImageRgb& b, double scale);

}  // namespace cl::render
