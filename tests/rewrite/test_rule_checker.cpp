// The rule compiler and checker: numbered fixtures tests/rewrite/fixtures/NNN_*.rules,
// each listing the exact diagnostics it must produce as trailing lines
//   # expect: LINE:COL: error|warning|note: MESSAGE
// (or `# expect: ok` for none), and the shipped rule sets, which must check cleanly.
#include <catch2/catch.hpp>
#include <fmt/format.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "rewrite/rule_set.h"

namespace {

std::vector<std::string> expected_lines(const std::string& text) {
    std::vector<std::string> out;
    std::istringstream in(text);
    for (std::string line; std::getline(in, line);)
        if (line.rfind("# expect: ", 0) == 0) out.push_back(line.substr(10));
    return out;
}

std::string severity(cl::Severity s) {
    return s == cl::Severity::Error ? "error" : s == cl::Severity::Warning ? "warning" : "note";
}

}  // namespace

TEST_CASE("rule checker fixtures produce exactly their expected diagnostics", "[rules][fixtures]") {
    std::filesystem::path dir = std::filesystem::path(CL_TEST_DATA) / "rewrite" / "fixtures";
    std::vector<std::filesystem::path> files;
    for (auto& e : std::filesystem::directory_iterator(dir))
        if (e.path().extension() == ".rules") files.push_back(e.path());
    std::sort(files.begin(), files.end());
    REQUIRE(files.size() >= 18);
    for (const auto& path : files) {
        cl::SourceManager sm;
        cl::Diagnostics diag(sm);
        auto rs = cl::rw::load_rule_set(path.string(), sm, diag);
        std::ifstream in(path);
        std::stringstream buf;
        buf << in.rdbuf();
        std::vector<std::string> want = expected_lines(buf.str());
        std::vector<std::string> got;
        for (const cl::Diagnostic& d : diag.all())
            got.push_back(fmt::format("{}:{}: {}: {}", d.loc.line, d.loc.col, severity(d.severity), d.message));
        INFO("fixture " << path.filename().string() << "\n" << diag.format_all());
        REQUIRE(!want.empty());
        if (want == std::vector<std::string>{"ok"}) {
            CHECK(got.empty());
            CHECK(rs != nullptr);
        } else {
            CHECK(got == want);
            CHECK(rs == nullptr);  // every fixture with an error is rejected
        }
    }
}

TEST_CASE("shipped rule sets pass the checker over the whole catalog without warnings", "[rules]") {
    for (const char* name : {"diffuse", "glossy_diffuse", "metallic_roughness"}) {
        cl::SourceManager sm;
        cl::Diagnostics diag(sm);
        auto rs = cl::rw::load_rule_set(cl::rw::rules_path_for_target(name), sm, diag);
        INFO(name << "\n" << diag.format_all());
        REQUIRE(rs != nullptr);
        CHECK(diag.all().empty());
        CHECK(rs->target == name);
        // Every catalog closure's leaf cell ends with an unguarded rule (the proof the
        // loader ran, re-checked here independently of the checker's code path).
        for (const cl::ClosureDecl& d : rs->catalog->all()) {
            if (!d.variant.empty() || d.kind == cl::ClosureKind::Combinator) continue;
            const cl::rw::Cell& c = rs->leaf_cell(d.id);
            INFO(d.name);
            REQUIRE(c.count > 0);
            CHECK(rs->rules[rs->candidates[c.begin + c.count - 1].rule].unconditional());
        }
        // Composite cells over all state pairs are total too.
        for (size_t a = 0; a < rs->nstates(); ++a)
            for (size_t b = 0; b < rs->nstates(); ++b) {
                const cl::rw::Cell& add = rs->add_cell(int(a), int(b));
                const cl::rw::Cell& lay = rs->layer_cell(int(a), int(b));
                REQUIRE(add.count > 0);
                REQUIRE(lay.count > 0);
                CHECK(rs->rules[rs->candidates[add.begin + add.count - 1].rule].unconditional());
                CHECK(rs->rules[rs->candidates[lay.begin + lay.count - 1].rule].unconditional());
            }
    }
}

TEST_CASE("a missing rule file is an error, not a crash", "[rules]") {
    cl::SourceManager sm;
    cl::Diagnostics diag(sm);
    CHECK(cl::rw::load_rule_set("/nonexistent/x.rules", sm, diag) == nullptr);
    CHECK(diag.has_errors());
}

TEST_CASE("hostile rule text is rejected with located errors", "[rules]") {
    for (std::string text : {std::string(100000, '('), std::string("target t; rule a: \"unterminated"),
                             std::string("\x01\x02\xff"), std::string(""), std::string("target t; option x = ;")}) {
        cl::SourceManager sm;
        cl::Diagnostics diag(sm);
        uint32_t f = sm.add("hostile.rules", text);
        CHECK(cl::rw::compile_rule_set(f, sm, diag) == nullptr);
        CHECK(diag.has_errors());
    }
}
