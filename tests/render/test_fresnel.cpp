// The three-channel conductor Fresnel runs the scalar formula in SSE lanes with its two
// divisions folded into one; it must give the scalar result (the exact formula as
// written before the fold, the reference here) to float rounding, over a grid of
// cosines and complex IORs that includes the extremes, and stay in [0, 1].
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <vector>

#include "render/fresnel.h"

using namespace cl::render;

namespace {

bool same_bits(float a, float b) { return std::memcmp(&a, &b, sizeof(float)) == 0; }

}  // namespace

TEST_CASE("conductor Fresnel: the SSE form equals the scalar form to rounding", "[fresnel]") {
    const float inf = std::numeric_limits<float>::infinity(), nan = std::numeric_limits<float>::quiet_NaN();
    const std::vector<float> cosines = {0.0f, 1e-7f, 1e-3f, 0.1f, 0.5f, 0.70710677f, 0.99f, 1.0f, -0.5f, 1.5f};
    const std::vector<float> etas = {0.0f, 1e-6f, 0.18f, 0.42f, 1.0f, 1.5f, 2.9f, 50.0f, 1e6f, inf, nan};
    const std::vector<float> ks = {0.0f, 1e-6f, 2.4f, 3.6f, 10.0f, 1e6f, inf, nan};
    size_t checked = 0, differing = 0, in_range = 0, exact = 0;
    float worst = 0;
    for (float c : cosines)
        for (float e : etas)
            for (float k : ks) {
                // Each channel gets a different (eta, k) pair, so lanes are not all equal.
                Rgb eta(e, etas[(checked + 3) % etas.size()], etas[(checked + 7) % etas.size()]);
                Rgb kk(k, ks[(checked + 2) % ks.size()], ks[(checked + 5) % ks.size()]);
                Rgb f = fresnel_conductor(c, eta, kk);
                for (int ch = 0; ch < 3; ++ch) {
                    float ref = fresnel_conductor(c, eta[ch], kk[ch]);
                    // Relative to the value, with an absolute floor where the reflectance
                    // itself is a cancellation residue (eta near 1, k near 0).
                    const float err = std::fabs(f[ch] - ref) / std::max(ref, 1e-3f);
                    worst = std::max(worst, err);
                    if (!(err <= 1e-6f)) ++differing;
                    if (same_bits(f[ch], ref)) ++exact;
                    if (f[ch] >= 0.0f && f[ch] <= 1.0f) ++in_range;
                }
                ++checked;
            }
    INFO("worst relative difference " << worst << ", " << exact << " channel values bit-identical");
    CHECK(differing == 0);
    CHECK(in_range == 3 * checked);
    // Gold at normal incidence, a plain value the formula must reach.
    Rgb gold = fresnel_conductor(1.0f, Rgb(0.18f, 0.42f, 1.37f), Rgb(3.42f, 2.35f, 1.77f));
    CHECK(gold.x == Approx(((0.18f - 1) * (0.18f - 1) + 3.42f * 3.42f) / ((0.18f + 1) * (0.18f + 1) + 3.42f * 3.42f)).epsilon(1e-5));
    CHECK(gold.x > gold.z);
    INFO(checked << " cases, " << in_range << " channel values in [0, 1]");
    CHECK(checked == cosines.size() * etas.size() * ks.size());
}
