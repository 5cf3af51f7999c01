// Round trip over the corpus: shader -> Material -> emit_osl -> Material gives the same
// DAG (dag_compare.h), for the root closure and every output.
#include <algorithm>
#include <catch2/catch.hpp>
#include <filesystem>
#include <string>
#include <vector>

#include "dag_compare.h"
#include "emit/emit_osl.h"
#include "frontend/frontend.h"
#include "pp_test_util.h"

using namespace cl;
namespace fs = std::filesystem;

namespace {

const std::string kCorpus = std::string(CL_SHARED_DIR) + "/corpus";

struct RoundTrip {
    bool loaded = false;
    bool reparsed = false;
    bool same = false;
    std::string detail;
};

RoundTrip round_trip(const std::string& path, const test::ScratchDir& dir) {
    RoundTrip r;
    SourceManager sm;
    Diagnostics diag(sm);
    std::unique_ptr<Material> a = load_shader_file(path, sm, diag);
    if (!a) {
        r.detail = diag.format_all();
        return r;
    }
    r.loaded = true;
    std::string src = emit_osl(*a);
    std::string tmp = dir.write(fs::path(path).filename().string(), src);
    SourceManager sm2;
    Diagnostics diag2(sm2);
    std::unique_ptr<Material> b = load_shader_file(tmp, sm2, diag2);
    if (!b || diag2.has_errors()) {
        r.detail = src + "\n" + diag2.format_all();
        return r;
    }
    r.reparsed = true;
    test::DagClasses classes;
    std::vector<int> ca = classes.classify(*a), cb = classes.classify(*b);
    r.same = (a->root == kNoTerm) == (b->root == kNoTerm) &&
             (a->root == kNoTerm || ca[a->root] == cb[b->root]) && a->outputs.size() == b->outputs.size();
    for (size_t i = 0; r.same && i < a->outputs.size(); ++i)
        r.same = a->outputs[i].name == b->outputs[i].name &&
                 (a->outputs[i].value == kNoTerm) == (b->outputs[i].value == kNoTerm) &&
                 (a->outputs[i].value == kNoTerm || ca[a->outputs[i].value] == cb[b->outputs[i].value]);
    if (!r.same) r.detail = src + "\n---- re-emitted:\n" + emit_osl(*b);
    return r;
}

}  // namespace

TEST_CASE("round trip: emit_osl re-parses to the same DAG for every corpus shader", "[roundtrip][corpus]") {
    std::vector<std::string> shaders;
    for (const auto& e : fs::recursive_directory_iterator(kCorpus))
        if (e.is_regular_file() && e.path().extension() == ".osl") shaders.push_back(e.path().string());
    std::sort(shaders.begin(), shaders.end());
    REQUIRE(shaders.size() == 179);
    test::ScratchDir dir;
    size_t loaded = 0, same = 0;
    std::vector<std::string> not_loaded;
    for (const std::string& path : shaders) {
        std::string rel = path.substr(kCorpus.size() + 1);
        RoundTrip r = round_trip(path, dir);
        if (!r.loaded) {
            not_loaded.push_back(rel);
            continue;
        }
        ++loaded;
        INFO(rel << "\n" << r.detail);
        CHECK(r.reparsed);
        CHECK(r.same);
        same += r.same;
    }
    // Parse failures are the front-end tests' business; they are listed here only so a
    // drop in coverage shows. as_metal.osl's header is missing from the corpus.
    std::string list;
    for (const std::string& s : not_loaded) list += "  " + s + "\n";
    INFO("corpus shaders that do not load:\n" << list);
    CHECK(loaded + not_loaded.size() == shaders.size());
    CHECK(loaded >= 170);
    CHECK(same == loaded);
}
