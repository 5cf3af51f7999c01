// The validation metrics: an exact simplification reports an error within noise, a
// biased one is detected, and the numbers follow from the images.
#include <catch2/catch.hpp>

#include <cmath>

#include "reference_util.h"
#include "render/validation.h"
#include "tolerances.h"

using namespace cl;
using namespace cl::test;

namespace {

std::unique_ptr<Material> expr(const std::string& e, SourceManager& sm, Diagnostics& diag) {
    auto m = load_expression(e, sm, diag);
    INFO(diag.format_all());
    REQUIRE(m);
    return m;
}

render::RenderOptions small_render() {
    render::RenderOptions opt;
    opt.width = 48;
    opt.height = 48;
    opt.spp = 32;
    opt.progress = false;
    return opt;
}

}  // namespace

TEST_CASE("validate: an exact simplification is within noise", "[validate]") {
    auto s = load_case_scene(case_scene("env_diffuse_color"));
    REQUIRE(s->scene);
    // Two equal diffuse lobes summed = one diffuse lobe of the summed weight.
    auto r = render::validate_materials(*s->scene, expr("color(0.4, 0.25, 0.1) * diffuse(N) + color(0.4, 0.25, 0.1) * diffuse(N)", s->sm, *s->diag),
                                        expr("color(0.8, 0.5, 0.2) * diffuse(N)", s->sm, *s->diag), small_render());
    const metrics::BiasNoise& e = r.error;
    INFO("relMSE " << e.of_means.relmse << " noise " << e.relmse_noise_ref << " + " << e.relmse_noise_test << " bias "
                   << e.relmse_bias << " +- " << e.relmse_bias_se);
    CHECK_FALSE(e.significant);
    CHECK_FALSE(e.exceeds(kSelfRelMseMax));
    CHECK(e.relmse_noise_ref > 0);
    CHECK(e.relmse_noise_test > 0);
    // Without bias, the error of the means is their noise.
    CHECK(e.of_means.relmse == Approx(e.relmse_noise_ref + e.relmse_noise_test).epsilon(0.5));
    CHECK(s->scene->objects[0].material);  // the scene's own material is restored
}

TEST_CASE("validate: a biased simplification is detected and measured", "[validate]") {
    auto s = load_case_scene(case_scene("furnace_diffuse_0p5"));
    REQUIRE(s->scene);
    auto r = render::validate_materials(*s->scene, expr("color(0.5) * diffuse(N)", s->sm, *s->diag),
                                        expr("color(0.4) * diffuse(N)", s->sm, *s->diag), small_render());
    const metrics::BiasNoise& e = r.error;
    INFO("relMSE " << e.of_means.relmse << " bias " << e.relmse_bias << " +- " << e.relmse_bias_se << " max "
                   << e.of_means.max_abs);
    CHECK(e.significant);
    CHECK(e.exceeds(1e-4));
    CHECK_FALSE(e.exceeds(0.1));
    // On the sphere the furnace gives exactly the albedo: 0.5 vs 0.4, so the per-pixel
    // error is 0.1 plus noise (largest on silhouette pixels), and RMSE is about 0.1 x
    // sqrt(sphere coverage).
    CHECK(e.of_means.max_abs >= 0.09);
    CHECK(e.of_means.max_abs < 0.5);
    CHECK(e.rmse_bias() > 0.03);
    CHECK(e.rmse_bias() < 0.1);
    // The bias relMSE on the sphere is 0.01 / (0.25 + 0.01) x coverage.
    CHECK(e.relmse_bias < 0.01 / 0.26);
    CHECK(e.relmse_bias > 0.2 * 0.01 / 0.26);
    // The false-colour map: black where the images agree (background), bright on the sphere.
    CHECK(r.error_map.at(0, 0).x == 0.0f);
    CHECK(luminance(r.error_map.at(24, 24)) > 0.2f);
}
