// `closure-lod simplify FILE --target T --bake DIR`, through its library entry
// points: the shader is rewritten to the target, its arguments are baked
// (bake::bake_material, which the command calls), the result is printed as OSL,
// re-parsed, and its closure arguments are evaluated at random UVs against those
// of the unbaked simplified material.
#include <catch2/catch.hpp>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>

#include "../test_image_files.h"
#include "bake/material_bake.h"
#include "bake/targets.h"
#include "emit/emit_osl.h"
#include "eval/texture.h"
#include "eval_test_util.h"
#include "frontend/frontend.h"
#include "rewrite/rewriter.h"
#include "rewrite/rule_set.h"

using namespace cl;
namespace fs = std::filesystem;

namespace {

constexpr int kRes = 64;        // the input textures
constexpr int kBakeRes = 256;   // the bake: finer, so that its bilinear lookup follows the
                                // (non-linear) simplified fields between input texels

// A float RGB input texture: smooth, or the constant `flat` when flat >= 0.
void write_input(const fs::path& path, float flat = -1.0f) {
    std::vector<float> px(size_t(kRes) * kRes * 3);
    for (int y = 0; y < kRes; ++y)
        for (int x = 0; x < kRes; ++x)
            for (int c = 0; c < 3; ++c)
                px[(size_t(y) * kRes + x) * 3 + c] =
                    flat >= 0 ? flat : 0.5f + 0.3f * std::sin(0.15f * float(x * (c + 1)) + 0.1f * float(y));
    cl::test::write_float_image(path.string(), kRes, kRes, 3, px.data());
}

const char* kShader = R"(
surface tiles(color tint = color(0.9, 0.8, 0.7))
{
    color base = texture("base.exr", u, v);
    float rough = texture("flat.exr", u, v);
    float n = noise("perlin", u * 3.0, v * 3.0);
    color albedo = tint * mix(base, color(0.2, 0.3, 0.4), 0.3 + 0.2 * n);
    Ci = albedo * diffuse(N) + 0.2 * microfacet("ggx", N, rough * rough, 1.5, 0);
}
)";

// Every numeric closure argument of m, by the names the baker gives them.
std::map<std::string, TermId> closure_arguments(const Material& m) {
    std::map<std::string, TermId> f;
    for (const bake::BakeTarget& t : bake::closure_argument_targets(m, m.root)) f[t.name] = t.term;
    for (const bake::FoldedConstant& c : bake::constant_arguments(m, m.root)) f[c.name] = c.constant;
    return f;
}

}  // namespace

TEST_CASE("simplify --bake: the baked simplified material re-parses and matches the unbaked one", "[bake][cli]") {
    const fs::path dir = test::fresh_temp_dir("simplify_bake", "cli");
    write_input(dir / "base.exr");
    write_input(dir / "flat.exr", 0.3f);
    { std::ofstream(dir / "tiles.osl") << kShader; }

    SourceManager sm;
    Diagnostics diag(sm);
    auto rs = rw::load_rule_set(rw::rules_path_for_target("metallic_roughness"), sm, diag);
    REQUIRE(rs);
    auto m = test::load_shader(dir / "tiles.osl", sm);
    rw::RewriteResult simplified = rw::rewrite(*m, *rs);
    REQUIRE(simplified.form.state >= 0);

    // What `simplify --bake` does: bake the simplified material in place.
    Material baked = simplified.material;
    bake::BakeOptions o;
    o.out_dir = (dir / "out").string();
    o.resolution = kBakeRes;
    o.progress = false;
    o.compile.texture_roots = {dir.string()};
    // Three arguments bake to constant textures (weights of 0, 1 and 0.2). Folded,
    // the builder then simplifies the closures and the arguments no longer pair up
    // by name, so this comparison keeps them as textures; their folding is checked
    // at the end.
    o.fold_constant_bakes = false;
    bake::BakeResult br = bake::bake_material(baked, o);
    REQUIRE(!br.summary.textures.empty());
    for (const bake::BakedTexture& t : br.summary.textures) {
        CHECK(fs::exists(t.path));
        CHECK(t.width == kBakeRes);
    }
    // The constant input texture folds (the roughness gets no texture), and the
    // summary names the arguments that are constants.
    REQUIRE(br.summary.folded_textures.size() == 1);
    CHECK(br.summary.folded_textures[0].find("flat.exr") != std::string::npos);
    CHECK_FALSE(br.summary.constants.empty());
    CHECK(br.summary.report().find("folded to the constant") != std::string::npos);

    // The OSL reads the baked textures and re-parses.
    const std::string osl = emit_osl(baked);
    INFO(osl);
    for (const bake::BakedTexture& t : br.summary.textures) CHECK(osl.find(t.path) != std::string::npos);
    CHECK(osl.find("\"base.exr\"") == std::string::npos);
    CHECK(osl.find("\"flat.exr\"") == std::string::npos);
    CHECK(osl.find("noise") == std::string::npos);
    { std::ofstream(dir / "out" / "tiles_baked.osl") << osl; }
    auto back = test::load_shader(dir / "out" / "tiles_baked.osl", sm);
    rw::RewriteResult again = rw::rewrite(*back, *rs);
    CHECK(again.form.name == simplified.form.name);

    // Every closure argument agrees at random UVs (away from the border half-texel of
    // the inputs, where their lookups blend with black).
    auto want = closure_arguments(simplified.material), got = closure_arguments(*back);
    std::string names;
    for (const auto& [n, t] : want) names += n + (got.count(n) ? " " : " (missing after the bake) ");
    INFO("arguments: " << names);
    INFO(br.summary.report());
    REQUIRE(want.size() >= 4);
    REQUIRE(got.size() == want.size());
    constexpr size_t kPoints = 400;
    std::mt19937 rng(3);
    std::uniform_real_distribution<float> d(0.02f, 0.98f);
    std::vector<float> us(kPoints), vs(kPoints);
    for (size_t i = 0; i < kPoints; ++i) us[i] = d(rng), vs[i] = d(rng);
    eval::Inputs in;
    in.n = kPoints, in.u = us.data(), in.v = vs.data();
    eval::TextureCache cache;
    eval::CompileOptions co;
    co.textures = &cache;
    co.texture_roots = {dir.string()};
    size_t varying = 0;
    for (const auto& [name, id] : want) {
        INFO(name);
        REQUIRE(got.count(name));
        auto a = test::run_roots(simplified.material, {id}, in, co);
        const int nch = is_triple(simplified.material.term(id).type) ? 3 : 1;
        auto b = test::run_roots(*back, {got[name]}, in, co);
        float lo = a[0][0][0], hi = lo;
        for (size_t i = 0; i < kPoints; ++i)
            for (int c = 0; c < nch; ++c) {
                REQUIRE(b[0][c][i] == Approx(a[0][c][i]).margin(4e-3));
                lo = std::min(lo, a[0][c][i]), hi = std::max(hi, a[0][c][i]);
            }
        varying += hi - lo > 0.05f;
    }
    CHECK(varying >= 1);  // the comparison covers a baked, varying field

    // With folding (the default), the constant bakes become their values.
    Material folded = simplified.material;
    o.fold_constant_bakes = true;
    o.out_dir = (dir / "out_folded").string();
    bake::BakeResult fr = bake::bake_material(folded, o);
    INFO(fr.summary.report());
    size_t baked_constants = 0;
    for (const bake::FoldedConstant& c : fr.summary.constants) {
        if (!c.baked) continue;
        ++baked_constants;
        // The unbaked argument is that constant at every random point.
        auto a = test::run_roots(simplified.material, {want.at(c.name)}, in, co);
        const int nch = is_triple(simplified.material.term(want.at(c.name)).type) ? 3 : 1;
        for (size_t i = 0; i < kPoints; ++i)
            for (int ch = 0; ch < nch; ++ch) REQUIRE(a[0][ch][i] == Approx(c.value[ch]).margin(1e-4));
    }
    CHECK(baked_constants == 3);
    CHECK(fr.summary.textures.size() + baked_constants == br.summary.textures.size());
    fs::remove_all(dir);
}
