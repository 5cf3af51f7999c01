// Load-time compilation of the pure parts of a rule set's templates to flat programs
// (rule_set.h, POp). Most rule applications of a material with constant parameters
// only fold arithmetic on constants; a program does that in one loop over registers
// instead of a recursive walk with a memo lookup per node.
//
// A program is built for every pure node that some evaluation can reach from outside
// the pure region: a template root, or a child of a node that is not pure. The code is
// the node's DAG in post-order, each node once; a select becomes a branch, and a node
// computed in one arm counts as not computed after it (it is computed again where it
// is used next), so every path computes what it reads. A select on a varying
// condition is left to the walk, which builds both arms and the select term.
//
// Each rule also gets one program for all its templates (compile_rule): the
// where-bindings, guards and fields in try_rule's order, ending in stores to the slots
// and fields and in guard tests, so that the sub-expressions they share are computed
// once per application and the rule runs in one loop instead of one per template.
#include <atomic>
#include <vector>

#include "rewrite/compiler.h"
#include "rewrite/register_reuse.h"
#include "rewrite/template_eval.h"
#include "rewrite/value_file.h"

namespace cl::rw::detail {

namespace {

constexpr int kMaxDepth = 64;            // deeper pure expressions keep the walk
constexpr uint32_t kMaxCode = 4096;      // instructions per program
constexpr uint32_t kMaxRegisters = 1024;

bool numeric_const(const RuleSet& rs, const TNode& t) {
    Type ct = rs.consts[size_t(t.a)].type;
    return ct == Type::Int || ct == Type::Float || is_triple(ct);
}

// Whether the evaluator can compute the node itself without building a term when its
// operands are constants (the kids are checked separately).
bool pure_op(const RuleSet& rs, const TNode& t) {
    switch (t.op) {
        case TOp::Slot: case TOp::Option: case TOp::Global: case TOp::Convert: case TOp::Select: case TOp::Same:
            return true;
        case TOp::Const: return numeric_const(rs, t);
        case TOp::Call: return t.nkids >= 1 && t.nkids <= 3;
        default: return false;
    }
}

// The fold of a float result as the fold of triple result type t: the triple folds
// follow the float ones in the same order (rule_set.h).
POp triple_fold(POp op, Type t) {
    if (!is_triple(t) || op == POp::Call || op == POp::Luminance) return op;
    return POp(uint8_t(op) - uint8_t(POp::Add) + uint8_t(POp::AddT));
}

// The specialised instruction of a call (Call if none): only float and triple results,
// since fold_call treats ints apart.
POp float_call_op(Fn fn, uint16_t nargs, Type t) {
    if (t == Type::Int) return POp::Call;
    switch (nargs) {
        case 1:
            if (fn == Fn::Neg) return POp::Neg;
            if (fn == Fn::Sqrt) return POp::Sqrt;
            if (fn == Fn::Luminance && t == Type::Float) return POp::Luminance;
            return POp::Call;
        case 2:
            switch (fn) {
                case Fn::Add: return POp::Add;
                case Fn::Sub: return POp::Sub;
                case Fn::Mul: return POp::Mul;
                case Fn::Div: return POp::Div;
                case Fn::Min: return POp::Min;
                case Fn::Max: return POp::Max;
                case Fn::Pow: return POp::Pow;
                default: return POp::Call;
            }
        case 3:
            if (fn == Fn::Clamp) return POp::Clamp;
            if (fn == Fn::Mix) return POp::Mix;
            return POp::Call;
        default: return POp::Call;
    }
}

// The instruction of a call, specialised by result type: a fold of a triple result
// then skips the test of its type per step.
POp call_op(Fn fn, uint16_t nargs, Type t) { return triple_fold(float_call_op(fn, nargs, t), t); }
static_assert(uint8_t(POp::MixT) - uint8_t(POp::AddT) == uint8_t(POp::Mix) - uint8_t(POp::Add));

bool leaf_op(TOp op) { return op == TOp::Slot || op == TOp::Const || op == TOp::Option || op == TOp::Global; }

static_assert(kMaxRegisters < (1u << kOperandIndexBits));

class ProgramBuilder {
public:
    explicit ProgramBuilder(RuleSet& rs)
        : rs_(rs), purity_(rs.tnodes.size(), 0), avail_(rs.tnodes.size(), 0), reg_(rs.tnodes.size(), kNone) {}

    void run() {
        rs_.tprogram.assign(rs_.tnodes.size(), -1);
        rs_.programs.clear();
        rs_.pselects.clear();
        rs_.pregisters = 0;
        rs_.pconsts.resize(rs_.consts.size());
        rs_.pconst_hashes.assign(rs_.consts.size(), 0);
        for (size_t i = 0; i < rs_.consts.size(); ++i) {
            Type ct = rs_.consts[i].type;
            if (ct == Type::Int || ct == Type::Float || is_triple(ct)) {
                rs_.pconsts[i].is_const = true;
                rs_.pconsts[i].c = const_fold_value(rs_.consts[i]);
                rs_.pconst_hashes[i] = constant_leaf(rs_.pconsts[i].c).hash();
            }
        }
        start_code();
        std::vector<uint32_t> roots;
        for (const Rule& r : rs_.rules) {
            for (auto& w : r.wheres) roots.push_back(w.second);
            for (const Guard& g : r.guards) roots.push_back(g.tmpl);
            for (uint32_t f : r.field_tmpls) roots.push_back(f);
        }
        for (const NormalForm& nf : rs_.states) {
            roots.push_back(nf.realise_tmpl);
            for (const Field& f : nf.fields) roots.push_back(f.default_tmpl);
        }
        // Entry points: the roots, and the children of the impure live nodes.
        std::vector<uint32_t> entries = roots, stack = roots;
        std::vector<uint8_t> seen(rs_.tnodes.size(), 0);
        while (!stack.empty()) {
            uint32_t x = stack.back();
            stack.pop_back();
            if (seen[x]) continue;
            seen[x] = 1;
            const TNode& t = rs_.tnodes[x];
            bool impure = !pure(x, 0);
            for (uint16_t i = 0; i < t.nkids; ++i) {
                uint32_t k = rs_.tkids[t.kids + i];
                if (impure) entries.push_back(k);
                stack.push_back(k);
            }
        }
        for (uint32_t x : entries)
            if (rs_.tprogram[x] < 0 && !leaf_op(rs_.tnodes[x].op) && pure(x, 0)) compile(x);
        rs_.rule_programs.assign(rs_.rules.size(), TProgram{});
        for (size_t i = 0; i < rs_.rules.size(); ++i) rs_.rule_programs[i] = compile_rule(rs_.rules[i]);
        rs_.pargs.clear();
        rs_.realise_programs.assign(rs_.states.size(), TProgram{});
        for (size_t i = 0; i < rs_.states.size(); ++i) rs_.realise_programs[i] = compile_realise(rs_.states[i]);
        relocate();
    }

private:
    static constexpr uint16_t kNone = 0xffff;

    // Rewrites every operand from (bank, index), and every dst from its register, to
    // its offset in the value file (value_file.h), and gives the rule set's programs a
    // new identity. If the file would not fit 16-bit offsets, the rule set keeps no
    // programs: the walk does it all.
    void relocate() {
        static std::atomic<uint64_t> next_id{1};
        const uint32_t slots = rs_.file_slots(), consts = rs_.file_consts();
        if (!file_fits(rs_.file_size())) {
            rs_.tprogram.assign(rs_.tnodes.size(), -1);
            rs_.programs.clear();
            start_code();
            rs_.pselects.clear();
            rs_.rule_programs.assign(rs_.rules.size(), TProgram{});
            rs_.realise_programs.assign(rs_.states.size(), TProgram{});
            rs_.pargs.clear();
            for (Rule& r : rs_.rules) r.const_fields.clear();
            return;
        }
        auto flat = [&](uint16_t x) {
            const uint32_t bank = x >> kOperandIndexBits, i = x & ((1u << kOperandIndexBits) - 1);
            return file_offset(bank == kOperandRegister ? i : bank == kOperandSlot ? slots + i : consts + i);
        };
        auto flat_arg = [&](uint32_t a) { return a & kPArgConst ? a : flat(uint16_t(a)); };
        for (PInstr& in : rs_.pcode) {
            in.dst = file_offset(in.dst);  // a register (0, unused, where there is none)
            switch (in.op) {
                case POp::Option: case POp::Global: case POp::Jump: case POp::Walk: case POp::End: break;
                case POp::Branch: in.src[0] = flat(in.src[0]); break;  // src[1]: a select
                case POp::StoreSlot: case POp::StoreField:
                    in.n = (in.src[0] >> kOperandIndexBits) == kOperandSlot;
                    in.src[0] = flat(in.src[0]);
                    in.a = file_offset(uint32_t(in.a));  // into the slots or the fields
                    break;
                case POp::Convert: case POp::Move: case POp::Guard: in.src[0] = flat(in.src[0]); break;
                case POp::Same: case POp::AddClosures: case POp::LayerClosures:
                    in.src[0] = flat(in.src[0]);
                    in.src[1] = flat(in.src[1]);
                    break;
                case POp::ScaleBegin: case POp::ScaleEnd: in.src[0] = flat(in.src[0]); break;
                case POp::Term: in.a = int32_t(flat_arg(uint32_t(in.a))); break;
                case POp::Closure: case POp::NullClosure: break;  // Closure: src is an index into pargs
                default:  // Call and the folds: n arguments
                    for (uint8_t i = 0; i < in.n; ++i) in.src[i] = flat(in.src[i]);
                    break;
            }
        }
        for (TProgram& p : rs_.programs) p.result = flat(p.result);
        for (TProgram& p : rs_.realise_programs) p.result = flat(p.result);
        for (uint32_t& a : rs_.pargs) a = flat_arg(a);
        rs_.program_id = next_id++;
        rs_.compiled.clear();  // compiled for the programs this build replaced
    }

    // Whether the node and everything below it is pure (memoised: 1 pure, 2 not).
    bool pure(uint32_t x, int depth) {
        if (purity_[x]) return purity_[x] == 1;
        const TNode& t = rs_.tnodes[x];
        bool p = depth < kMaxDepth && pure_op(rs_, t);
        for (uint16_t i = 0; p && i < t.nkids; ++i) p = pure(rs_.tkids[t.kids + i], depth + 1);
        purity_[x] = p ? 1 : 2;
        return p;
    }

    void compile(uint32_t root) {
        begin_ = uint32_t(rs_.pcode.size());
        selects_begin_ = rs_.pselects.size();
        nregs_ = 0;
        failed_ = false;
        uint16_t result = emit(root, 0);  // a register: a root is not a leaf
        restore(0);
        for (uint32_t x : assigned_) reg_[x] = kNone;
        assigned_.clear();
        if (failed_) {
            rs_.pcode.resize(begin_);
            rs_.pselects.resize(selects_begin_);
            return;
        }
        rs_.tprogram[root] = int32_t(rs_.programs.size());
        rs_.programs.push_back(seal(result, true));
    }

    // A rule's where-bindings, guards and fields as one program, in try_rule's order.
    // What one of them computed outside a select stays in its register for the next
    // ones: computing it again would find the same terms, so sharing changes only the
    // time. A field that is a numeric constant goes to r.const_fields instead of a
    // store (storing has no effect on the arena, so its order does not matter).
    // Returns an empty program, and no const_fields, if the rule does not fit.
    TProgram compile_rule(Rule& r) {
        begin_ = uint32_t(rs_.pcode.size());
        selects_begin_ = rs_.pselects.size();
        nregs_ = 0;
        failed_ = false;
        auto store = [&](POp op, int32_t a, uint16_t value) {
            PInstr in;
            in.op = op;
            in.a = a;
            in.src[0] = value;
            push(in);
        };
        for (auto& [slot, tmpl] : r.wheres) store(POp::StoreSlot, slot, emit_root(tmpl));
        for (const Guard& g : r.guards) store(POp::Guard, g.maybe ? 1 : 0, emit_root(g.tmpl));
        std::vector<Val> const_fields(r.field_tmpls.size());
        bool any_const = false;
        for (size_t i = 0; i < r.field_tmpls.size(); ++i) {
            uint16_t v = emit_root(r.field_tmpls[i]);
            if (!failed_ && (v >> kOperandIndexBits) == kOperandConst) {
                // What StoreField would store, computed once here.
                const_fields[i] = canonical(rs_.pconsts[v & ((1u << kOperandIndexBits) - 1)]);
                any_const = true;
            } else {
                store(POp::StoreField, int32_t(i), v);
            }
        }
        restore(0);
        for (uint32_t x : assigned_) reg_[x] = kNone;
        assigned_.clear();
        r.const_fields.clear();
        if (failed_ || (here() == 0 && !any_const)) {
            rs_.pcode.resize(begin_);
            rs_.pselects.resize(selects_begin_);
            return {};
        }
        if (any_const) r.const_fields = std::move(const_fields);
        return seal(0, false);
    }

    // A normal form's realisation as one program: the closures of its template and
    // their arguments, built in the walk's order (TemplateEval::compute), so that the
    // arena gets the walk's terms in the walk's order. Empty if it does not fit.
    TProgram compile_realise(const NormalForm& nf) {
        begin_ = uint32_t(rs_.pcode.size());
        selects_begin_ = rs_.pselects.size();
        const size_t pargs_begin = rs_.pargs.size();
        nregs_ = 0;
        failed_ = false;
        uint16_t result = emit_closure(nf.realise_tmpl, 0);
        restore(0);
        for (uint32_t x : assigned_) reg_[x] = kNone;
        assigned_.clear();
        if (failed_ || here() == 0) {
            rs_.pcode.resize(begin_);
            rs_.pselects.resize(selects_begin_);
            rs_.pargs.resize(pargs_begin);
            return {};
        }
        return seal(result, true);
    }

    // Emits the code building closure node x; returns its operand. The walk builds an
    // argument's term right after its value, and a weight's before the closure it
    // scales; so does this code, except that an argument whose value needs no code
    // (a slot, a constant, a register already computed) has its term made by the
    // next instruction that may build terms: moving it past instructions that build
    // none changes no order.
    uint16_t emit_closure(uint32_t x, int depth) {
        const TNode t = rs_.tnodes[x];
        if (uint16_t known; settled(x, known)) return known;
        if (too_deep(depth)) return 0;
        const uint32_t* k = rs_.tkids.data() + t.kids;
        PInstr in;
        in.type = t.type;
        in.a = t.a;
        switch (t.op) {
            case TOp::Closure: {
                if (t.nkids > TemplateEval::kMaxArgs) {
                    failed_ = true;
                    return 0;
                }
                std::vector<uint32_t> args;
                size_t pending = 0;  // args[pending..] have no term yet
                for (uint16_t i = 0; i < t.nkids; ++i) {
                    if (needs_code(k[i]))
                        for (; pending < args.size(); ++pending) args[pending] = make_term(args[pending]);
                    args.push_back(emit_arg(k[i]));
                }
                const size_t at = rs_.pargs.size();
                if (at + args.size() > 0xffffffffu) failed_ = true;
                rs_.pargs.insert(rs_.pargs.end(), args.begin(), args.end());
                in.op = POp::Closure;
                in.n = uint8_t(t.nkids);
                in.src[0] = uint16_t(at & 0xffff);
                in.src[1] = uint16_t(at >> 16);
                break;
            }
            case TOp::Scale: {
                // The weight first; a weight of 0 skips the closure's code, so what it
                // computes is not available after it (as for the arms of a select).
                PInstr begin;
                begin.op = POp::ScaleBegin;
                begin.src[0] = emit_root(k[0]);
                begin.dst = reg(x);
                const uint32_t at = here();
                push(begin);
                const size_t outer = marked_.size();
                PInstr end;
                end.op = POp::ScaleEnd;
                end.src[0] = emit_closure(k[1], depth + 1);
                end.dst = begin.dst;
                push(end);
                restore(outer);
                if (failed_) return 0;
                rs_.pcode[begin_ + at].a = int32_t(here());
                mark(x);
                return begin.dst;
            }
            case TOp::Add: case TOp::Layer:
                in.op = t.op == TOp::Add ? POp::AddClosures : POp::LayerClosures;
                in.src[0] = emit_closure(k[0], depth + 1);
                in.src[1] = emit_closure(k[1], depth + 1);
                break;
            case TOp::Null: in.op = POp::NullClosure; break;
            default: return emit_root(x);  // e.g. a select of closures: the walk builds it
        }
        return finish(x, in);
    }

    // Whether the value of argument node x needs instructions that may build terms.
    bool needs_code(uint32_t x) const {
        const TNode& t = rs_.tnodes[x];
        return !(t.op == TOp::Slot || t.op == TOp::Const || avail_[x]);
    }

    // The PArg of a closure argument: a string constant by index, else an operand.
    uint32_t emit_arg(uint32_t x) {
        const TNode& t = rs_.tnodes[x];
        if (t.op == TOp::Const && !numeric_const(rs_, t)) return kPArgConst | uint32_t(t.a);
        return emit_root(x);
    }

    // A Term instruction for argument `a`; returns the register that holds it.
    uint32_t make_term(uint32_t a) {
        PInstr in;
        in.op = POp::Term;
        in.a = int32_t(a);
        in.dst = new_register();
        if (failed_) return 0;
        push(in);
        return in.dst;
    }

    // The operand of a root of a rule's program: a pure node's code, or the walk of
    // one that is not pure (which builds closures, strings or arrays).
    uint16_t emit_root(uint32_t x) {
        const TNode& t = rs_.tnodes[x];
        if (t.op == TOp::Slot || (t.op == TOp::Const && numeric_const(rs_, t)) || pure(x, 0)) return emit(x, 0);
        if (uint16_t known; settled(x, known)) return known;
        PInstr in;
        in.op = POp::Walk;
        in.a = int32_t(x);
        return finish(x, in);
    }

    // Whether node x needs no code here: computed already (`operand` is its register)
    // or the program has failed (`operand` is 0).
    bool settled(uint32_t x, uint16_t& operand) const {
        if (!avail_[x] && !failed_) return false;
        operand = reg_[x] == kNone ? 0 : reg_[x];
        return true;
    }
    bool too_deep(int depth) {
        if (depth > kMaxDepth) failed_ = true;
        return depth > kMaxDepth;
    }
    // Emits `in` as node x's code, into x's register; returns the register.
    uint16_t finish(uint32_t x, PInstr& in) {
        in.dst = reg(x);
        push(in);
        mark(x);
        return in.dst;
    }
    // A fresh register, or a failure when they run out.
    uint16_t new_register() {
        if (nregs_ >= kMaxRegisters) {
            failed_ = true;
            return 0;
        }
        return uint16_t(nregs_++);
    }

    uint16_t reg(uint32_t x) {
        if (reg_[x] == kNone) {
            const uint16_t r = new_register();
            if (failed_) return 0;
            reg_[x] = r;
            assigned_.push_back(x);
        }
        return reg_[x];
    }

    void mark(uint32_t x) {
        avail_[x] = 1;
        marked_.push_back(x);
    }
    void restore(size_t n) {
        while (marked_.size() > n) {
            avail_[marked_.back()] = 0;
            marked_.pop_back();
        }
    }
    uint32_t here() const { return uint32_t(rs_.pcode.size()) - begin_; }
    // The program built since begin_, closed by its End (rule_set.h), which is outside
    // the count and the kMaxCode limit: a jump to the end lands on it. An empty program
    // gets one too, so that running it stops at once. Its registers are renamed so that
    // those not live at once share one (register_reuse.h); `has_result`: the evaluator
    // reads `result` after the program (a rule's program has none).
    TProgram seal(uint16_t result, bool has_result) {
        std::span<PInstr> code(rs_.pcode.data() + begin_, here());
        nregs_ = reuse_registers(code, rs_.pargs, has_result ? &result : nullptr, nregs_);
        if (nregs_ > rs_.pregisters) rs_.pregisters = nregs_;
        const TProgram p{begin_, here(), result};
        push_end();
        return p;
    }
    // The code starts with an End: where a program that was never built (TProgram{},
    // begin 0) starts, so that running one is as safe as running an empty program.
    void start_code() {
        rs_.pcode.clear();
        rs_.compiled.clear();
        push_end();
    }
    void push_end() {
        PInstr end;
        end.op = POp::End;
        rs_.pcode.push_back(end);
    }
    void push(const PInstr& in) {
        if (rs_.pcode.size() - begin_ >= kMaxCode) failed_ = true;
        else rs_.pcode.push_back(in);
    }

    // An operand for a slot or constant index, or a failure if it does not fit.
    uint16_t leaf(uint16_t bank, int32_t index) {
        if (index < 0 || index >= (1 << kOperandIndexBits)) {
            failed_ = true;
            return 0;
        }
        return operand(bank, uint32_t(index));
    }

    // Emits the code computing node x; returns its operand (slots and numeric
    // constants are read in place, everything else gets a register).
    uint16_t emit(uint32_t x, int depth) {
        const TNode t = rs_.tnodes[x];
        if (t.op == TOp::Slot) return leaf(kOperandSlot, t.a);
        if (t.op == TOp::Const) return leaf(kOperandConst, t.a);  // pure: numeric
        if (uint16_t known; settled(x, known)) return known;
        if (too_deep(depth)) return 0;
        const uint32_t* k = rs_.tkids.data() + t.kids;
        PInstr in;
        in.type = t.type;
        in.a = t.a;
        switch (t.op) {
            case TOp::Option: in.op = POp::Option; break;
            case TOp::Global: in.op = POp::Global; break;
            case TOp::Call:
                in.op = call_op(Fn(t.a), t.nkids, t.type);
                in.n = uint8_t(t.nkids);
                for (uint16_t i = 0; i < t.nkids; ++i) in.src[i] = emit(k[i], depth + 1);
                break;
            case TOp::Convert:
                in.op = POp::Convert;
                in.src[0] = emit(k[0], depth + 1);
                break;
            case TOp::Same:
                in.op = POp::Same;
                in.src[0] = emit(k[0], depth + 1);
                in.src[1] = emit(k[1], depth + 1);
                break;
            case TOp::Select: {
                // The arms are lazy, as in the walk: an arm not taken could fail to fold.
                uint16_t c = emit(k[0], depth + 1);
                uint16_t dst = reg(x);
                size_t outer = marked_.size();
                uint32_t branch = here();
                if (rs_.pselects.size() > 0xffff) {
                    failed_ = true;
                    return 0;
                }
                const uint32_t select = uint32_t(rs_.pselects.size());
                rs_.pselects.push_back({x, 0});
                PInstr br;
                br.op = POp::Branch;
                br.dst = dst;
                br.src[0] = c;
                br.src[1] = uint16_t(select);
                push(br);
                PInstr mv;
                mv.op = POp::Move;
                mv.dst = dst;
                mv.src[0] = emit(k[1], depth + 1);
                push(mv);
                uint32_t jump = here();
                PInstr jmp;
                jmp.op = POp::Jump;
                push(jmp);
                restore(outer);
                if (failed_) return 0;
                rs_.pcode[begin_ + branch].a = int32_t(here());
                mv.src[0] = emit(k[2], depth + 1);
                push(mv);
                restore(outer);
                if (failed_) return 0;
                rs_.pcode[begin_ + jump].a = int32_t(here());
                rs_.pselects[select].end = here();
                mark(x);
                return dst;
            }
            default: failed_ = true; return 0;
        }
        return finish(x, in);
    }

    RuleSet& rs_;
    std::vector<uint8_t> purity_, avail_;
    std::vector<uint16_t> reg_;
    std::vector<uint32_t> assigned_, marked_;
    uint32_t begin_ = 0, nregs_ = 0;
    size_t selects_begin_ = 0;
    bool failed_ = false;
};

}  // namespace

void compile_template_programs(RuleSet& rs) { ProgramBuilder(rs).run(); }

}  // namespace cl::rw::detail
