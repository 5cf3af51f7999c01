// The value file of the rule programs (rule_set.h, TemplateMemo::file): operands are
// relocated to offsets of flat indices (value_file.h) at load time, and a thread's files serve rule sets that
// alternate. Checked against the walk of the rule sets as written, term for term.
#include <catch2/catch.hpp>

#include <bit>
#include <set>
#include <string>
#include <vector>

#include "fast_path_check.h"
#include "rewrite/template_eval.h"
#include "rewrite/value_file.h"

using namespace cl;
using namespace cl::rw;
using namespace cl::rw::test;

namespace {

// A realisation argument's operand (none for a string constant).
void add_arg(std::vector<uint16_t>& out, uint32_t a) {
    if (!(a & kPArgConst)) out.push_back(uint16_t(a));
}

// The operands of an instruction (Branch: only its condition; src[1] is a select;
// Closure: its arguments in RuleSet::pargs).
std::vector<uint16_t> operands(const RuleSet& rs, const PInstr& in) {
    switch (in.op) {
        case POp::Option: case POp::Global: case POp::Jump: case POp::Walk: case POp::NullClosure: return {};
        case POp::ScaleBegin: case POp::ScaleEnd: return {in.src[0]};
        case POp::AddClosures: case POp::LayerClosures: return {in.src[0], in.src[1]};
        case POp::Term: {
            std::vector<uint16_t> out;
            add_arg(out, uint32_t(in.a));
            return out;
        }
        case POp::Closure: {
            std::vector<uint16_t> out;
            const size_t at = uint32_t(in.src[0]) | uint32_t(in.src[1]) << 16;
            REQUIRE(at + in.n <= rs.pargs.size());
            for (size_t i = 0; i < in.n; ++i) add_arg(out, rs.pargs[at + i]);
            return out;
        }
        case POp::Branch: case POp::Convert: case POp::Move: case POp::Guard: case POp::StoreSlot:
        case POp::StoreField: return {in.src[0]};
        case POp::Same: return {in.src[0], in.src[1]};
        default: return std::vector<uint16_t>(in.src, in.src + in.n);
    }
}

}  // namespace

TEST_CASE("program operands index the value file: registers, then slots, then constants") {
    SourceManager sm;
    Diagnostics diag(sm);
    std::set<uint64_t> ids;
    for (const char* name : kShippedTargets) {
        INFO(name);
        auto rs = shipped_rule_set(name, sm, diag);
        REQUIRE(rs->program_id != 0);
        CHECK(ids.insert(rs->program_id).second);  // every build of programs is new
        REQUIRE(rs->file_slots() == rs->pregisters);
        REQUIRE(rs->file_consts() == rs->pregisters + rs->pslots);
        REQUIRE(rs->file_size() == rs->file_consts() + rs->pconsts.size());
        REQUIRE(file_fits(rs->file_size()));
        for (const NormalForm& nf : rs->states) CHECK(nf.fields.size() <= rs->pslots);
        for (const Rule& r : rs->rules) CHECK(r.nslots <= rs->pslots);
        size_t slots = 0, consts = 0, stores = 0, most_fields = 0;
        for (const NormalForm& nf : rs->states) most_fields = std::max(most_fields, nf.fields.size());
        // Every operand, dst and stored slot or field is a whole value's offset.
        auto index = [](uint32_t offset) {
            REQUIRE(offset % kValWords == 0);
            return file_index(uint16_t(offset));
        };
        for (const PInstr& in : rs->pcode) {
            REQUIRE(index(in.dst) < std::max<uint32_t>(rs->pregisters, 1));
            for (uint16_t x : operands(*rs, in)) {
                const uint32_t i = index(x);
                REQUIRE(i < rs->file_size());
                slots += i >= rs->file_slots() && i < rs->file_consts();
                consts += i >= rs->file_consts();
            }
            if (in.op == POp::StoreSlot || in.op == POp::StoreField) {
                // n marks a slot operand, whose value is canonical already.
                const uint32_t i = index(in.src[0]);
                const bool slot = i >= rs->file_slots() && i < rs->file_consts();
                REQUIRE(in.n == (slot ? 1 : 0));
                REQUIRE(in.a >= 0);
                const uint32_t at = index(uint32_t(in.a));
                if (in.op == POp::StoreSlot) REQUIRE(at < rs->pslots);
                else REQUIRE(at < most_fields);
                ++stores;
            }
        }
        for (const TProgram& p : rs->programs) REQUIRE(index(p.result) < rs->file_size());
        for (const TProgram& p : rs->realise_programs) REQUIRE(index(p.result) < rs->file_size());
        CHECK(slots > 0);
        CHECK(consts > 0);
        CHECK(stores > 0);
        // A copy has the same constants and layout, so it keeps the identity.
        RuleSet copy = *rs;
        CHECK(copy.program_id == rs->program_id);
    }
    // Compiled without optimisation: no programs, no identity, the walk does it all.
    auto plain = reference_rule_set("metallic_roughness", sm, diag);
    CHECK(plain->program_id == 0);
    CHECK(plain->pcode.empty());
}

TEST_CASE("rule sets alternating on one thread rewrite as each alone, beyond the files kept") {
    SourceManager sm;
    Diagnostics diag(sm);
    auto inputs = load_inputs(true,
                              {"u * diffuse(N) + v * diffuse(normalize(N + dPdu))",
                               "layer(u * dielectric_bsdf(N, vector(0), color(1), color(0), 0.1 * u, 0.1, 1.5, \"ggx\"), "
                               "color(u, v, 0.5) * diffuse(N))"},
                              sm, diag);
    // Six rule sets, each target loaded twice (each load is a new set of programs), so
    // that more rule sets alternate than a thread keeps files for.
    std::vector<std::unique_ptr<RuleSet>> fast, plain;
    for (int copy = 0; copy < 2; ++copy)
        for (const char* name : kShippedTargets) {
            fast.push_back(shipped_rule_set(name, sm, diag));
            plain.push_back(reference_rule_set(name, sm, diag));
        }
    std::vector<RewriteOptions> opts = default_and({{"merge_normals", 0.0}});
    size_t checked = 0;
    for (size_t i = 0; i < inputs.size(); ++i) {
        const RewriteOptions& opt = opts[i % 2];
        // Every rule set once per input, in an order that changes from input to input.
        for (size_t k = 0; k < fast.size(); ++k) {
            const size_t j = (i + k * (1 + i % 5)) % fast.size();
            RewriteResult a = rewrite(*inputs[i], *fast[j], opt);
            RewriteResult b = rewrite(*inputs[i], *plain[j], opt);
            require_same_arena(a.material, b.material, fast[j]->target + " " + inputs[i]->source_path);
            REQUIRE(a.form.state == b.form.state);
            ++checked;
        }
    }
    CHECK(checked == inputs.size() * fast.size());
}

TEST_CASE("the evaluator reads a constant term's value as Material::const_value does") {
    Material m;
    std::vector<TermId> terms = {m.const_int(0), m.const_int(-7), m.const_int(123456), m.const_float(0.0f),
                                 m.const_float(-2.5f), m.const_float(1e-30f), m.const_string("ggx"),
                                 m.global(GlobalId::u), m.null_closure()};
    for (Type t : {Type::Color, Type::Point, Type::Vector, Type::Normal})
        terms.push_back(m.const_triple(t, 0.25f, -1.0f, 3e38f));
    RuleSet rs;
    std::vector<TermId> consts;
    std::vector<double> options;
    TemplateMemo memo;
    memo.begin_pass(rs.tnodes.size());
    TemplateEval ev(m, rs, consts.data(), options.data(), memo);
    size_t numeric = 0;
    for (TermId id : terms) {
        INFO("term " << id);
        const Val v = ev.of_term(id);
        REQUIRE(v.id == id);
        float want[3] = {0, 0, 0};
        const bool is_const = m.const_value(id, want);
        REQUIRE(v.is_const == is_const);
        if (!is_const) continue;
        ++numeric;
        REQUIRE(v.c.type == m.term(id).type);
        for (int l = 0; l < 3; ++l) REQUIRE(std::bit_cast<uint32_t>(v.c.v[l]) == std::bit_cast<uint32_t>(want[l]));
    }
    CHECK(numeric == terms.size() - 3);  // not the string, the global or the closure
}

TEST_CASE("a file offset reads the value at its index, and 16-bit offsets reach 0xffff / 3 values") {
    STATIC_REQUIRE(sizeof(Val) == kValWords * kFileWord);
    std::vector<Val> file(0xffff / kValWords);
    for (size_t i = 0; i < file.size(); ++i) file[i].id = TermId(i);
    for (uint32_t i = 0; i < file.size(); ++i) {
        const uint16_t x = file_offset(i);
        REQUIRE(file_index(x) == i);
        REQUIRE(&file_at(file.data(), x) == &file[i]);
        REQUIRE(file_at(static_cast<const Val*>(file.data()), x).id == TermId(i));
    }
    CHECK(file_offset(3) == 9);
    CHECK(file_fits(file.size()));
    CHECK(!file_fits(file.size() + 1));
}
