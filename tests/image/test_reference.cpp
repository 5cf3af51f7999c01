// Agreement with the Mitsuba 3 reference images (../shared/reference), at reduced cost:
// every case's regions, plus a window across an edge (edge_probe), rendered as crops;
// region means compared within noise, and the pixel chi2 checked both as rendered and,
// to show it would catch a misregistered image, one pixel off (tolerances.h). The
// hidden test "[.full]" renders the whole film of every case and prints the agreement
// table (tests/reference/check_all.sh runs it).
#include <catch2/catch.hpp>

#include <cstdio>
#include <cstdlib>

#include "reference_util.h"
#include "tolerances.h"

using namespace cl;
using namespace cl::test;

namespace {

void print_regions(const std::string& name, const render::CaseAgreement& a) {
    for (const auto& r : a.regions)
        std::printf("%-26s %-22s ours (%.4g, %.4g, %.4g) ref (%.4g, %.4g, %.4g) z (%+.2f, %+.2f, %+.2f) %s\n",
                    name.c_str(), r.name.c_str(), r.ours.x, r.ours.y, r.ours.z, r.ref.x, r.ref.y, r.ref.z, r.z.x,
                    r.z.y, r.z.z, r.pass ? "ok" : "FAIL");
}

}  // namespace

TEST_CASE("reference cases: region means agree with Mitsuba at reduced cost", "[reference]") {
    for (const std::string& name : reference_case_names()) {
        DYNAMIC_SECTION(name) {
            render::ReferenceCase ref;
            std::string err;
            REQUIRE(render::load_reference_case(reference_dir(), name, ref, err));
            auto s = load_case_scene(case_scene(name));
            INFO(s->errors);
            REQUIRE(s->world);
            REQUIRE(s->scene->film.width == ref.width);
            REQUIRE(s->scene->film.height == ref.height);
            std::vector<Rect> crops;
            std::vector<std::string> names;
            for (const auto& r : ref.regions) {
                if (r.name == "full_image") continue;  // the whole film: left to the full check
                crops.push_back({r.x0, r.y0, r.x1, r.y1});
                names.push_back(r.name);
            }
            // Plus a window across an edge, where the shift check below can see a shift.
            ref.regions.push_back(edge_probe(ref));
            const render::ReferenceRegion& probe = ref.regions.back();
            crops.push_back({probe.x0, probe.y0, probe.x1, probe.y1});
            names.push_back(probe.name);
            INFO(name << ": edge probe [" << probe.x0 << ", " << probe.x1 << ") x [" << probe.y0 << ", " << probe.y1 << ")");
            auto passes = render_passes(*s->world, kReducedSpp, kReducedPasses, crops);
            auto a = render::compare_to_reference(ref, passes, kRelTol, kReducedZ, names);
            if (!a.pass || std::getenv("CL_REF_PRINT")) print_regions(name, a);  // the table on demand
            REQUIRE(a.regions.size() == names.size());
            for (const auto& r : a.regions) {
                INFO(name << " region " << r.name << ": ours " << r.ours.x << " " << r.ours.y << " " << r.ours.z
                          << " ref " << r.ref.x << " " << r.ref.y << " " << r.ref.z << " z " << r.z.x << " " << r.z.y
                          << " " << r.z.z);
                CHECK(r.pass);
            }
            // The image within noise, pixel by pixel over the regions: a misregistered, flipped
            // or wrongly filtered image gives a chi2 far above the pure-noise level.
            INFO(name << ": pixel chi2 " << a.pixel_chi2 << " over " << a.chi2_pixels << " pixels");
            CHECK(a.chi2_pixels > 0);
            CHECK(a.pixel_chi2 <= kPixelChi2Max);
            // The same passes one pixel off must fail that bound, or the chi2 could not tell
            // a misregistered image from noise (the edge probe is where it can). Only the
            // furnace is exempt: its image is uniform, so a shift changes nothing.
            if (name != "furnace_diffuse_0p5") {
                auto moved = render::compare_to_reference(ref, shifted_one_pixel(passes, crops), kRelTol, kReducedZ, names);
                INFO(name << ": pixel chi2 one pixel off " << moved.pixel_chi2);
                if (std::getenv("CL_REF_PRINT"))
                    std::printf("%-26s pixel chi2 %.3f, one pixel off %.3f\n", name.c_str(), a.pixel_chi2, moved.pixel_chi2);
                CHECK(moved.pixel_chi2 > kShiftedChi2Min);
            }
        }
    }
}

TEST_CASE("reference cases: full films, agreement table", "[.full]") {
    // CL_REF_SPP overrides the case's spp (the full check at the reference spp takes long).
    const char* spp_env = std::getenv("CL_REF_SPP");
    const char* only = std::getenv("CL_REF_CASE");
    std::printf("%-26s %-22s %-32s %-32s %-26s %s\n", "case", "region", "ours (mean RGB)", "Mitsuba (mean RGB)",
                "z (R, G, B)", "pass");
    bool all = true;
    for (const std::string& name : reference_case_names()) {
        if (only && name != only) continue;
        render::ReferenceCase ref;
        std::string err;
        REQUIRE(render::load_reference_case(reference_dir(), name, ref, err));
        auto s = load_case_scene(case_scene(name));
        REQUIRE(s->world);
        int spp = spp_env ? std::atoi(spp_env) : ref.spp;
        auto t0 = std::chrono::steady_clock::now();
        auto passes = render_passes(*s->world, spp, kFullPasses);
        double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        auto a = render::compare_to_reference(ref, passes, kRelTol, kFullZ);
        for (const auto& r : a.regions)
            std::printf("%-26s %-22s (%9.4f, %9.4f, %9.4f) (%9.4f, %9.4f, %9.4f) (%+6.2f, %+6.2f, %+6.2f) %s\n",
                        name.c_str(), r.name.c_str(), r.ours.x, r.ours.y, r.ours.z, r.ref.x, r.ref.y, r.ref.z, r.z.x,
                        r.z.y, r.z.z, r.pass ? "ok" : "FAIL");
        // Pure noise gives about 1 (1.03-1.07: Mitsuba's 32-64 passes) when Mitsuba's noise
        // dominates a pixel's variance, up to (k-1)/(k-3) when ours does: our standard error
        // comes from our k passes, so d / se is a t statistic with k-1 degrees of freedom.
        std::printf("%-26s pixel chi2 %.3f over %zu pixels (pure noise: about 1 to %.2f; the reduced test's bound "
                    "%.2f); %d spp in %.1f s (Mitsuba %d spp in %.1f s)\n\n",
                    name.c_str(), a.pixel_chi2, a.chi2_pixels, double(kFullPasses - 1) / double(kFullPasses - 3),
                    kPixelChi2Max, spp, secs, ref.spp, ref.reference_seconds);
        std::fflush(stdout);
        all = all && a.pass;
    }
    CHECK(all);
}
