#include <algorithm>
#include <catch2/catch.hpp>
#include <filesystem>
#include <string>
#include <vector>

#include "core/diagnostics.h"
#include "core/source_manager.h"
#include "frontend/preprocessor.h"

using namespace cl;
namespace fs = std::filesystem;

namespace {

const std::string kCorpus = std::string(CL_SHARED_DIR) + "/corpus";

// The include paths of ../shared/corpus/README.md, per folder.
std::vector<std::string> corpus_include_dirs(const std::string& rel) {
    auto starts = [&](const char* p) { return rel.rfind(p, 0) == 0; };
    if (starts("osl/")) return {kCorpus + "/osl/include"};
    if (starts("materialx/")) return {kCorpus + "/materialx/include", kCorpus + "/osl/include"};
    if (starts("cycles/")) return {kCorpus + "/cycles/include", kCorpus + "/osl/include"};
    return {};
}

std::vector<std::string> corpus_shaders() {
    std::vector<std::string> out;
    if (!fs::is_directory(kCorpus)) return out;
    for (const auto& e : fs::recursive_directory_iterator(kCorpus))
        if (e.is_regular_file() && e.path().extension() == ".osl")
            out.push_back(e.path().string().substr(kCorpus.size() + 1));
    std::sort(out.begin(), out.end());
    return out;
}

}  // namespace

TEST_CASE("pp corpus: every corpus shader preprocesses cleanly", "[pp][corpus]") {
    std::vector<std::string> shaders = corpus_shaders();
    REQUIRE(shaders.size() == 179);  // the count in the corpus README
    size_t clean = 0;
    for (const std::string& rel : shaders) {
        if (rel == "appleseed/shaders/as_metal.osl") continue;  // tested below
        SourceManager sm;
        Diagnostics diag(sm);
        PreprocessOptions opt;
        opt.include_dirs = corpus_include_dirs(rel);
        std::optional<uint32_t> id = sm.load(kCorpus + "/" + rel);
        REQUIRE(id);
        TokenList toks = preprocess(*id, sm, diag, opt);
        INFO(rel << "\n" << diag.format_all());
        CHECK(diag.all().empty());
        CHECK(toks.size() > 10);
        CHECK(toks.back().kind == Tok::End);
        clean += diag.all().empty();
    }
    CHECK(clean == 178);
}

TEST_CASE("pp corpus: MaterialX shaders take the OSL 1.14 branch and keep header locations",
          "[pp][corpus]") {
    SourceManager sm;
    Diagnostics diag(sm);
    PreprocessOptions opt;
    opt.include_dirs = corpus_include_dirs("materialx/");
    std::string path = kCorpus + "/materialx/osl/standard_surface_default.osl";
    TokenList toks = preprocess(*sm.load(path), sm, diag, opt);
    REQUIRE(diag.all().empty());
    // mx_funcs.h declares the 4-argument subsurface_bssrdf only for OSL >= 1.14.
    bool from_header = false, from_shader = false;
    for (const Token& t : toks) {
        std::string file = sm.name(t.loc.file);
        from_header |= file.find("materialx/include/mx_funcs.h") != std::string::npos;
        from_shader |= file == path;
    }
    CHECK(from_header);
    CHECK(from_shader);
    // `#define BSDF closure color` expands with the use's location.
    auto bsdf = std::find_if(toks.begin(), toks.end(), [&](const Token& t) {
        return t.text == "closure" && t.expanded_from.valid() && sm.name(t.loc.file) == path;
    });
    REQUIRE(bsdf != toks.end());
    CHECK(sm.line(bsdf->loc.file, bsdf->loc.line).find("BSDF") != std::string_view::npos);
}

TEST_CASE("pp corpus: ubersurface's TEXTURE_PARAMS macro", "[pp][corpus]") {
    SourceManager sm;
    Diagnostics diag(sm);
    PreprocessOptions opt;
    opt.include_dirs = corpus_include_dirs("osl/");
    TokenList toks =
        preprocess(*sm.load(kCorpus + "/osl/src_shaders/ubersurface.osl"), sm, diag, opt);
    REQUIRE(diag.all().empty());
    size_t i = 0;
    while (i < toks.size() && toks[i].text != "Texture_Diffuse_Wrap_Mode") ++i;
    REQUIRE(i + 3 < toks.size());
    CHECK(toks[i - 1].text == "string");
    CHECK(toks[i + 2].kind == Tok::StringLit);
    CHECK(toks[i + 2].text == "periodic");
    CHECK(toks[i + 3].text == "[[");
    auto page = std::find_if(toks.begin() + i, toks.end(),
                             [](const Token& t) { return t.kind == Tok::StringLit && t.text == "Diffuse"; });
    CHECK(page != toks.end());
}

TEST_CASE("pp corpus: appleseed as_metal.osl names its missing header", "[pp][corpus]") {
    SourceManager sm;
    Diagnostics diag(sm);
    std::string path = kCorpus + "/appleseed/shaders/as_metal.osl";
    preprocess(*sm.load(path), sm, diag, {});
    REQUIRE(diag.error_count() == 1);
    CHECK(diag.format_all().find(path + ":29:10: error: cannot find include file "
                                        "'appleseed/math/as_math_helpers.h' (searched: ") == 0);
}
