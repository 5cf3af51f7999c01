#pragma once
#include <cstdint>
#include <functional>
#include <initializer_list>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "algebra/catalog.h"
#include "algebra/term.h"

namespace cl {

// A shader parameter. With parameter binding on (the default of the front-end), a
// parameter's uses are replaced by its default value; otherwise they stay Param terms.
struct ShaderParam {
    std::string name;
    Type type = Type::Float;
    bool is_output = false;
    TermId default_value = kNoTerm;  // a term of the function graph (or closure)
    std::vector<std::pair<std::string, std::string>> metadata;  // [[ type name = value ]]
    SourceLoc loc;
};

// A named result of the shader: "Ci", or an output parameter's final value.
struct ShaderOutput {
    std::string name;
    TermId value = kNoTerm;
};

// One material: a hash-consed term arena plus the shader's interface.
//
// Invariants (checked by check_invariants): children have smaller ids than their
// parent, so a forward loop over ids is a bottom-up traversal; equal (op, type,
// payload, children) means equal id; closure terms are in canonical form:
//   closure := Sum(k_1..k_n)          n != 1, no nested Sum, k_i sorted, distinct bases
//            | k
//   k       := Scale(w, b) | b        w a non-constant or non-one Color weight
//   b       := Closure(args...) | Layer(closure, closure)
// The builder functions below keep these invariants: every closure they return is
// canonical, and constant function sub-terms are folded.
class Material {
public:
    explicit Material(const Catalog& catalog = Catalog::builtin());

    // ---- arena ------------------------------------------------------------
    size_t size() const { return terms_.size(); }
    const Term& term(TermId id) const { return terms_[id]; }
    std::span<const TermId> kids(TermId id) const {
        const Term& t = terms_[id];
        return {kids_.data() + t.kids_begin, t.nkids};
    }
    TermId kid(TermId id, size_t i) const { return kids_[terms_[id].kids_begin + i]; }
    // Raw hash-consing constructor: no folding, no canonicalisation.
    TermId intern(Op op, Type type, int32_t ival, const float f[3], std::span<const TermId> kids,
                  SourceLoc loc = {});
    // The hash-consing hash of a term without children (a constant or global), and its
    // intern with that hash: for a caller that interns the same constants into many
    // arenas (a rule set's numeric constants, into every material it rewrites), which
    // can then hash them once. intern_leaf_hashed(..., leaf_hash(...)) is const_int,
    // const_float, const_triple or global of the same payload.
    static uint32_t leaf_hash(Op op, Type type, int32_t ival, float x, float y, float z);
    TermId intern_leaf_hashed(Op op, Type type, int32_t ival, float x, float y, float z, uint32_t hash,
                              SourceLoc loc = {});

    // ---- function graph ---------------------------------------------------
    TermId const_int(int v, SourceLoc loc = {});
    TermId const_float(float v, SourceLoc loc = {});
    TermId const_triple(Type t, float x, float y, float z, SourceLoc loc = {});
    TermId const_color(float r, float g, float b, SourceLoc loc = {}) { return const_triple(Type::Color, r, g, b, loc); }
    TermId const_string(std::string_view s, SourceLoc loc = {}) { return const_string(s, string_hash(s), loc); }
    TermId const_string(std::string_view s, uint32_t hash, SourceLoc loc = {});  // hash: string_hash(s)
    TermId global(GlobalId g, SourceLoc loc = {});
    TermId param(uint32_t index, SourceLoc loc = {});
    // A call with an explicit result type. Folds when every argument is constant and
    // the built-in is foldable, and applies identities (x*1, x+0, x*0 for finite x,
    // select on a constant condition, cast of a constant).
    TermId call(Fn fn, Type result, std::span<const TermId> args, SourceLoc loc = {});
    TermId call(Fn fn, Type result, std::initializer_list<TermId> args, SourceLoc loc = {}) {
        return call(fn, result, std::span<const TermId>(args.begin(), args.size()), loc);
    }
    // A call whose result type follows the built-in's rule; numeric arguments of
    // componentwise built-ins are promoted to the result type first.
    TermId apply(Fn fn, std::span<const TermId> args, SourceLoc loc = {});
    TermId apply(Fn fn, std::initializer_list<TermId> args, SourceLoc loc = {}) {
        return apply(fn, std::span<const TermId>(args.begin(), args.size()), loc);
    }
    // Converts a numeric term to type t (float -> triple broadcast, triple -> other
    // triple kind, int -> float). Returns x itself when it already has type t.
    TermId convert(TermId x, Type t, SourceLoc loc = {});
    // Component i (0..2) of a triple.
    TermId component(TermId x, int i, SourceLoc loc = {});

    // ---- closures (canonicalising) ---------------------------------------
    TermId null_closure() const { return null_; }
    // A catalog or opaque closure with all its arguments (params then keywords).
    TermId closure(uint32_t closure_id, std::span<const TermId> args, SourceLoc loc = {});
    TermId scale(TermId weight, TermId c, SourceLoc loc = {});  // weight: float or color
    TermId sum(std::span<const TermId> cs, SourceLoc loc = {});
    TermId add(TermId a, TermId b, SourceLoc loc = {});
    TermId layer(TermId top, TermId base, SourceLoc loc = {});
    // mix(a, b, t) = (1 - t) * a + t * b, t float or color.
    TermId mix(TermId a, TermId b, TermId t, SourceLoc loc = {});

    // ---- queries ------------------------------------------------------------
    bool is_const(TermId id) const { return terms_[id].op == Op::Const; }
    bool is_null_closure(TermId id) const { return terms_[id].op == Op::Sum && terms_[id].nkids == 0; }
    // Constant value as float triple (scalars broadcast); false if not constant.
    // Inline, as the checks below: the rewriter reads every bound argument with it.
    bool const_value(TermId id, float out[3]) const {
        const Term& t = terms_[id];
        if (t.op != Op::Const) return false;
        if (t.type == Type::Int) {
            out[0] = out[1] = out[2] = static_cast<float>(t.ival);
            return true;
        }
        if (t.type == Type::Float || is_triple(t.type)) {
            const bool triple = is_triple(t.type);
            for (int i = 0; i < 3; ++i) out[i] = t.f[triple ? i : 0];
            return true;
        }
        return false;
    }
    bool is_const_zero(TermId id) const {  // every component exactly 0
        float v[3];
        return const_value(id, v) && v[0] == 0 && v[1] == 0 && v[2] == 0;
    }
    bool is_const_one(TermId id) const {  // every component exactly 1
        float v[3];
        return const_value(id, v) && v[0] == 1 && v[1] == 1 && v[2] == 1;
    }
    // Splits a canonical closure term k into (weight or kNoTerm, base).
    std::pair<TermId, TermId> split_scale(TermId k) const;
    // The terms of a canonical closure: Sum children, a single term, or none.
    std::vector<TermId> summands(TermId c) const;

    // ---- strings and declarations ----------------------------------------
    uint32_t intern_string(std::string_view s) { return intern_string(s, string_hash(s)); }
    // The same with the string's hash (string_hash(s)) computed by the caller, e.g. once
    // for a rule set's string constants, which every rewrite interns again.
    uint32_t intern_string(std::string_view s, uint32_t hash);
    static uint32_t string_hash(std::string_view s) { return static_cast<uint32_t>(std::hash<std::string_view>{}(s)); }
    const std::string& str(uint32_t id) const { return strings_[id]; }
    const std::string& const_str(TermId id) const { return strings_[terms_[id].ival]; }
    const Catalog& catalog() const { return *catalog_; }
    // Catalog entries first, then the opaque closures declared by this material.
    const ClosureDecl& closure_decl(uint32_t id) const;
    uint32_t add_opaque_closure(ClosureDecl decl);  // returns its closure id
    const std::vector<ClosureDecl>& opaque_closures() const { return opaque_; }
    // Closure id by name: catalog main form, then opaque; -1 if unknown.
    int closure_id(std::string_view name) const;

    // ---- the shader interface ---------------------------------------------
    std::string name;         // shader name
    std::string kind;         // "surface", "shader", "volume", "displacement", "expr"
    std::string source_path;  // file it came from ("<expr>" for -e)
    std::vector<ShaderParam> params;
    std::vector<ShaderOutput> outputs;
    TermId root = kNoTerm;    // the closure the material produces (Ci or its output closure)
    std::vector<std::string> notes;  // e.g. "closure input 'base' left free", "approximated: thinlayer"

private:
    // A vector whose copies keep room to grow: a material is copied to be extended
    // (a rewrite appends its terms to a copy of the input), and an exactly sized copy
    // would be reallocated and copied again by the first append.
    template <class T>
    struct GrowableVector : std::vector<T> {
        GrowableVector() = default;
        GrowableVector(const GrowableVector& o) : std::vector<T>() {
            this->reserve(o.size() + o.size() / 2 + 64);
            this->insert(this->end(), o.begin(), o.end());
        }
        GrowableVector(GrowableVector&&) noexcept = default;
        GrowableVector& operator=(const GrowableVector&) = default;
        GrowableVector& operator=(GrowableVector&&) noexcept = default;
    };
    // A slot of the hash-consing table: the term and the low 32 bits of its key's hash,
    // so that probing compares terms only on a hash match and growing needs no rehash.
    struct Slot {
        TermId id = kNoTerm;
        uint32_t hash = 0;
    };
    // intern() of a term without children (constants, globals): no child hashing,
    // aliasing check or child copy, which is most of a constant's cost.
    TermId intern_leaf(Op op, Type type, int32_t ival, float x, float y, float z, SourceLoc loc);
    inline TermId insert(size_t slot, uint32_t h, Op op, Type type, int32_t ival, const float f[3],
                         std::span<const TermId> kid_ids, SourceLoc loc);
    static void grow_table(std::vector<Slot>& table);
    TermId fold(Fn fn, Type result, std::span<const TermId> args, SourceLoc loc);
    TermId make_scale_raw(TermId w, TermId b, SourceLoc loc);

    const Catalog* catalog_;
    GrowableVector<Term> terms_;
    GrowableVector<TermId> kids_;
    // Open-addressing hash set of term ids (kNoTerm = empty), sized to a power of two.
    std::vector<Slot> table_;
    size_t table_count_ = 0;
    // The strings by id, and an open-addressing set of their ids (the same Slot as the
    // term table, sized to a power of two). A rewrite interns its rule set's string
    // constants (e.g. "ggx") into a fresh copy of every material it rewrites; inserting
    // into this table allocates nothing (a node-based map allocated a node per insert,
    // and copying the material copied every node).
    GrowableVector<std::string> strings_;
    std::vector<Slot> string_table_;
    std::vector<ClosureDecl> opaque_;
    TermId null_ = kNoTerm;
};

// Verifies the arena invariants: child ids below parent ids, types consistent,
// unique hash-consing, canonical closure form. Returns one message per violation.
std::vector<std::string> check_invariants(const Material& m);

}  // namespace cl
