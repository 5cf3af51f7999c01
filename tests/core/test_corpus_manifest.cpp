// The material corpus of shaders/ (issues 3 and 6): the manifest is complete and
// sorted, the corpus is as large as the issue asks, every catalog closure is called
// by one of the project's own materials, the textures they read exist, and every
// own material goes through the front-end.
#include <algorithm>
#include <cctype>
#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "algebra/catalog.h"
#include "frontend/frontend.h"

namespace fs = std::filesystem;

namespace {

const fs::path kShaders = CL_SHADERS_DIR;
const char* const kOwnFolders[] = {"generated", "materials", "extremes", "examples"};

std::string read_file(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    std::ostringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

std::vector<std::string> manifest() {
    std::vector<std::string> lines;
    std::ifstream in(kShaders / "manifest.txt");
    for (std::string line; std::getline(in, line);)
        if (!line.empty()) lines.push_back(line);
    return lines;
}

bool is_own(const std::string& entry) { return entry.rfind("../", 0) != 0; }

std::vector<std::string> own_entries() {
    std::vector<std::string> own;
    for (const std::string& e : manifest())
        if (is_own(e)) own.push_back(e);
    return own;
}

// The names a source calls: identifiers followed by '(' outside comments and string
// literals, except the name in a renderer-builtin declaration (`closure color f(...)`).
// One linear scan; std::regex over the 500 KB extremes took seconds.
std::set<std::string> called_names(const std::string& src) {
    std::set<std::string> names;
    std::string prev2, prev1;  // the two identifiers before the current one
    size_t i = 0, n = src.size();
    auto ident_char = [](char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_'; };
    while (i < n) {
        char c = src[i];
        if (c == '/' && i + 1 < n && src[i + 1] == '/') {
            i = src.find('\n', i);
            if (i == std::string::npos) break;
        } else if (c == '/' && i + 1 < n && src[i + 1] == '*') {
            i = src.find("*/", i + 2);
            if (i == std::string::npos) break;
            i += 2;
        } else if (c == '"') {
            for (++i; i < n && src[i] != '"'; ++i)
                if (src[i] == '\\') ++i;
            ++i;
        } else if (ident_char(c) && !std::isdigit(static_cast<unsigned char>(c))) {
            size_t start = i;
            while (i < n && ident_char(src[i])) ++i;
            std::string word = src.substr(start, i - start);
            size_t j = i;
            while (j < n && std::isspace(static_cast<unsigned char>(src[j]))) ++j;
            bool declared = prev2 == "closure" && prev1 == "color";
            if (j < n && src[j] == '(' && !declared) names.insert(word);
            prev2 = std::move(prev1);
            prev1 = std::move(word);
        } else {
            if (!std::isspace(static_cast<unsigned char>(c))) prev2.clear(), prev1.clear();
            ++i;
        }
    }
    return names;
}

}  // namespace

TEST_CASE("corpus manifest is sorted, unique and every entry exists", "[corpus]") {
    std::vector<std::string> m = manifest();
    REQUIRE(m.size() >= 600);
    CHECK(std::is_sorted(m.begin(), m.end()));
    CHECK(std::adjacent_find(m.begin(), m.end()) == m.end());
    std::vector<std::string> missing;
    for (const std::string& e : m)
        if (!fs::is_regular_file(kShaders / e)) missing.push_back(e);
    INFO("missing: " << (missing.empty() ? "" : missing.front()));
    CHECK(missing.empty());
}

TEST_CASE("every own material file is in the manifest", "[corpus]") {
    std::vector<std::string> m = manifest();
    std::set<std::string> listed(m.begin(), m.end());
    size_t files = 0;
    for (const char* folder : kOwnFolders) {
        for (const auto& f : fs::directory_iterator(kShaders / folder)) {
            if (f.path().extension() != ".osl") continue;
            ++files;
            std::string rel = std::string(folder) + "/" + f.path().filename().string();
            INFO(rel);
            CHECK(listed.count(rel) == 1);
        }
    }
    CHECK(files == own_entries().size());
}

TEST_CASE("corpus has the size and shape the issues ask for", "[corpus]") {
    std::map<std::string, size_t> per_folder;
    for (const std::string& e : own_entries()) ++per_folder[e.substr(0, e.find('/'))];
    CHECK(per_folder["generated"] >= 560);
    CHECK(per_folder["materials"] >= 40);
    CHECK(per_folder["extremes"] >= 12);
    CHECK(per_folder["examples"] >= 1);
    CHECK(fs::is_regular_file(kShaders / "examples/car_paint.osl"));

    // Generated files are realistic-sized shaders (10-120 lines), and every
    // hand-written or extreme material says what it is in a header comment.
    for (const std::string& e : own_entries()) {
        std::string src = read_file(kShaders / e);
        INFO(e);
        CHECK(src.rfind("//", 0) == 0);
        if (e.rfind("generated/", 0) == 0) {
            auto lines = std::count(src.begin(), src.end(), '\n');
            CHECK(lines >= 10);
            CHECK(lines <= 120);
        }
        if (e.rfind("extremes/", 0) == 0) CHECK(src.rfind("// EXTREME: ", 0) == 0);
    }
}

TEST_CASE("every catalog closure is called by one of the project's own materials", "[corpus]") {
    std::vector<std::set<std::string>> calls;
    for (const std::string& e : own_entries()) calls.push_back(called_names(read_file(kShaders / e)));
    auto files_calling = [&](const std::string& name) {
        return std::count_if(calls.begin(), calls.end(), [&](const auto& c) { return c.count(name) > 0; });
    };
    std::set<std::string> names;
    for (const cl::ClosureDecl& d : cl::Catalog::builtin().all()) names.insert(d.name);
    REQUIRE(names.size() >= 50);
    for (const std::string& name : names) {
        INFO(name);
        CHECK(files_calling(name) >= 1);
    }
    // The transparent cutout idiom and layering are everywhere, not a token use.
    CHECK(files_calling("layer") >= 100);
    CHECK(files_calling("transparent") >= 30);
}

TEST_CASE("called_names skips comments, strings and builtin declarations", "[corpus]") {
    auto c = called_names(
        "// diffuse(N)\n/* sheen_bsdf( */ closure color thinlayer(float x) [[ int builtin = 1 ]];\n"
        "string s = \"emission()\"; Ci = layer (thinlayer(1), oren_nayar_diffuse_bsdf(N, 1, 0));\n");
    CHECK(c == std::set<std::string>{"layer", "oren_nayar_diffuse_bsdf", "thinlayer"});
}

TEST_CASE("every texture an own material reads exists next to it", "[corpus]") {
    static const std::regex tex_name(R"re("(textures/[A-Za-z0-9_]+\.exr)")re");
    size_t references = 0;
    for (const std::string& e : own_entries()) {
        std::string src = read_file(kShaders / e);
        fs::path dir = (kShaders / e).parent_path();
        for (auto it = std::sregex_iterator(src.begin(), src.end(), tex_name); it != std::sregex_iterator(); ++it) {
            ++references;
            INFO(e << " reads " << (*it)[1]);
            CHECK(fs::is_regular_file(dir / (*it)[1].str()));
        }
    }
    CHECK(references >= 50);
    // The textures stay small (the issue's budget for the corpus is under 1 MB).
    uintmax_t bytes = 0;
    for (const char* folder : {"generated/textures", "materials/textures"})
        for (const auto& f : fs::directory_iterator(kShaders / folder)) bytes += f.file_size();
    CHECK(bytes > 0);
    CHECK(bytes < 1000000);
}

TEST_CASE("every own material goes through the front-end, the 10,000-term sums included", "[corpus][frontend]") {
    std::vector<std::string> failed;
    size_t loaded = 0;
    for (const std::string& e : own_entries()) {
        cl::SourceManager sm;
        cl::Diagnostics diag(sm);
        std::unique_ptr<cl::Material> m = cl::load_shader_file((kShaders / e).string(), sm, diag);
        bool ok = m && !diag.has_errors();
        if (ok) {
            ++loaded;
            CHECK(m->root != cl::kNoTerm);
        } else {
            failed.push_back(e + ":\n" + diag.format_all());
        }
    }
    std::string report;
    for (size_t i = 0; i < failed.size() && i < 20; ++i) report += failed[i];
    INFO(failed.size() << " own materials failed to load:\n" << report);
    CHECK(failed.empty());
    CHECK(loaded == own_entries().size());
}
