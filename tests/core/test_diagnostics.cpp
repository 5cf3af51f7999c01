// How a diagnostic names its place: file:line:col with the source line and a caret, the
// file alone for an error about a whole file, and "<unknown>" when there is no place.
#include <catch2/catch.hpp>

#include "core/diagnostics.h"

using namespace cl;

TEST_CASE("a located error prints file:line:col, the line and a caret", "[diagnostics]") {
    SourceManager sm;
    uint32_t f = sm.add("m.osl", "surface m() {\n  Ci = diffuse(N) * ;\n}\n");
    Diagnostics diag(sm);
    diag.error(SourceLoc{f, 2, 21}, "expected an expression after '{}'", "*");
    REQUIRE(diag.error_count() == 1);
    std::string out = diag.format(diag.all()[0]);
    CHECK(out.find("m.osl:2:21: error: expected an expression after '*'") == 0);
    CHECK(out.find("  Ci = diffuse(N) * ;") != std::string::npos);
    // Both printed lines carry the same two-space indent, so the caret's offset within
    // its line is the column minus one.
    std::string caret_line = out.substr(out.rfind('\n', out.size() - 2) + 1);
    CHECK(caret_line == std::string(2 + 20, ' ') + "^\n");
}

TEST_CASE("a whole-file location names the file and nothing else", "[diagnostics]") {
    SourceManager sm;
    Diagnostics diag(sm);
    SourceLoc loc = sm.file_location("rules/nosuch.rules");
    CHECK(loc.valid());
    CHECK(loc.line == 0);
    diag.error(loc, "no rule file for target '{}'", "nosuch");
    CHECK(diag.where(loc) == "rules/nosuch.rules");
    CHECK(diag.format(diag.all()[0]).find("rules/nosuch.rules: error: no rule file for target 'nosuch'") == 0);
}

TEST_CASE("an error without a place says <unknown>", "[diagnostics]") {
    SourceManager sm;
    Diagnostics diag(sm);
    diag.error(SourceLoc{}, "out of memory");
    CHECK(diag.where(SourceLoc{}) == "<unknown>");
    CHECK(diag.has_errors());
}

TEST_CASE("errors beyond the cap are counted, not stored", "[diagnostics]") {
    SourceManager sm;
    uint32_t f = sm.add("junk.osl", "x\n");
    Diagnostics diag(sm, 3);
    for (int i = 0; i < 10; ++i) diag.error(SourceLoc{f, 1, 1}, "bad token {}", i);
    CHECK(diag.error_count() == 10);
    CHECK(diag.saturated());
    CHECK(diag.all().size() == 3);
    CHECK(diag.format_all().find("too many errors (10 in all, 3 shown)") != std::string::npos);
}
