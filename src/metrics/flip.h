#pragma once
// FLIP (Andersson et al., "FLIP: A Difference Evaluator for Alternating Images",
// HPG 2020; HDR-FLIP, 2021), implemented from the paper's description.
//
// LDR-FLIP compares two display-referred images in [0,1] (sRGB-encoded values):
//  colour: both images go to the opponent space YyCxCz, each channel is filtered by a
//  contrast-sensitivity kernel (a sum of Gaussians in visual degrees), converted back
//  and to CIELAB with the Hunt adjustment, compared with the HyAB distance, raised to
//  qc = 0.7 and remapped to [0,1] with (pc, pt) = (0.4, 0.95);
//  features: edges and points of the achromatic channel (first and second derivatives
//  of a Gaussian of width 0.082 deg), differenced and raised to qf = 0.5;
//  result: dE = dEc^(1 - dEf) per pixel, in [0,1].
// HDR-FLIP tone-maps the linear images at several exposures (ACES filmic curve here,
// as the paper's default) between a start and stop exposure derived from the reference
// image, and keeps the per-pixel maximum of LDR-FLIP.
//
// pixels_per_degree: 67 by default (0.7 m from a 0.7 m wide 4K monitor), as the paper.
#include <vector>

#include "metrics/image.h"

namespace cl::metrics {

struct FlipResult {
    std::vector<float> error;  // per pixel, [0,1]
    float mean = 0;
    float median = 0;
    float max = 0;
};

// Both images linear radiance; they must have the same size.
FlipResult hdr_flip(const RgbImage& reference, const RgbImage& test, float pixels_per_degree = 67.0f);
// Both images display-referred sRGB-encoded values in [0,1].
FlipResult ldr_flip(const RgbImage& reference, const RgbImage& test, float pixels_per_degree = 67.0f);

}  // namespace cl::metrics
