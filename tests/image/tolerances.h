#pragma once
// Every tolerance of the image tests, in one place.
//
// Reference agreement (reduced cost): each case's regions are rendered as crops with
// kReducedPasses independent seeds of kReducedSpp / kReducedPasses samples; the
// standard error comes from the spread of the passes. A region passes when every
// channel is within max(kRelTol |ref|, kReducedZ sigma), sigma = sqrt(se_ours^2 +
// se_ref^2). kReducedZ is looser than the full check's 3 because the region means of
// a few passes have heavier tails (sun highlights) and the se estimate itself is
// uncertain with 8 passes (Student t, 7 dof: |t| > 4.5 has p ~ 0.3%).
namespace cl::test {

constexpr int kReducedSpp = 256;
constexpr int kReducedPasses = 8;
constexpr double kRelTol = 0.01;
constexpr double kReducedZ = 4.5;

// Per-pixel chi2 of the reduced test (mean of (ours - ref)^2 / (se_ours^2 + se_ref^2)
// over the regions' pixels). With our standard error from kReducedPasses passes, d / se
// is a Student t with k - 1 = 7 dof when our noise dominates, so pure noise gives up to
// E[t^2] = (k - 1) / (k - 3) = 1.4 (measured 0.74-1.69 over the 14 cases, the edge
// probe included); the bound leaves 1.5x for the heavy tails of highlights.
constexpr double kPixelChi2Max = 1.5 * double(kReducedPasses - 1) / double(kReducedPasses - 3);
// The same passes moved one pixel (shifted_one_pixel) must exceed this. The cases' own
// regions sit in uniform patches, where a shift is invisible (uv_quad_quadrants gave
// 1.21, the two area cases 1.78 and 2.00: under kPixelChi2Max, so a misregistered
// image would have passed); with the edge probe (reference_util.h) every case but the
// uniform furnace gives 16 to 2200. 4x the bound: a shift is caught with room to spare.
constexpr double kShiftedChi2Min = 4 * kPixelChi2Max;

// Full check (tests/reference/check_all.sh): the criterion.
constexpr double kFullZ = 3.0;
constexpr int kFullPasses = 8;

// validate: a material compared with itself must report an error within noise.
constexpr double kSelfRelMseMax = 1e-3;

}  // namespace cl::test
