#pragma once
// Agreement of our renders with an external reference image set (the Mitsuba set in
// ../shared/reference): region means with standard errors from independent passes,
// z-scores, and the per-pixel normalised squared error
//   chi2 = mean over pixels and channels of (ours - ref)^2 / (se_ours^2 + se_ref^2),
// which is about 1 when the two agree within noise.
#include <string>
#include <vector>

#include "render/image.h"

namespace cl::render {

struct ReferenceRegion {
    std::string name;
    int x0 = 0, y0 = 0, x1 = 0, y1 = 0;  // [x0, x1) x [y0, y1)
    Rgb ref_mean, ref_se;
};

struct ReferenceCase {
    std::string name;
    int width = 0, height = 0, spp = 0;
    double reference_seconds = 0;
    std::vector<ReferenceRegion> regions;  // the case's rectangles, plus "full_image"
    ImageRgb image, stderr_image;
};

// Reads cases/<name>.json with its image and standard-error map from `reference_dir`.
bool load_reference_case(const std::string& reference_dir, const std::string& name, ReferenceCase& c,
                         std::string& error);

struct RegionAgreement {
    std::string name;
    Rgb ours, ours_se, ref, ref_se, z;
    bool pass = false;
};

struct CaseAgreement {
    std::vector<RegionAgreement> regions;
    double pixel_chi2 = 0;  // over pixels where some standard error is positive
    size_t chi2_pixels = 0;
    bool pass = true;
};

// Region mean of the mean of `passes` and its standard error from the spread of the
// passes (K >= 2 independent renders of equal spp).
void region_stats(const std::vector<ImageRgb>& passes, int x0, int y0, int x1, int y1, Rgb* mean, Rgb* se);

// A region passes when, per channel, |ours - ref| <= max(rel_tol |ref|, z_tol sigma)
// with sigma = sqrt(se_ours^2 + se_ref^2). With `only_regions`, only those regions are
// compared, and the pixel chi2 covers only their pixels (crop renders leave the rest 0).
CaseAgreement compare_to_reference(const ReferenceCase& c, const std::vector<ImageRgb>& passes, double rel_tol,
                                   double z_tol, const std::vector<std::string>& only_regions = {});

}  // namespace cl::render
