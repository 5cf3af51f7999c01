// The rewriter's speed-ups must not change what it builds: the load-time template
// optimisation (folding, sharing, memo classes), the memo itself and the lane-wise
// folds are checked against the plain path, term for term.
#include <catch2/catch.hpp>

#include <algorithm>
#include <bit>
#include <cmath>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "fast_path_check.h"
#include "rewrite/template_eval.h"
#include "rewrite/value_file.h"

using namespace cl;
using namespace cl::rw;
using namespace cl::rw::test;

TEST_CASE("optimised templates rewrite the corpus to the same arena as the templates as written") {
    SourceManager sm;
    Diagnostics diag(sm);
    auto inputs = load_inputs(true, {}, sm, diag);
    for (const char* name : kShippedTargets) {
        auto fast = shipped_rule_set(name, sm, diag);
        auto plain = reference_rule_set(name, sm, diag);
        REQUIRE(fast->tnodes.size() == plain->tnodes.size());  // nodes are rewritten in place, not added
        // Alternating rule sets between rewrites also exercises the memo's expiry from
        // one material (and rule set) to the next.
        require_same_rewrites(inputs, *fast, *plain,
                              default_and({{"merge_normals", 0.0}, {"translucency_as_reflection", 0.3}}), name);
    }
}

TEST_CASE("optimised templates fold constants and share equal nodes") {
    SourceManager sm;
    Diagnostics diag(sm);
    auto fast = shipped_rule_set("metallic_roughness", sm, diag);
    auto plain = reference_rule_set("metallic_roughness", sm, diag);
    // Count the nodes reachable from the templates of the rules and forms.
    auto live = [](const RuleSet& rs) {
        std::vector<uint8_t> seen(rs.tnodes.size(), 0);
        std::vector<uint32_t> stack;
        auto root = [&](uint32_t n) { stack.push_back(n); };
        for (const Rule& r : rs.rules) {
            for (auto& w : r.wheres) root(w.second);
            for (const Guard& g : r.guards) root(g.tmpl);
            for (uint32_t f : r.field_tmpls) root(f);
        }
        for (const NormalForm& nf : rs.states) root(nf.realise_tmpl);
        size_t count = 0, memo = 0;
        while (!stack.empty()) {
            uint32_t n = stack.back();
            stack.pop_back();
            if (seen[n]) continue;
            seen[n] = 1;
            ++count;
            memo += rs.tnodes[n].memo != TMemo::None;
            for (uint16_t i = 0; i < rs.tnodes[n].nkids; ++i) stack.push_back(rs.tkids[rs.tnodes[n].kids + i]);
        }
        return std::pair{count, memo};
    };
    auto [fast_live, fast_memo] = live(*fast);
    auto [plain_live, plain_memo] = live(*plain);
    CHECK(plain_memo == 0);
    CHECK(fast_memo > 0);
    // The inlined helpers repeat whole sub-expressions: sharing removes most of them.
    CHECK(fast_live * 2 < plain_live);
}

TEST_CASE("lane-wise folds give fold_builtin's values bit for bit") {
    const Fn fns[] = {Fn::Neg, Fn::Sqrt, Fn::Add, Fn::Sub, Fn::Mul, Fn::Div,
                      Fn::Min, Fn::Max, Fn::Pow, Fn::Clamp, Fn::Mix};
    const float special[] = {0.0f, -0.0f, 1.0f, -1.0f, 0.5f, 1e-30f, 1e30f, 3e38f, -2.5f,
                             std::numeric_limits<float>::denorm_min()};
    std::mt19937 rng(7);
    std::uniform_real_distribution<float> uni(-4.0f, 4.0f);
    std::uniform_int_distribution<int> pick(0, int(std::size(special)) - 1);
    auto value = [&](Type t) {
        FoldValue v;
        v.type = t;
        for (float& x : v.v) x = rng() % 3 == 0 ? special[pick(rng)] : uni(rng);
        if (t == Type::Float) v.v[1] = v.v[2] = v.v[0];
        return v;
    };
    size_t folded = 0, refused = 0;
    for (Fn fn : fns) {
        const BuiltinInfo& info = builtin_info(fn);
        REQUIRE(info.foldable);
        for (int trial = 0; trial < 400; ++trial) {
            Type result = trial % 2 ? Type::Color : Type::Float;
            FoldValue args[3];
            int n = info.min_args;
            for (int i = 0; i < n; ++i) args[i] = value(result == Type::Color && trial % 4 == 1 && i ? Type::Float : result);
            std::span<const FoldValue> in(args, size_t(n));
            FoldValue fast, slow;
            bool fast_ok = fold_call(fn, result, in, fast);
            bool slow_ok = fold_builtin(fn, result, in, slow);
            INFO(info.name << " trial " << trial);
            REQUIRE(fast_ok == slow_ok);
            if (!fast_ok) {
                ++refused;
                continue;
            }
            ++folded;
            if (result == Type::Float) slow.v[1] = slow.v[2] = slow.v[0];
            for (int l = 0; l < 3; ++l) REQUIRE(std::bit_cast<uint32_t>(fast.v[l]) == std::bit_cast<uint32_t>(slow.v[l]));
        }
    }
    CHECK(folded > 3000);
    CHECK(refused > 0);  // the NaN/Inf rule was exercised
}

TEST_CASE("comparison folds give fold_builtin's values bit for bit") {
    const float special[] = {0.0f, -0.0f, 1.0f, -1.0f, 0.5f, 3e38f, -2.5f, std::numeric_limits<float>::denorm_min(),
                             std::numeric_limits<float>::infinity(), std::numeric_limits<float>::quiet_NaN()};
    std::mt19937 rng(5);
    std::uniform_int_distribution<int> pick(0, int(std::size(special)) - 1);
    const Type types[] = {Type::Int, Type::Float, Type::Color, Type::Normal, Type::String};
    auto value = [&](Type t) {
        FoldValue v;
        v.type = t;
        // Equal operands are common in rules (same roughness, same IOR): draw from few values.
        for (float& x : v.v) x = special[pick(rng)];
        if (t == Type::Int) v.v[0] = std::isfinite(v.v[0]) ? std::trunc(v.v[0]) : 2.0f;
        if (!is_triple(t)) v.v[1] = v.v[2] = v.v[0];
        return v;
    };
    size_t folded = 0, refused = 0, truths = 0;
    for (Fn fn : {Fn::Eq, Fn::Ne, Fn::Lt, Fn::Le, Fn::Gt, Fn::Ge}) {
        REQUIRE(builtin_info(fn).foldable);
        for (int trial = 0; trial < 600; ++trial) {
            FoldValue args[2] = {value(types[rng() % std::size(types)]), value(types[rng() % std::size(types)])};
            if (trial % 3 == 0) args[1] = args[0];
            const Type result = trial % 5 ? Type::Int : Type::Float;
            std::span<const FoldValue> in(args, 2);
            FoldValue fast, slow;
            const bool fast_ok = fold_call(fn, result, in, fast);
            bool slow_ok = fold_builtin(fn, result, in, slow);
            INFO(builtin_info(fn).name << " trial " << trial);
            REQUIRE(fast_ok == slow_ok);
            if (!fast_ok) {
                ++refused;
                continue;
            }
            ++folded;
            truths += fast.v[0] != 0;
            REQUIRE(fast.type == result);
            for (int l = 0; l < 3; ++l) REQUIRE(std::bit_cast<uint32_t>(fast.v[l]) == std::bit_cast<uint32_t>(slow.v[l]));
        }
    }
    CHECK(folded > 2000);
    CHECK(refused > 0);  // strings
    CHECK(truths > 500);
    CHECK(truths < folded);
}

TEST_CASE("template programs build what the walk builds, also on varying values") {
    SourceManager sm;
    Diagnostics diag(sm);
    // Varying weights and differing normals: the blends of normals and roughness then
    // select on varying conditions, which the programs hand back to the walk, and their
    // calls on varying values build terms in the walk's order.
    const char* exprs[] = {
        "u * diffuse(N) + v * diffuse(normalize(N + dPdu))",
        "u * microfacet(\"ggx\", N, 0.2 + 0.3 * v, 1.5, 0) + 0.5 * diffuse(normalize(N + dPdv))",
        "layer(u * dielectric_bsdf(N, vector(0), color(1), color(0), 0.1, 0.1, 1.5, \"ggx\"), "
        "v * diffuse(normalize(N + dPdu)))",
        "layer(dielectric_bsdf(N, vector(0), color(1), color(0), 0.1 * u, 0.1, 1.5, \"ggx\"), color(u, v, 0.5) * diffuse(N))",
        "mix(phong(N, 10 + 20 * u), diffuse(N), v) + 0.25 * emission()",
        "0.5 * phong(N, 5) + 0.5 * diffuse(N) + u * transparent()",
    };
    std::vector<std::unique_ptr<Material>> inputs;
    for (const char* e : exprs) inputs.push_back(std::move(load_inputs(false, {e}, sm, diag).front()));
    for (const char* name : kShippedTargets) {
        auto fast = shipped_rule_set(name, sm, diag);
        auto plain = reference_rule_set(name, sm, diag);
        REQUIRE(!fast->programs.empty());
        CHECK(plain->programs.empty());
        // Every jump stays inside its program and every register inside the file.
        for (const TProgram& p : fast->programs) {
            for (uint32_t i = 0; i < p.count; ++i) {
                const PInstr& in = fast->pcode[p.begin + i];
                if (in.op == POp::Branch || in.op == POp::Jump) REQUIRE(uint32_t(in.a) <= p.count);
                REQUIRE(file_index(in.dst) < fast->pregisters);
            }
        }
        require_same_rewrites(inputs, *fast, *plain, default_and({{"merge_normals", 0.0}}), name);
    }
}

TEST_CASE("a rule's one program builds what its templates build one by one") {
    SourceManager sm;
    Diagnostics diag(sm);
    // Varying values too: selects and guards on varying conditions inside a rule's
    // program (a layer whose top has a varying base colour: `if luminance(bc1) == 0`).
    auto inputs = load_inputs(true,
                              {"layer(u * diffuse(N), phong(N, 20))", "u * diffuse(N) + v * diffuse(normalize(N + dPdu))",
                               "layer(u * dielectric_bsdf(N, vector(0), color(1), color(0), 0.1, 0.1, 1.5, \"ggx\"), "
                               "v * phong(normalize(N + dPdu), 20))",
                               "mix(phong(N, 10 + 20 * u), oren_nayar(N, 0.3 * v), v) + u * emission()"},
                              sm, diag);
    size_t walks = 0;
    for (const char* name : kShippedTargets) {
        auto fast = shipped_rule_set(name, sm, diag);
        REQUIRE(fast->rule_programs.size() == fast->rules.size());
        size_t compiled = 0;
        for (size_t i = 0; i < fast->rules.size(); ++i) {
            const Rule& r = fast->rules[i];
            const TProgram& p = fast->rule_programs[i];
            size_t roots = r.wheres.size() + r.guards.size() + r.field_tmpls.size();
            // Every rule with templates fits in one program, which ends in its stores.
            // Constant fields are copied in as a block (Rule::const_fields), not stored.
            size_t consts = size_t(std::count_if(r.const_fields.begin(), r.const_fields.end(),
                                                 [](const Val& v) { return v.is_const; }));
            CHECK(fast->has_rule_program(i) == (roots > 0));
            CHECK(r.const_fields.size() == (consts ? r.field_tmpls.size() : 0));
            compiled += fast->has_rule_program(i);
            size_t stores = consts;
            for (uint32_t k = 0; k < p.count; ++k) {
                const PInstr& in = fast->pcode[p.begin + k];
                if (in.op == POp::Branch || in.op == POp::Jump) REQUIRE(uint32_t(in.a) <= p.count);
                stores += in.op == POp::StoreSlot || in.op == POp::Guard || in.op == POp::StoreField;
                walks += in.op == POp::Walk;  // array_mean(): the walk inside a program
            }
            CHECK(stores == (fast->has_rule_program(i) ? roots : 0));
        }
        CHECK(compiled > fast->rules.size() / 2);
        // The path it replaces: the same optimised templates, run one by one.
        RuleSet by_template = *fast;
        by_template.rule_programs.clear();
        require_same_rewrites(inputs, *fast, by_template, default_and({{"merge_normals", 0.0}}), name);
    }
    CHECK(walks > 0);
}

TEST_CASE("planned block copies of child fields bind what the bindings one by one bind") {
    SourceManager sm;
    Diagnostics diag(sm);
    // Swapped operands (a Black or a different form on either side of a sum) and
    // repeated variables, whose equality tests run after the copies.
    auto inputs = load_inputs(true,
                              {"emission() + 0.5 * diffuse(N)", "0.5 * diffuse(N) + emission()",
                               "layer(u * diffuse(N), phong(N, 20)) + transparent()",
                               "u * diffuse(N) + v * diffuse(normalize(N + dPdu)) + 0.2 * phong(N, 5)"},
                              sm, diag);
    for (const char* name : kShippedTargets) {
        auto fast = shipped_rule_set(name, sm, diag);
        // The path it replaces: the same rule set binding one variable at a time.
        RuleSet one_by_one = *fast;
        size_t planned = 0;
        for (Rule& r : one_by_one.rules) {
            if (r.field_copies.empty()) continue;
            ++planned;
            size_t copied = 0;
            for (const FieldCopy& c : r.field_copies) copied += c.count;
            // Every binding is either copied or among the others, in its order.
            CHECK(copied + r.other_binds.size() == r.binds.size());
            r.field_copies.clear();
            r.other_binds.clear();
        }
        CHECK(planned > 0);
        require_same_rewrites(inputs, *fast, one_by_one, {RewriteOptions{}}, name);
    }
    // A sum of two Surfaces binds all 11 fields of each child: two copies of 11.
    auto mr = shipped_rule_set("metallic_roughness", sm, diag);
    auto it = std::find_if(mr->rules.begin(), mr->rules.end(), [](const Rule& r) { return r.name == "add-surface"; });
    REQUIRE(it != mr->rules.end());
    REQUIRE(it->field_copies.size() == 2);
    CHECK(it->field_copies[0].count == 11);
    CHECK(it->field_copies[1].count == 11);
    CHECK(it->field_copies[1].child == 1);
    CHECK(it->other_binds.empty());
    // emission() -> Surface(emission = color(1)): every field but the two normals (the
    // global N) is a constant, copied in; the program stores only the normals.
    auto em = std::find_if(mr->rules.begin(), mr->rules.end(), [](const Rule& r) { return r.name == "emission"; });
    REQUIRE(em != mr->rules.end());
    REQUIRE(em->const_fields.size() == 11);
    size_t consts = 0;
    for (const Val& v : em->const_fields) consts += v.is_const;
    CHECK(consts == 9);
    CHECK(em->const_fields[6].c.v[0] == 1.0f);  // emission = color(1)
    const TProgram& p = mr->rule_programs[size_t(em - mr->rules.begin())];
    size_t stores = 0;
    for (uint32_t k = 0; k < p.count; ++k) stores += mr->pcode[p.begin + k].op == POp::StoreField;
    CHECK(stores == 2);
}

TEST_CASE("adding the null closure gives what Material::add gives: the other operand, nothing built") {
    // The evaluator's TOp::Add returns the other operand for a null one instead of
    // calling Material::add; that is the same term only for canonical closures, which
    // every closure of an arena is: check them all, inputs and rewritten forms.
    SourceManager sm;
    Diagnostics diag(sm);
    auto mr = shipped_rule_set("metallic_roughness", sm, diag);
    size_t checked = 0;
    for (const std::string& path : sample_shaders()) {
        SourceManager msm;
        Diagnostics mdiag(msm);
        auto in = load_shader_file(path, msm, mdiag);
        if (!in || in->root == kNoTerm) continue;
        RewriteResult r = rewrite(*in, *mr);
        Material& m = r.material;
        REQUIRE(check_invariants(m).empty());
        const size_t n = m.size();
        for (TermId id = 0; id < n; ++id) {
            const Op op = m.term(id).op;
            if (op != Op::Closure && op != Op::Scale && op != Op::Sum && op != Op::Layer) continue;
            INFO(path << " term " << id);
            REQUIRE(m.add(id, m.null_closure()) == id);
            REQUIRE(m.add(m.null_closure(), id) == id);
            REQUIRE(m.size() == n);
            ++checked;
        }
    }
    CHECK(checked > 1000);
}

TEST_CASE("the evaluator's constant cache gives the terms the arena's constructors give") {
    // More values than cache entries, with repeats, so entries collide and are replaced.
    std::mt19937 rng(11);
    std::vector<FoldValue> values;
    const Type types[] = {Type::Float, Type::Color, Type::Int, Type::Vector, Type::Normal};
    for (int i = 0; i < 600; ++i) {
        FoldValue v;
        v.type = types[rng() % std::size(types)];
        float x = float(rng() % 40) * 0.25f - 5.0f;
        if (rng() % 9 == 0) x = -0.0f;
        v.v[0] = v.v[1] = v.v[2] = v.type == Type::Int ? float(int(x)) : x;
        if (is_triple(v.type)) v.v[1 + rng() % 2] = float(rng() % 5);
        values.push_back(v);
    }
    RuleSet rs;
    Material cached, direct;
    std::vector<TermId> consts;
    std::vector<double> options;
    TemplateMemo memo;
    for (int pass = 0; pass < 2; ++pass) {
        // The second pass is on a fresh arena: nothing of the first may be found.
        if (pass) cached = direct = Material();
        memo.begin_pass(rs.tnodes.size());
        TemplateEval ev(cached, rs, consts.data(), options.data(), memo);
        for (const FoldValue& c : values) {
            Val v;
            v.is_const = true;
            v.c = c;
            TermId want = c.type == Type::Int     ? direct.const_int(int(c.v[0]))
                          : c.type == Type::Float ? direct.const_float(c.v[0])
                                                  : direct.const_triple(c.type, c.v[0], c.v[1], c.v[2]);
            REQUIRE(ev.term(v) == want);
            REQUIRE(cached.size() == direct.size());
        }
    }
}

TEST_CASE("Material::call without constant arguments interns the call as it is") {
    SourceManager sm;
    Diagnostics diag(sm);
    auto m = load_expression("diffuse(N)", sm, diag);
    REQUIRE(m);
    TermId u = m->global(GlobalId::u), v = m->global(GlobalId::v);
    TermId uv = m->call(Fn::Mul, Type::Float, {u, v});
    size_t checked = 0;
    for (size_t f = 0; f < size_t(Fn::Count); ++f) {
        Fn fn = Fn(f);
        const BuiltinInfo& info = builtin_info(fn);
        if (fn == Fn::Select || fn == Fn::Neg || fn == Fn::Cast || info.min_args < 1 || info.min_args > 3) continue;
        TermId args[3] = {u, v, uv};
        std::span<const TermId> in(args, size_t(info.min_args));
        // What the arena holds for it (the slow path: intern as it is, since no fold
        // and no identity applies to arguments that are not constants).
        size_t before = m->size();
        TermId got = m->call(fn, Type::Float, in);
        TermId raw = m->intern(Op::Call, Type::Float, int32_t(fn), nullptr, in);
        REQUIRE(got == raw);
        REQUIRE(m->size() <= before + 1);
        ++checked;
    }
    CHECK(checked > 20);
    // With a constant argument the identities still apply: u * 1 = u, u + 0 = u.
    CHECK(m->call(Fn::Mul, Type::Float, {u, m->const_float(1)}) == u);
    CHECK(m->call(Fn::Add, Type::Float, {m->const_float(0), u}) == u);
}

TEST_CASE("the inline fold to a triple gives fold_builtin's cast bit for bit") {
    const float special[] = {0.0f, -0.0f, 1.0f, -2.5f, 3e38f, std::numeric_limits<float>::infinity(),
                             std::numeric_limits<float>::quiet_NaN()};
    size_t folded = 0, refused = 0;
    for (Type from : {Type::Int, Type::Float, Type::Color, Type::Point, Type::Normal}) {
        for (Type to : {Type::Color, Type::Vector, Type::Point, Type::Normal}) {
            for (float a : special) {
                for (float b : special) {
                    FoldValue x;
                    x.type = from;
                    x.v[0] = from == Type::Int ? std::trunc(a) : a;
                    x.v[1] = is_triple(from) ? b : x.v[0];
                    x.v[2] = is_triple(from) ? 0.5f : x.v[0];
                    if (from == Type::Int && !std::isfinite(x.v[0])) continue;
                    FoldValue fast, slow;
                    bool fast_ok = fold_to_triple(x, to, fast);
                    bool slow_ok = fold_builtin(Fn::Cast, to, std::span<const FoldValue>(&x, 1), slow);
                    REQUIRE(fast_ok == slow_ok);
                    if (!fast_ok) {
                        ++refused;
                        continue;
                    }
                    ++folded;
                    REQUIRE(fast.type == to);
                    for (int l = 0; l < 3; ++l)
                        REQUIRE(std::bit_cast<uint32_t>(fast.v[l]) == std::bit_cast<uint32_t>(slow.v[l]));
                }
            }
        }
    }
    CHECK(folded > 100);
    CHECK(refused > 0);
}
