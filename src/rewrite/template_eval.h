#pragma once
// Builds the terms of a rule template in a material's arena. Used by the rewriter for
// where-bindings, guards, replacement fields and realisations.
//
// Speed: most rule arithmetic runs on constants (the parameters of the corpus are
// mostly constant). Values are therefore carried as `Val`, a term or a folded constant
// that is interned only when a term is really needed (a field, a closure argument, a
// non-constant operation). Folding uses the arena's own folder (fold_builtin) with the
// arena's conversions, so the terms built are exactly those the Material builder would
// build. No allocation: the caller owns the slot array and the caches.
// A scaled closure whose weight folds to 0 is not built at all (Material::scale would
// drop it anyway), so realising a normal form with empty lobes costs nothing for them.
// Templates are DAGs with shared nodes (optimise_templates); TemplateMemo keeps the
// value of a shared node for one application, and of a slot-free one for a whole pass.
// Re-evaluating such a node would re-intern the same terms in the same order, so the
// memo changes the time, never the arena.
#include <algorithm>
#include <bit>
#include <cmath>
#include <span>
#include <vector>

#include "algebra/fold.h"
#include "algebra/material.h"
#include "algebra/signed_zero.h"
#include "rewrite/rule_set.h"
#include "rewrite/value_file.h"

namespace cl::rw {

// A value as a slot or field keeps it: the arena does not tell -0 from +0, so
// neither may the bindings (a sign of zero would otherwise leak across rules).
inline Val canonical(Val v) {
    if (v.is_const)
        for (float& x : v.c.v) x = without_minus_zero(x);
    return v;
}

// Arguments a call may have and still fold here (more go to the generic fold).
constexpr size_t kMaxFoldArgs = 8;

// A folded value in the form Material::fold gives it: ints truncated, floats broadcast.
inline FoldValue normalised(FoldValue v) {
    if (v.type == Type::Int) v.v[0] = v.v[1] = v.v[2] = float(int(v.v[0]));
    else if (v.type == Type::Float) v.v[1] = v.v[2] = v.v[0];
    return v;
}

// Whether two values would be the same term: equal constants (hash-consing merges
// them) or the identical term.
bool same_value(const Val& a, const Val& b);

// The folds of the evaluator on constants, shared with the template optimiser so that
// what it folds at load time is bit for bit what a rewrite would fold.
// A call of a foldable built-in, typed `t` (ints truncated, scalars broadcast); false
// if it does not fold (not foldable, too many arguments, NaN/Inf result).
bool fold_call(Fn fn, Type t, std::span<const FoldValue> args, FoldValue& out);
// A conversion of a constant to type `t`; false if it does not fold.
bool fold_convert(const FoldValue& x, Type t, FoldValue& out);
// fold_convert to a triple type `t` of a numeric x, inline: fold_builtin's cast without
// its dispatch (scalars broadcast, triples copy, NaN/Inf do not fold).
inline bool fold_to_triple(const FoldValue& x, Type t, FoldValue& out) {
    const bool triple = is_triple(x.type);
    for (int l = 0; l < 3; ++l) out.v[l] = x.v[triple ? l : 0];
    if (!std::isfinite(out.v[0]) || !std::isfinite(out.v[1]) || !std::isfinite(out.v[2])) return false;
    out.type = t;
    return true;
}
// The value of a numeric template constant (ints and floats broadcast).
FoldValue const_fold_value(const ConstValue& c);

// The payload of the constant term of a folded numeric value (ints by value, floats
// broadcast, triples by lane), as Material::const_int, const_float and const_triple
// intern it; with its hash known, interning it skips the hashing (RuleSet::pconst_hashes).
struct ConstantLeaf {
    Type type;
    int32_t ival;
    float x, y, z;
    uint32_t hash() const { return Material::leaf_hash(Op::Const, type, ival, x, y, z); }
    TermId intern(Material& m, uint32_t hash) const { return m.intern_leaf_hashed(Op::Const, type, ival, x, y, z, hash); }
};
inline ConstantLeaf constant_leaf(const FoldValue& c) {
    switch (c.type) {
        case Type::Int: return {Type::Int, int(c.v[0]), 0, 0, 0};
        case Type::Float: return {Type::Float, 0, c.v[0], c.v[0], c.v[0]};
        default: return {c.type, 0, c.v[0], c.v[1], c.v[2]};
    }
}
// The constant term of a folded numeric value, as the evaluator interns it.
inline TermId intern_constant(Material& m, const FoldValue& c) {
    const ConstantLeaf l = constant_leaf(c);
    return l.intern(m, l.hash());
}

// Memoised template values (see TMemo), reused from one rewrite to the next: every
// entry carries the stamp of the pass or application that computed it, so starting a
// new one clears nothing.
class TemplateMemo {
public:
    // Starts the rewrite of one material with a rule set of `nodes` template nodes.
    void begin_pass(size_t nodes);
    // Starts one rule application (or realisation): new slot values.
    void begin_application() { app_ = next(); }

    // The value file of the rule set's programs (rule_set.h): its registers, its slots,
    // then its constants, which are copied in only when the file was last built for
    // other programs (RuleSet::program_id). A few files are kept, for the rule sets of
    // a LOD chain that alternate.
    Val* file(const RuleSet& rs);

    // The entries of the caller's constant cache that the evaluator set, so that the
    // next pass resets only those (a string constant's term belongs to one material).
    std::vector<uint32_t>& consts_set() { return consts_set_; }

    // The constant terms interned in this pass, by value: most rules build the same
    // few constants (0, 1, colour(1), an IOR), and a hit skips the arena's hashing.
    // The entry for c (kNoTerm if none); put_const_term records one.
    TermId const_term(const FoldValue& c) const {
        const ConstEntry& e = const_cache_[const_slot(c)];
        return e.stamp == pass_ && e.type == c.type && std::bit_cast<uint32_t>(e.v[0]) == std::bit_cast<uint32_t>(c.v[0]) &&
                       std::bit_cast<uint32_t>(e.v[1]) == std::bit_cast<uint32_t>(c.v[1]) &&
                       std::bit_cast<uint32_t>(e.v[2]) == std::bit_cast<uint32_t>(c.v[2])
                   ? e.id
                   : kNoTerm;
    }
    void put_const_term(const FoldValue& c, TermId id) {
        const_cache_[const_slot(c)] = {pass_, c.type, {c.v[0], c.v[1], c.v[2]}, id};
    }

    bool has(uint32_t node, TMemo m) const { return stamp_[node] == current(m); }
    Val& get(uint32_t node) { return val_[node]; }
    void put(uint32_t node, TMemo m, const Val& v) {
        stamp_[node] = current(m);
        val_[node] = v;
    }

private:
    struct ConstEntry {
        uint32_t stamp = 0;
        Type type = Type::Float;
        float v[3] = {0, 0, 0};
        TermId id = kNoTerm;
    };
    static constexpr size_t kConstCacheBits = 6;
    static size_t const_slot(const FoldValue& c) {
        uint32_t h = std::bit_cast<uint32_t>(c.v[0]) * 0x9e3779b1u ^ std::bit_cast<uint32_t>(c.v[1]) * 0x85ebca6bu ^
                     std::bit_cast<uint32_t>(c.v[2]) * 0xc2b2ae35u ^ uint32_t(c.type);
        return (h * 0x9e3779b1u) >> (32 - kConstCacheBits);
    }
    uint32_t current(TMemo m) const { return m == TMemo::Pass ? pass_ : app_; }
    // The next stamp; inline, as every rule application takes one.
    uint32_t next() { return ++clock_ != 0 ? clock_ : wrap(); }
    uint32_t wrap();

    struct File {
        uint64_t id = 0;
        std::vector<Val> values;
    };
    static constexpr size_t kFiles = 4;

    std::vector<uint32_t> stamp_;
    std::vector<Val> val_;
    File files_[kFiles];
    size_t next_file_ = 0;
    std::vector<uint32_t> consts_set_;
    ConstEntry const_cache_[size_t(1) << kConstCacheBits];
    uint32_t clock_ = 0, pass_ = 0, app_ = 0;
};

class TemplateEval {
public:
    static constexpr size_t kMaxArgs = 48;

    TemplateEval(Material& m, const RuleSet& rs, TermId* const_cache, const double* option_values,
                 TemplateMemo& memo);

    // The slots of the rule application: the value file's (rule_set.h), which the
    // programs read in place. load_slots copies n values in (a realisation's fields).
    Val* slots() { return slots_; }
    void load_slots(const Val* v, size_t n) { std::copy(v, v + n, slots_); }
    Val val(uint32_t node) {
        const TNode& t = rs_.tnodes[node];
        if (t.op == TOp::Slot) return slots_[t.a];
        if (t.memo == TMemo::None) return compute_node(node, t);
        if (memo_.has(node, t.memo)) return memo_.get(node);
        Val v = compute_node(node, t);
        memo_.put(node, t.memo, v);
        return v;
    }
    // The value as a term.
    TermId eval(uint32_t node) { return term_at(node, val(node)); }
    TermId term(const Val& v);
    // The value of term t: the term, and its constant when it is a numeric one.
    Val of_term(TermId t) const {
        Val r;
        load_term(t, r);
        return r;
    }
    // of_term into r in place, inline: the rewriter binds every closure argument with it,
    // and a call returning the value went through a temporary on the stack.
    void load_term(TermId t, Val& r) const {
        // The term is read before r is written (r may alias nothing of it, but the
        // compiler cannot know): its type, and its value if it is a numeric constant.
        const Type type = m_.term(t).type;
        float v[3] = {0, 0, 0};
        const bool is_const = m_.const_value(t, v);
        r.id = t;
        r.is_const = is_const;
        r.c.type = is_const ? type : Type::Float;
        std::copy(v, v + 3, r.c.v);
    }
    // Runs a rule's program (RuleSet::rule_programs) on the slots: its where-bindings
    // go to the slots, its fields to `fields`; false if a guard fails.
    bool run_rule(const TProgram& p, Val* fields) { return exec(p, fields); }
    // Runs a normal form's realisation program (RuleSet::realise_programs) on the
    // slots; returns the closure it built.
    TermId realise(const TProgram& p) {
        exec(p, nullptr);
        return operand_term(p.result);
    }

    // One instruction (template_steps.h), for exec and for compiled programs
    // (compiled_rules.h): r is the value file, slots its slots, fields a rule's result.
    // Returns kStepNext, kStepFail (a guard failed), kStepEnd, or the instruction of
    // the program to jump to. Known has a bit per operand of a fold that is a numeric
    // constant of the rule set (compiled programs know which), so is not tested.
    static constexpr int kStepNext = -1, kStepFail = -2, kStepEnd = -3;
    template <POp OP, unsigned Known = 0>
    int step(const PInstr& in, Val* r, Val* slots, Val* fields);
    Val* file() const { return file_; }

private:
    // The term of value v of `node`; a memoised node keeps the term it interned.
    TermId term_at(uint32_t node, const Val& v) {
        if (v.id != kNoTerm) return v.id;
        TermId id = term(v);
        const TNode& t = rs_.tnodes[node];
        if (t.memo != TMemo::None && memo_.has(node, t.memo)) memo_.get(node).id = id;
        return id;
    }
    // The node's program when it has one, else the walk. walking_: the walk of a
    // select on a varying condition, inside a program, whose pure descendants must
    // not start programs of their own (the program's registers are in use).
    Val compute_node(uint32_t node, const TNode& t) {
        if (node < nprograms_ && programs_[node] >= 0 && !walking_) return run(rs_.programs[size_t(programs_[node])]);
        return compute(t);
    }
    // Runs a program: the walk's result, and the walk's terms in the walk's order.
    Val run(const TProgram& p);
    // The loop of run and run_rule; fields are for a rule's program only.
    bool exec(const TProgram& p, Val* fields);
    Val compute(const TNode& t);
    // A Call instruction that the fast folds did not take.
    void run_call(const PInstr& in);
    // The term of an operand's value. Inline for the common case, a value that has its
    // term (a bound argument, a register already interned): the realisation reads every
    // closure argument through it.
    TermId operand_term(uint16_t x) {
        const TermId id = file_at(file_, x).id;
        return id != kNoTerm ? id : new_operand_term(x);
    }
    // operand_term of a value that has no term yet (a constant). Inline too: most misses
    // are rule-set constants whose term this rewrite has already made (out of line, the
    // call cost more than the lookup).
    TermId new_operand_term(uint16_t x) {
        // A register keeps its term, as the memo keeps a node's; slots and constants are
        // read-only here, and interning them again finds the same term.
        Val& v = file_at(file_, x);
        if (x < file_slots_) return v.id = term(v);
        if (x < file_consts_) return term(v);
        // A constant of the rule set: its term is kept for the rest of the rewrite.
        const uint32_t index = file_index(uint16_t(x - file_consts_));
        const TermId c = consts_[index];
        return c != kNoTerm ? c : new_pconst_term(index);
    }
    // The term of numeric constant `index` of the rule set (RuleSet::pconsts) when the
    // constant cache has none yet; kept there for the rest of the rewrite, as a string
    // constant's is (operand_term reads it).
    [[gnu::noinline]] TermId new_pconst_term(uint32_t index);
    // The term of a closure argument of a realisation program (a PArg).
    TermId arg_term(uint32_t a) { return a & kPArgConst ? constant(int32_t(a & ~kPArgConst)) : operand_term(uint16_t(a)); }
    Val closure_val(TermId id) const {
        Val v;
        v.id = id;
        return v;
    }
    // a + b, where the null closure adds nothing: Material::add would rebuild the other
    // operand, which is canonical, from its parts and find every term again.
    TermId add_closures(TermId a, TermId b) {
        if (m_.is_null_closure(b)) return a;
        if (m_.is_null_closure(a)) return b;
        return m_.add(a, b);
    }
    // A call that did not fold, on its arguments' terms.
    Val make_call(Fn fn, Type t, const TermId* ids, size_t n);
    template <size_t N>
    Val call_n(const TNode& t, const uint32_t* kids);
    // The term of constant `index` of the rule set, kept for the rest of the rewrite.
    TermId constant(int32_t index) {
        const TermId c = consts_[index];
        return c != kNoTerm ? c : new_constant(index);
    }
    // constant() when the cache has none yet: interns it and keeps it.
    TermId new_constant(int32_t index);
    Val call(const TNode& t, const uint32_t* kids);
    Val scale(const uint32_t* kids);
    // The slot a Scale's weight node reads, when it is a slot or the conversion of one.
    const Val* slot_weight(uint32_t node) const;

    Material& m_;
    const RuleSet& rs_;
    TermId* consts_;
    const double* option_values_;
    TemplateMemo& memo_;
    const int32_t* programs_;  // RuleSet::tprogram
    size_t nprograms_;
    Val* file_;   // the value file: registers first
    Val* slots_;  // its slots
    uint32_t file_slots_;  // the operand (value_file.h) of the first slot
    uint32_t file_consts_;  // the operand of the first constant
    bool walking_ = false;
    TermId globals_[size_t(GlobalId::Count)];
};

}  // namespace cl::rw
