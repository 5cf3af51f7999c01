// Image tests from real simplifications. Every folder tests/image/<case>/ holds a
// case.json naming a corpus shader (path relative to the folder) and a rewriter target;
// the test rewrites the shader with the shipped rule set, renders the original and the
// simplified material with validate's entry point (render::validate_materials) and
// checks the bias relMSE it reports against tests/image/tolerances.json, the one place
// that holds the bounds: below max_bias_relmse for a good simplification, significant
// and above min_bias_relmse for a poor one, so each case can fail either way.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include "reference_util.h"
#include "render/validation.h"
#include "rewrite/rewriter.h"

using namespace cl;
using namespace cl::test;
namespace fs = std::filesystem;

namespace {

const fs::path kImageDir = fs::path(CL_TEST_DATA) / "image";

nlohmann::json read_json(const fs::path& p) {
    std::ifstream in(p);
    INFO("reading " << p.string());
    REQUIRE(in);
    return nlohmann::json::parse(in);
}

std::vector<std::string> case_folders() {
    std::vector<std::string> out;
    for (const auto& e : fs::directory_iterator(kImageDir))
        if (e.is_directory() && fs::exists(e.path() / "case.json")) out.push_back(e.path().filename().string());
    std::sort(out.begin(), out.end());
    return out;
}

}  // namespace

TEST_CASE("image tests: every case folder has its tolerance and the other way round", "[image]") {
    nlohmann::json tol = read_json(kImageDir / "tolerances.json");
    std::vector<std::string> folders = case_folders();
    REQUIRE(folders.size() >= 6);
    for (const std::string& name : folders) {
        INFO(name);
        CHECK(tol["cases"].contains(name));
    }
    for (const auto& [name, t] : tol["cases"].items()) {
        INFO(name);
        CHECK(std::find(folders.begin(), folders.end(), name) != folders.end());
        CHECK(int(t.contains("max_bias_relmse")) + int(t.contains("min_bias_relmse")) == 1);
    }
}

TEST_CASE("image tests: original vs simplified corpus materials, error as validate reports it", "[image]") {
    nlohmann::json tol = read_json(kImageDir / "tolerances.json");
    render::RenderOptions opt;
    opt.width = tol["width"].get<int>();
    opt.height = tol["height"].get<int>();
    opt.spp = tol["spp"].get<int>();
    opt.progress = false;
    for (const std::string& name : case_folders()) {
        DYNAMIC_SECTION(name) {
            const nlohmann::json& t = tol["cases"][name];
            nlohmann::json c = read_json(kImageDir / name / "case.json");
            const std::string shader = (kImageDir / name / c["shader"].get<std::string>()).lexically_normal().string();
            const std::string target = c["target"].get<std::string>();

            auto s = load_case_scene((kImageDir / tol["scene"].get<std::string>()).string());
            INFO(s->errors);
            REQUIRE(s->scene);
            render::MaterialSpec spec;
            spec.shader_path = shader;
            std::unique_ptr<Material> original = render::load_material_with_frontend(spec, s->sm, *s->diag);
            auto rules = rw::load_rule_set(rw::rules_path_for_target(target), s->sm, *s->diag);
            INFO(s->diag->format_all());
            REQUIRE(original);
            REQUIRE(rules);
            rw::RewriteResult simplified = rw::rewrite(*original, *rules);
            REQUIRE(simplified.material.root != kNoTerm);

            render::ValidationResult r = render::validate_materials(
                *s->scene, std::move(original), std::make_unique<Material>(std::move(simplified.material)), opt);
            const metrics::BiasNoise& e = r.error;
            INFO(name << " (" << shader << " -> " << target << "): bias relMSE " << e.relmse_bias << " +- "
                      << e.relmse_bias_se << ", relMSE " << e.of_means.relmse << ", noise " << e.relmse_noise_ref
                      << " + " << e.relmse_noise_test);
            REQUIRE(std::isfinite(e.of_means.relmse));
            CHECK(e.relmse_noise_ref > 0);  // the renders are real, noisy images
            if (t.contains("max_bias_relmse")) {
                double max = t["max_bias_relmse"].get<double>();
                CHECK(e.relmse_bias <= max);
                CHECK_FALSE(e.exceeds(max));  // validate --max-error passes
            } else {
                double min = t["min_bias_relmse"].get<double>();
                CHECK(e.significant);
                CHECK(e.relmse_bias >= min);
                CHECK(e.exceeds(0.5 * min));  // validate --max-error fails
            }
        }
    }
}
