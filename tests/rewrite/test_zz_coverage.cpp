// Rule coverage: every rule of every shipped set is exercised by the tests of this
// binary. Runs last (files register in name order); prints the listing.
#include <cstdio>

#include "rewrite_check.h"

TEST_CASE("every rule of every shipped set is exercised by a test", "[rewrite][coverage]") {
    auto& cov = cl::rw::test::coverage();
    if (cov.size() < 3) {
        WARN("coverage needs the whole test binary to run (run without a filter)");
        return;
    }
    for (const char* name : {"diffuse", "glossy_diffuse", "metallic_roughness"}) {
        const cl::rw::RuleSet& rs = cl::rw::test::target(name);
        auto& hits = cov[name];
        hits.resize(rs.rules.size());
        size_t covered = 0;
        std::string listing;
        for (size_t i = 0; i < rs.rules.size(); ++i) {
            covered += hits[i] > 0;
            listing += fmt::format("  {:<22} {:>5}{}\n", rs.rules[i].name, hits[i], hits[i] ? "" : "  <- not exercised");
        }
        std::printf("coverage %s: %zu/%zu rules exercised\n%s", name, covered, rs.rules.size(), listing.c_str());
        INFO(name << "\n" << listing);
        CHECK(covered == rs.rules.size());
    }
}
