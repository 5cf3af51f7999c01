// The lobe dispatch of lobe.h (visit_model, a switch over the variant's index) and the
// one-visit Bsdf::add against what they replaced: std::visit on the model, and the three
// visits that read delta, pass-through and the scattering side. Every lobe of the
// catalog, at several roughnesses and IORs, must give the same floats bit for bit, and
// a one-lobe BSDF must select, refuse and let through exactly as the old rules say.
#include <catch2/catch.hpp>

#include <cstring>
#include <type_traits>
#include <variant>

#include "lobe_catalog.h"
#include "render/bsdf.h"
#include "render/rng.h"

using namespace cl::render;
using namespace cl::test;

namespace {

bool same_bits(float a, float b) { return std::memcmp(&a, &b, sizeof a) == 0; }
bool same_bits(Vec3 a, Vec3 b) { return same_bits(a.x, b.x) && same_bits(a.y, b.y) && same_bits(a.z, b.z); }

// Lobe's world-space operations as they were, through std::visit.
Rgb eval_pdf_by_visit(const Lobe& l, Vec3 wi, Vec3 wo, float* pdf) {
    Vec3 a = l.frame.to_local(wi), b = l.frame.to_local(wo);
    return std::visit(
        [&](const auto& m) -> Rgb {
            if constexpr (requires { m.eval_pdf(a, b, pdf); }) {
                return m.eval_pdf(a, b, pdf);
            } else {
                *pdf = m.pdf(a, b);
                return m.eval(a, b);
            }
        },
        l.model);
}

bool sample_by_visit(const Lobe& l, Vec3 wi, Vec3 u, LobeSample& s) {
    Vec3 a = l.frame.to_local(wi);
    bool ok = std::visit([&](const auto& m) { return m.sample(a, u, s); }, l.model);
    if (ok) s.wo = normalize(l.frame.to_world(s.wo));
    return ok;
}

// The side rule of Bsdf before the one-visit add (session 8's scattering_side).
enum class OldSide { Above, EitherNonGrazing, Any };
OldSide old_side(const LobeModel& model) {
    return std::visit(
        [](const auto& m) -> OldSide {
            using M = std::decay_t<decltype(m)>;
            if constexpr (std::is_same_v<M, DiffuseLobe> || std::is_same_v<M, OrenNayarLobe> ||
                          std::is_same_v<M, BurleyLobe> || std::is_same_v<M, SheenLobe> ||
                          std::is_same_v<M, PhongLobe> || std::is_same_v<M, WardLobe>) {
                return OldSide::Above;
            } else if constexpr (std::is_same_v<M, TranslucentLobe>) {
                return OldSide::EitherNonGrazing;
            } else if constexpr (std::is_same_v<M, MicrofacetLobe> || std::is_same_v<M, SpecularLobe>) {
                return m.transmit ? OldSide::EitherNonGrazing : OldSide::Above;
            } else {
                return OldSide::Any;
            }
        },
        model);
}

Vec3 random_dir(Rng& rng) {
    return normalize(Vec3(2 * rng.next() - 1, 2 * rng.next() - 1, 2 * rng.next() - 1 + 1e-3f));
}

}  // namespace

TEST_CASE("lobe dispatch: visit_model gives std::visit's floats for every lobe", "[lobes][dispatch]") {
    Rng rng(41, 2);
    size_t evals = 0, samples = 0;
    for (float roughness : {1e-3f, 0.3f, 1.0f})
        for (float ior : {1.0001f, 1.5f, 50.0f})
            for (const NamedLobe& l : lobe_catalog(roughness, ior)) {
                INFO(l.name << " roughness " << roughness << " ior " << ior);
                const Lobe lobe{Frame(random_dir(rng)), l.model};
                // is_delta by the switch, by std::visit and as the catalog says.
                const bool visit_delta =
                    std::visit([](const auto& m) { return std::decay_t<decltype(m)>::kDelta; }, l.model);
                REQUIRE(lobe.is_delta() == visit_delta);
                REQUIRE(lobe.is_delta() == l.delta);
                for (int k = 0; k < 300; ++k) {
                    const Vec3 wi = random_dir(rng), wo = random_dir(rng);
                    float p_new = -1, p_old = -2;
                    const Rgb f_new = lobe.eval_pdf(wi, wo, &p_new), f_old = eval_pdf_by_visit(lobe, wi, wo, &p_old);
                    REQUIRE(same_bits(f_new, f_old));
                    REQUIRE(same_bits(p_new, p_old));
                    REQUIRE(same_bits(lobe.eval(wi, wo), f_old));
                    REQUIRE(same_bits(lobe.pdf(wi, wo), p_old));
                    REQUIRE(same_bits(lobe.albedo(wi), std::visit([&](const auto& m) {
                                          return m.albedo(lobe.frame.to_local(wi));
                                      }, l.model)));
                    ++evals;
                    const Vec3 u(rng.next(), rng.next(), rng.next());
                    LobeSample s_new, s_old;
                    const bool ok_new = lobe.sample(wi, u, s_new), ok_old = sample_by_visit(lobe, wi, u, s_old);
                    REQUIRE(ok_new == ok_old);
                    if (!ok_new) continue;
                    REQUIRE(same_bits(s_new.wo, s_old.wo));
                    REQUIRE(same_bits(s_new.weight, s_old.weight));
                    REQUIRE(same_bits(s_new.pdf, s_old.pdf));
                    REQUIRE(same_bits(s_new.eta, s_old.eta));
                    REQUIRE(s_new.delta == s_old.delta);
                    REQUIRE(s_new.pass_through == s_old.pass_through);
                    ++samples;
                }
            }
    CHECK(evals > 20000);
    CHECK(samples > 10000);
}

// add() reads delta, pass-through and the side from one visit. A one-lobe BSDF shows
// all three: it is empty exactly where the old side rule refuses the viewer, has a
// smooth part exactly where a non-delta lobe is selected, and lets through its weight
// exactly when the lobe is transparent.
TEST_CASE("lobe dispatch: one-visit add records what the three visits did", "[lobes][dispatch]") {
    const Rgb w(0.7f, 0.25f, 0.5f);
    const Frame frame(normalize(Vec3(0.3f, -0.2f, 1.0f)));
    size_t checked = 0;
    for (float roughness : {0.0f, 0.3f})
        for (const NamedLobe& l : lobe_catalog(roughness, 1.5f)) {
            INFO(l.name << " roughness " << roughness);
            const bool old_delta = std::visit([](const auto& m) { return std::decay_t<decltype(m)>::kDelta; }, l.model);
            const bool old_pass = std::holds_alternative<TransparentLobe>(l.model);
            const OldSide side = old_side(l.model);
            // Viewers above, below and exactly in the tangent plane of the lobe's frame.
            for (float z : {0.6f, -0.6f, 0.0f}) {
                const Vec3 wi = normalize(frame.s * 0.8f + frame.n * z);
                const float zl = dot(wi, frame.n);
                const bool scatters = side == OldSide::Any || (side == OldSide::Above ? zl > 0 : zl != 0);
                Bsdf b;
                b.clear();
                b.add(frame, l.model, w);
                REQUIRE(b.size() == 1);
                b.prepare(wi);
                CHECK(b.empty() == !scatters);
                CHECK(b.has_smooth() == (scatters && !old_delta));
                const Rgb t = b.transmittance();
                CHECK(same_bits(t, old_pass ? w : Rgb(0.0f)));
                // The stored model is the one given, whatever its alternative's size.
                REQUIRE(b.lobe(0).model.index() == l.model.index());
                ++checked;
            }
        }
    CHECK(checked >= 60);
}
