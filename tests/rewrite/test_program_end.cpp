// The End instruction of the template programs (rule_set.h, POp::End): the evaluator's
// threaded dispatch has no end-of-program test, so every program of a shipped rule set
// must be closed by exactly one End, right after its counted instructions, where its
// jumps to the end land.
#include <catch2/catch.hpp>

#include <vector>

#include "fast_path_check.h"

using namespace cl;
using namespace cl::rw;
using namespace cl::rw::test;

namespace {

void require_closed(const RuleSet& rs, const std::vector<TProgram>& programs, size_t& closed) {
    for (const TProgram& p : programs) {
        if (p.count == 0) continue;
        REQUIRE(p.begin + p.count < rs.pcode.size());
        for (uint32_t i = 0; i < p.count; ++i) {
            const PInstr& in = rs.pcode[p.begin + i];
            REQUIRE(in.op != POp::End);
            if (in.op == POp::Branch || in.op == POp::Jump || in.op == POp::ScaleBegin) REQUIRE(uint32_t(in.a) <= p.count);
        }
        REQUIRE(rs.pcode[p.begin + p.count].op == POp::End);
        ++closed;
    }
}

}  // namespace

TEST_CASE("every template program is closed by one End instruction") {
    SourceManager sm;
    Diagnostics diag(sm);
    for (const char* name : {"diffuse", "glossy_diffuse", "metallic_roughness"}) {
        INFO(name);
        auto rs = shipped_rule_set(name, sm, diag);
        size_t closed = 0;
        require_closed(*rs, rs->programs, closed);
        require_closed(*rs, rs->rule_programs, closed);
        require_closed(*rs, rs->realise_programs, closed);
        REQUIRE(closed > 0);
        // Nothing but the programs' instructions and their Ends: one End per program.
        size_t ends = 0;
        for (const PInstr& in : rs->pcode) ends += in.op == POp::End;
        REQUIRE(ends == closed);
    }
}
