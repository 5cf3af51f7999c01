#pragma once
// A compiled, checked rule set: the target's normal forms (the matcher's states), the
// rules, and the BURS-style tables indexed by (operator, child states).
//
// How the tables work (Kettner 2017, section 2.1; iburg/BURS):
//  - Every closure node of a material gets a state: one of the target's normal forms,
//    together with the terms of that form's fields (function-graph terms).
//  - A leaf Closure(id, args) looks up leaf[id]; Scale(w, c) looks up scale[state(c)];
//    a binary Sum looks up add[s_a][s_b]; Layer(top, base) looks up layer[s_t][s_b].
//    An n-ary Sum folds pairwise from the left through the binary add table, so there
//    is no argument limit.
//  - Each cell holds an ordered list of candidate rules. Guarded candidates are tried
//    in order; the checker proves that every reachable cell ends with an unguarded
//    one (totality), so a match always exists.
//  - A rule's replacement is a normal-form constructor (or a child passed through),
//    so its result state is known at compile time and one bottom-up pass terminates.
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "algebra/catalog.h"
#include "algebra/fold.h"
#include "algebra/term.h"
#include "algebra/types.h"
#include "core/diagnostics.h"

namespace cl::rw {

// ---- templates: expressions that build terms at rewrite time --------------------

enum class TOp : uint8_t {
    Slot,       // a: slot index (pattern variable, where-binding, or field)
    Const,      // a: index into RuleSet::consts
    Option,     // a: option index (value may be overridden per rewrite)
    Global,     // a: GlobalId
    Call,       // a: Fn; type: result type; kids already converted to the needed types
    Convert,    // kid 0 converted to `type`
    Select,     // lazy c ? x : y (only the taken branch is built when c is constant)
    Same,       // 1 if kid 0 and kid 1 are the identical term (hash-consing), else 0
    ArrayMean,  // mean of the elements of a colour array term (MakeArray), else 0.5 grey
    Closure,    // a: catalog closure id; kids: all args (params then keywords)
    Scale,      // kid 0: colour weight, kid 1: closure
    Add,        // closure + closure
    Layer,      // layer(top, base)
    Null,       // the null closure
};

// How the evaluator keeps a node's value (set by optimise_templates, template_optimise.cpp):
// a node without slots below it is the same for the whole rewrite of a material; a
// node with several parents is the same within one rule application.
enum class TMemo : uint8_t {
    None,         // evaluated at each use (cheap, or used once)
    Application,  // kept for one rule application (or one realisation)
    Pass,         // kept for the whole rewrite of one material
};

struct TNode {
    TOp op = TOp::Const;
    Type type = Type::Float;
    uint16_t nkids = 0;
    uint32_t kids = 0;  // index into RuleSet::tkids
    int32_t a = 0;
    TMemo memo = TMemo::None;
};

// ---- template programs: the pure parts of templates as flat code ----------------
// A pure template node (arithmetic, conversions, selects and same() over slots,
// numeric constants, options and globals) is also compiled to a program: its DAG in
// post-order, one register per node, a select as a branch over its two arms
// (template_program.cpp). The evaluator runs it in one loop instead of a recursive
// walk, in the walk's order, so it builds the same terms in the same order; a select
// on a varying condition is built by the walk (TemplateEval::run).
// A value during evaluation: a term, a constant, or both (template_eval.h).
struct Val {
    TermId id = kNoTerm;  // the term, when there is one
    bool is_const = false;
    FoldValue c;          // the value when is_const (type, broadcast scalars)
};

// While a program is built, an operand names a register, a slot or a numeric constant:
// the bank in the top two bits, the index in the others. Once built, every operand is
// relocated to one flat index into the evaluator's value file, which holds the
// registers, then the slots, then the constants (RuleSet::file_slots/file_consts), so
// that reading one costs one indexed load instead of a bank look-up; it is stored as
// that index's offset (value_file.h), so the load needs no multiply.
constexpr uint16_t kOperandRegister = 0, kOperandSlot = 1, kOperandConst = 2;
constexpr uint16_t kOperandIndexBits = 14;
constexpr uint16_t operand(uint16_t bank, uint32_t index) { return uint16_t((bank << kOperandIndexBits) | index); }

enum class POp : uint8_t {
    Option,   // a: option index
    Global,   // a: GlobalId
    Call,     // a: Fn; n arguments in src
    // The commonest folds of a float Call, as fold_call does them (lane by lane;
    // luminance of a float result); a Call when they do not fold.
    Add, Sub, Mul, Div, Min, Max, Pow, Neg, Sqrt, Clamp, Mix, Luminance,
    // The same folds of a triple result (type: which triple), three lanes each.
    AddT, SubT, MulT, DivT, MinT, MaxT, PowT, NegT, SqrtT, ClampT, MixT,
    Convert,  // src[0] converted to type
    Same,     // src[0], src[1]
    Branch,   // jump to a if src[0] is a zero constant; on a varying one, the walk
              // builds the select (RuleSet::pselects[src[1]]) into dst
    Jump,     // jump to a
    Move,     // dst = src[0]
    // Only in a rule's program (RuleSet::rule_programs):
    Walk,        // dst = the walk's value of template node a (a part that is not pure)
    StoreSlot,   // where-binding: slot a = src[0], canonical (n = 1: src[0] is a slot,
                 // canonical already)
    Guard,       // ends the program as failed unless src[0] passes (a: 1 for `maybe`)
    StoreField,  // field a of the result = src[0], canonical (n as for StoreSlot); once
                 // built, a of both is an offset (value_file.h) into the slots or fields
    // Only in a normal form's realisation program (RuleSet::realise_programs), which
    // builds its closures in the walk's order (template_program.cpp):
    Term,           // dst = closure argument a (a PArg) with its term made
    Closure,        // dst = closure a of the n arguments pargs[src[0] | src[1] << 16 ...]
    ScaleBegin,     // weight src[0]: 0 -> dst = the null closure, jump to a; 1 -> dst marks
                    // a unit weight; else dst = the weight's term. Then the closure's code
    ScaleEnd,       // dst = src[0] for a unit weight, else the scale of dst's term by it
    AddClosures,    // dst = src[0] + src[1]
    LayerClosures,  // dst = layer(src[0], src[1])
    NullClosure,    // dst = the null closure
    // After the last instruction of every program, also of one with no instructions
    // (not counted in TProgram::count), and first in RuleSet::pcode, where a program
    // that was never built (begin 0, count 0) starts: the evaluator's threaded dispatch
    // stops on it instead of testing for the end per step, so running any program is safe.
    End,
};
// dst is a register; src are operands (Branch: src[1] is an index into pselects); once
// built, both are file offsets (value_file.h).

// An argument of a realisation's closure (POp::Closure, POp::Term): an operand, or with
// kPArgConst the index of a non-numeric constant of RuleSet::consts (a string), whose
// term the evaluator keeps for the whole rewrite.
constexpr uint32_t kPArgConst = 0x80000000u;

struct PInstr {
    POp op = POp::Move;
    Type type = Type::Float;
    uint8_t n = 0;
    uint16_t dst = 0;
    uint16_t src[3] = {0, 0, 0};
    int32_t a = 0;
};

// A select of a program: its template node, and where its code ends.
struct PSelect {
    uint32_t node = 0;
    uint32_t end = 0;
};

struct TProgram {
    uint32_t begin = 0;   // index into RuleSet::pcode
    uint32_t count = 0;   // instructions, then one End
    uint16_t result = 0;  // the operand of the root's value
};

struct ConstValue {
    Type type = Type::Float;
    float f[3] = {0, 0, 0};
    int i = 0;
    std::string s;
    uint32_t s_hash = 0;  // Material::string_hash(s), when s_hashed: a rewrite interns s again
    bool s_hashed = false;
};

// A program of a shipped rule set compiled to C++ (compiled_rules.h): runs the
// program's instructions on the evaluator, as TemplateEval::exec does.
class TemplateEval;
using CompiledProgram = bool (*)(TemplateEval& ev, Val* fields);

// ---- the target --------------------------------------------------------------

struct Field {
    std::string name;
    Type type = Type::Float;
    uint32_t default_tmpl = 0;  // template (no slots) giving the default value
    SourceLoc loc;
};

struct NormalForm {
    std::string name;
    std::vector<Field> fields;
    uint32_t realise_tmpl = 0;  // closure template; slot i = field i
    bool is_null = false;       // realises as the null closure: the empty Sum's state
    SourceLoc loc;

    // Declares the next field (the compiler adds every field through this).
    void add_field(Field f) {
        field_name_spans.emplace_back(uint32_t(field_name_chars.size()), uint32_t(f.name.size()));
        field_name_chars += f.name;
        fields.push_back(std::move(f));
    }
    // fields[i].name, read from a copy of the names side by side: the rewriter names
    // every field of each rewrite's result (FormField), and read from `fields`, 56
    // bytes apart, the names cost about a cache line each (a rewrite starts with those
    // lines cold).
    std::string_view field_name(size_t i) const {
        return {field_name_chars.data() + field_name_spans[i].first, field_name_spans[i].second};
    }
    std::string field_name_chars;
    std::vector<std::pair<uint32_t, uint32_t>> field_name_spans;  // (begin, size) in field_name_chars
};

struct Option {
    std::string name;
    double value = 0;
    SourceLoc loc;
};

// ---- rules -----------------------------------------------------------------------

enum class Shape : uint8_t { Leaf, Scale, Add, Layer };

// Where a pattern variable's term comes from. For Add and Layer, child 0 is the left
// (top) operand, child 1 the right (base); Scale has the weight and child 1.
struct Binding {
    enum Kind : uint8_t { Arg, Field, Weight } kind = Arg;
    uint8_t child = 0;    // Field: which child
    uint16_t index = 0;   // Arg: closure argument index; Field: field index
    uint16_t slot = 0;
    bool equality = false;  // a repeated variable: must equal the slot's term
};

struct Guard {
    bool maybe = false;
    uint32_t tmpl = 0;
    SourceLoc loc;
};

// A run of Field bindings that copy `count` consecutive fields of one child to
// consecutive slots: one block copy instead of one binding step per field.
struct FieldCopy {
    uint16_t slot = 0;
    uint16_t index = 0;  // the child's first field
    uint16_t count = 0;
    uint8_t child = 0;
};

// One child position of a Scale/Add/Layer pattern.
struct ChildPattern {
    int state = -1;  // -1: a variable (or `_`) standing for any state
};

// The members that every rule application reads (Pass::try_rule) come first, side by
// side: a rewrite starts with the rule set's cache lines cold, and spread over the
// struct (272 bytes) they cost about five lines per rule tried instead of three.
struct Rule {
    Shape shape = Shape::Leaf;
    int result_state = -1;     // >= 0: a constructor of that normal form
    int passthrough = -1;      // >= 0: the replacement is child k unchanged
    std::vector<Binding> binds;
    // Set by the optimiser (plan_bindings, binding_plan.cpp) when it applies: `binds`
    // as block copies of the child fields that are bound once, then the other
    // bindings in their order. Empty field_copies: the rewriter runs `binds`.
    std::vector<FieldCopy> field_copies;
    std::vector<Binding> other_binds;
    // Set with the rule's program (template_program.cpp): one value per field, the
    // canonical constant of a field whose replacement is a numeric constant, copied
    // in one block before the program runs, which stores only the other fields.
    // Empty: the program stores every field.
    std::vector<Val> const_fields;
    std::vector<uint32_t> field_tmpls;  // one per field of result_state
    std::string name;
    SourceLoc loc;
    // Leaf: the closures matched (one catalog id, a kind class, or opaque).
    std::vector<uint32_t> leaf_ids;
    bool leaf_opaque = false;
    ChildPattern child[2];
    std::vector<std::pair<uint16_t, uint32_t>> wheres;  // slot <- template, in order
    std::vector<Guard> guards;
    uint16_t nslots = 0;
    bool unconditional() const {
        if (!guards.empty()) return false;
        for (const Binding& b : binds)
            if (b.equality) return false;
        return true;
    }
};

struct Candidate {
    uint16_t rule = 0;
    uint8_t swapped = 0;  // Add only: the pattern's operands match (right, left)
};

struct Cell {
    uint32_t begin = 0;
    uint32_t count = 0;
};

class RuleSet {
public:
    std::string target;
    std::string path;
    SourceLoc target_loc;
    const Catalog* catalog = nullptr;
    std::vector<NormalForm> states;
    std::vector<Option> options;
    // Option i's value, side by side for the evaluator (Compiler::options keeps it equal
    // to options[i].value): a rewrite without overrides reads these in place instead of
    // copying them from `options`, 56 bytes apart.
    std::vector<double> option_defaults;
    std::vector<Rule> rules;
    int null_state = -1;

    // Template storage.
    std::vector<TNode> tnodes;
    std::vector<uint32_t> tkids;
    std::vector<ConstValue> consts;
    // Programs (empty for a rule set compiled without optimisation): tprogram has one
    // entry per template node, the index of its program or -1.
    std::vector<int32_t> tprogram;
    std::vector<TProgram> programs;
    std::vector<PInstr> pcode;
    std::vector<PSelect> pselects;
    std::vector<uint32_t> pargs;  // the realisation programs' closure arguments (PArg)
    std::vector<Val> pconsts;  // the numeric constants as the evaluator folds them
    // Material::leaf_hash of each numeric constant's term (0 for the others), so that a
    // rewrite interns the constants it needs as terms without hashing them again.
    std::vector<uint32_t> pconst_hashes;
    uint32_t pregisters = 0;         // the most registers a program uses
    // The slots the evaluator provides: the most any rule binds or any normal form
    // has fields (a realisation's slots are its fields), at least 64.
    uint32_t pslots = 64;
    // Identifies pconsts and the operand layout for the evaluator's value file: set
    // anew by every build of the programs (0: none built). A copy of the rule set keeps
    // it, with the same constants; whoever changes pconsts must build the programs again.
    uint64_t program_id = 0;
    // The programs compiled to C++ at build time (compiled_rules.h), by the pcode index
    // of their first instruction: set by load_rule_set when the rule file's programs
    // are those of a shipped rule set, bit for bit (an edit of a formula's shape makes
    // them differ, and the evaluator interprets them; the compiled code reads constants
    // from this rule set). Cleared by every build of the programs.
    std::vector<CompiledProgram> compiled;
    CompiledProgram compiled_program(uint32_t begin) const {
        return begin < compiled.size() ? compiled[begin] : nullptr;
    }
    uint32_t file_slots() const { return pregisters; }            // first slot of the value file
    uint32_t file_consts() const { return pregisters + pslots; }  // first constant
    size_t file_size() const { return size_t(file_consts()) + pconsts.size(); }
    // One program per rule (count 0 and no Rule::const_fields: none, the templates
    // run one by one): its where-bindings, guards and fields in try_rule's order, so
    // that a sub-expression they share is computed once per application.
    std::vector<TProgram> rule_programs;
    bool has_rule_program(size_t rule) const {
        return rule < rule_programs.size() && (rule_programs[rule].count || !rules[rule].const_fields.empty());
    }
    // One program per normal form (count 0: none, the walk realises it): its
    // realisation template's closures and arguments, built as the walk builds them.
    // Clearing it makes the rewriter walk (test_realise_programs.cpp compares the two).
    std::vector<TProgram> realise_programs;
    const TProgram* realise_program(int state) const {
        return size_t(state) < realise_programs.size() && realise_programs[size_t(state)].count
                   ? &realise_programs[size_t(state)]
                   : nullptr;
    }

    // Test switch: false makes a rewrite take the general paths that the realisation's
    // shortcuts replace (a Scale weight read off its slot; an input root that is its
    // own realisation realised again for its outputs), so that a test can compare the
    // two term for term (test_realise_shortcuts.cpp). Always true in use.
    bool realise_shortcuts = true;

    // Tables. leaf has one cell per catalog closure plus one (the last) for opaque
    // closures; scale has one per state; add and layer are states x states.
    std::vector<Cell> leaf, scale, add, layer;
    std::vector<Candidate> candidates;

    size_t nstates() const { return states.size(); }
    const Cell& leaf_cell(uint32_t closure_id) const {
        return leaf[closure_id < catalog->size() ? closure_id : catalog->size()];
    }
    const Cell& add_cell(int a, int b) const { return add[size_t(a) * states.size() + size_t(b)]; }
    const Cell& layer_cell(int a, int b) const { return layer[size_t(a) * states.size() + size_t(b)]; }
    int state_index(std::string_view name) const;
    int option_index(std::string_view name) const;
};

// Loads, compiles and checks a rule file. Every problem is reported to `diag` as
// file:line:col; returns null if there was any error.
std::unique_ptr<RuleSet> load_rule_set(const std::string& path, SourceManager& sm, Diagnostics& diag,
                                       const Catalog& catalog = Catalog::builtin());
// The same for a file already registered in the SourceManager.
std::unique_ptr<RuleSet> compile_rule_set(uint32_t file, const SourceManager& sm, Diagnostics& diag,
                                          const Catalog& catalog = Catalog::builtin());

// rules/<name>.rules under CL_RULES_DIR (or $CLOSURE_LOD_RULES_DIR when set).
std::string rules_path_for_target(const std::string& name);

// A human-readable pattern for a state: "Diffuse(albedo, N, emission, transparency)".
std::string state_pattern(const RuleSet& rs, int state);

}  // namespace cl::rw
