// The End instruction of the template programs (rule_set.h, POp::End): the evaluator's
// threaded dispatch has no end-of-program test, so every program of a rule set, also
// one with no instructions, must be closed by exactly one End, right after its counted
// instructions, where its jumps to the end land; and the code starts with an End, where
// a program that was never built (TProgram{}) starts. Running either stops at once.
#include <catch2/catch.hpp>

#include <vector>

#include "fast_path_check.h"
#include "rewrite/template_eval.h"

using namespace cl;
using namespace cl::rw;
using namespace cl::rw::test;

namespace {

// Checks every program of `programs`; counts the built ones (closed) and the empty
// built ones (empty). A program that was never built is TProgram{}: it starts on the
// leading End.
void require_closed(const RuleSet& rs, const std::vector<TProgram>& programs, size_t& closed, size_t& empty) {
    for (const TProgram& p : programs) {
        REQUIRE(p.begin + p.count < rs.pcode.size());
        REQUIRE(rs.pcode[p.begin + p.count].op == POp::End);
        if (p.begin == 0) {
            REQUIRE(p.count == 0);  // never built: the leading End
            continue;
        }
        for (uint32_t i = 0; i < p.count; ++i) {
            const PInstr& in = rs.pcode[p.begin + i];
            REQUIRE(in.op != POp::End);
            if (in.op == POp::Branch || in.op == POp::Jump || in.op == POp::ScaleBegin) REQUIRE(uint32_t(in.a) <= p.count);
        }
        ++closed;
        empty += p.count == 0;
    }
}

// Every program closed, and no End but theirs and the leading one; returns the number
// of built programs without instructions.
size_t require_all_closed(const RuleSet& rs) {
    REQUIRE(!rs.pcode.empty());
    REQUIRE(rs.pcode[0].op == POp::End);
    size_t closed = 0, empty = 0;
    require_closed(rs, rs.programs, closed, empty);
    require_closed(rs, rs.rule_programs, closed, empty);
    require_closed(rs, rs.realise_programs, closed, empty);
    REQUIRE(closed > 0);
    size_t ends = 0;
    for (const PInstr& in : rs.pcode) ends += in.op == POp::End;
    REQUIRE(ends == closed + 1);
    return empty;
}

// A target whose fields all have constant defaults, so that a rule which sets only
// constants has a program without instructions (its fields are Rule::const_fields).
constexpr const char* kConstantRules = R"(target t;
normal Black := 0;
normal D(albedo: color = 0, r: float = 1) := albedo * r * diffuse(N);
rule bsdf: any(bsdf) -> D(albedo = color(1));
rule bssrdf: any(bssrdf) -> D(albedo = color(0.5));
rule edf: any(edf) -> Black;
rule vdf: any(vdf) -> Black;
rule special: any(special) -> Black;
rule opaque: any(opaque) -> Black;
rule add-black: Black + x -> x;
rule add: D(a1, r1) + D(a2, _) -> D(a1 + a2, r1);
rule scale-black: _ * Black -> Black;
rule scale: w * D(a, r) -> D(w * a, r);
rule layer-black-top: layer(Black, x) -> x;
rule layer-black-base: layer(x, Black) -> x;
rule layer: layer(D(a1, r1), D(a2, _)) -> D(a1 + a2, r1);
)";

}  // namespace

TEST_CASE("every template program is closed by one End instruction") {
    SourceManager sm;
    Diagnostics diag(sm);
    for (const char* name : kShippedTargets) {
        INFO(name);
        auto rs = shipped_rule_set(name, sm, diag);
        require_all_closed(*rs);
    }
}

TEST_CASE("an empty or never built program ends at once") {
    SourceManager sm;
    Diagnostics diag(sm);
    auto rs = compile_rule_set(sm.add("constant_fields.rules", kConstantRules), sm, diag);
    REQUIRE(rs);
    REQUIRE(require_all_closed(*rs) > 0);
    const int bsdf = [&] {
        for (size_t i = 0; i < rs->rules.size(); ++i)
            if (rs->rules[i].name == "bsdf") return int(i);
        return -1;
    }();
    REQUIRE(bsdf >= 0);
    const TProgram& empty = rs->rule_programs[size_t(bsdf)];
    REQUIRE(empty.count == 0);
    REQUIRE(empty.begin > 0);
    REQUIRE(rs->has_rule_program(size_t(bsdf)));
    REQUIRE(rs->rules[size_t(bsdf)].const_fields.size() == 2);

    // Running either program returns true and touches neither the arena nor the fields.
    Material m;
    const size_t terms = m.size();
    std::vector<TermId> consts(rs->consts.size(), kNoTerm);
    std::vector<double> options(rs->options.size(), 0.0);
    TemplateMemo memo;
    memo.begin_pass(rs->tnodes.size());
    TemplateEval ev(m, *rs, consts.data(), options.data(), memo);
    Val fields[2];
    fields[0].id = 7;
    for (const TProgram& p : {empty, TProgram{}}) {
        CHECK(ev.run_rule(p, fields));
        CHECK(m.size() == terms);
        CHECK(fields[0].id == 7);
        CHECK(!fields[1].is_const);
    }

    // The rule's constant fields still make its result: albedo 1, r 1 (the default).
    auto d = load_expression("diffuse(N)", sm, diag);
    REQUIRE(d);
    NormalFormValue form = rewrite_in_place(*d, *rs, RewriteOptions{});
    REQUIRE(form.name == "D");
    REQUIRE(form.fields.size() == 2);
    CHECK(form.fields[0].name == "albedo");
    CHECK(form.fields[0].value.type == Type::Color);
    CHECK(form.fields[0].value.v[0] == 1.0f);
    CHECK(form.fields[0].value.v[2] == 1.0f);
    CHECK(form.fields[1].name == "r");
    CHECK(form.fields[1].value.v[0] == 1.0f);
}
