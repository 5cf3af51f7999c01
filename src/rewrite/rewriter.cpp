#include "rewrite/rewriter.h"

#include <fmt/format.h>

#include <algorithm>
#include <cstring>
#include <iterator>
#include <stdexcept>

#include "rewrite/template_eval.h"

namespace cl::rw {

namespace {

constexpr uint16_t kNoState = 0xffff;
constexpr uint16_t kReached = 0xfffe;  // found by the reachability walk, not yet visited

// Per-thread scratch reused across materials: after warm-up a rewrite allocates only
// what the arena itself grows by. Nothing in it survives from one rewrite to the next
// but capacity and the rule sets' constants in the memo's value files: run() resets the
// entries the previous pass set, and the memo's stamps expire by themselves.
struct Scratch {
    // Per term id: its state (kNoState outside a pass's closure terms) and the offset of
    // its field values, side by side, since every read of one reads the other.
    struct NodeForm {
        uint16_t state = kNoState;
        uint32_t fbeg = 0;
    };
    std::vector<NodeForm> forms;
    std::vector<TermId> order;     // the closure terms of the pass, in increasing id order
    std::vector<TermId> stack;
    // Field values of every state computed so far (Pass::nfields_ of them; the
    // buffer only grows). Values, not terms: a constant field is interned only if
    // the realisation or a non-constant operation needs it.
    std::vector<Val> fields;
    std::vector<TermId> consts;
    std::vector<double> option_values;
    TemplateMemo memo;
};

// A child operand of a cell: its state and the offset of its field terms.
struct Operand {
    int state = -1;
    uint32_t fbeg = 0;
};

class Pass {
public:
    Pass(Material& m, const RuleSet& rs, const RewriteOptions& opt, Scratch& s)
        : m_(m),
          rs_(rs),
          opt_(opt),
          s_(prepare(s, rs)),
          ev_(m, rs, s.consts.data(), option_values(s, rs, opt), s.memo),
          slots_(ev_.slots()) {}

    static Scratch& prepare(Scratch& s, const RuleSet& rs) {
        // Every entry is kNoTerm between passes: reset what the last pass set.
        for (uint32_t i : s.memo.consts_set()) s.consts[i] = kNoTerm;
        s.memo.consts_set().clear();
        if (s.consts.size() < rs.consts.size()) s.consts.resize(rs.consts.size(), kNoTerm);
        s.memo.begin_pass(rs.tnodes.size());
        return s;
    }

    // The option values of this pass: the rule set's own without overrides (read in
    // place), else a copy with the overrides applied.
    static const double* option_values(Scratch& s, const RuleSet& rs, const RewriteOptions& opt) {
        if (opt.overrides.empty() && rs.option_defaults.size() == rs.options.size()) return rs.option_defaults.data();
        s.option_values.resize(rs.options.size());
        for (size_t i = 0; i < rs.options.size(); ++i) s.option_values[i] = rs.options[i].value;
        for (auto& [name, value] : opt.overrides) {
            int o = rs.option_index(name);
            if (o < 0) throw std::invalid_argument(check_option_overrides(rs, opt.overrides));
            s.option_values[o] = value;
        }
        return s.option_values.data();
    }

    // Computes the state of every closure term reachable from `roots`. Only closure
    // terms are walked: the function graph below them is read by the rules as needed.
    void run(std::span<const TermId> roots) {
        n_ = m_.size();
        for (TermId id : s_.order) s_.forms[id].state = kNoState;
        if (s_.forms.size() < n_) {
            s_.forms.resize(n_);
        }
        s_.order.clear();
        s_.stack.clear();
        nfields_ = 0;
        auto reach = [&](TermId id) {
            if (s_.forms[id].state != kNoState || !m_.term(id).is_closure()) return;
            s_.forms[id].state = kReached;
            s_.stack.push_back(id);
        };
        for (TermId r : roots)
            if (r != kNoTerm && r < n_) reach(r);
        while (!s_.stack.empty()) {
            TermId id = s_.stack.back();
            s_.stack.pop_back();
            s_.order.push_back(id);
            // A closure's arguments are values; Sum, Scale and Layer hold closures.
            if (m_.term(id).op == Op::Closure) continue;
            for (TermId k : m_.kids(id)) reach(k);
        }
        // Bottom-up in id order: children always have smaller ids than their parents.
        // The closure terms of a material are few (a handful): an insertion sort beats
        // std::sort's set-up there, and the rare large material keeps std::sort.
        if (s_.order.size() <= 16) insertion_sort(s_.order.data(), s_.order.size());
        else std::sort(s_.order.begin(), s_.order.end());
        for (TermId id : s_.order) visit(id);
    }

    // Whether the pass gave `id` a normal form.
    bool has_form(TermId id) const { return id < n_ && s_.forms[id].state < kReached; }

    Operand operand(TermId id) const { return {s_.forms[id].state, s_.forms[id].fbeg}; }

    // Field i of an operand's normal form: its term if it has one, else its value.
    const Val& field(const Operand& o, size_t i) const { return s_.fields[o.fbeg + i]; }

    TermId realise(TermId id) {
        Operand o = operand(id);
        const NormalForm& nf = rs_.states[o.state];
        // The realisation's slot i is field i. The rules are done: their slots are free.
        ev_.load_slots(s_.fields.data() + o.fbeg, nf.fields.size());
        s_.memo.begin_application();
        if (const TProgram* p = rs_.realise_program(o.state)) return ev_.realise(*p);
        return ev_.eval(nf.realise_tmpl);
    }

    std::vector<std::string> approximated;
    size_t applied = 0;

private:
    static void insertion_sort(TermId* a, size_t n) {
        for (size_t i = 1; i < n; ++i) {
            const TermId x = a[i];
            size_t j = i;
            for (; j > 0 && a[j - 1] > x; --j) a[j] = a[j - 1];
            a[j] = x;
        }
    }

    void visit(TermId id) {
        // A copy: applying rules grows the arena, which may move its terms.
        const Term t = m_.term(id);
        Operand out;
        switch (t.op) {
            case Op::Closure: {
                uint32_t cid = uint32_t(t.ival);
                out = apply(rs_.leaf_cell(cid), id, nullptr, kNoTerm);
                if (cid >= rs_.catalog->size()) {
                    std::string what = m_.closure_decl(cid).name;
                    if (std::find(approximated.begin(), approximated.end(), what) == approximated.end())
                        approximated.push_back(what);
                }
                break;
            }
            case Op::Scale: {
                Operand kids[2] = {{}, operand(m_.kid(id, 1))};
                out = apply(rs_.scale[kids[1].state], id, kids, m_.kid(id, 0));
                break;
            }
            case Op::Layer: {
                Operand kids[2] = {operand(m_.kid(id, 0)), operand(m_.kid(id, 1))};
                out = apply(rs_.layer_cell(kids[0].state, kids[1].state), id, kids, kNoTerm);
                break;
            }
            case Op::Sum: {
                if (t.nkids == 0) {
                    out = {rs_.null_state, nfields_};
                    break;
                }
                // n-ary sums fold pairwise from the left through the binary table.
                Operand acc = operand(m_.kid(id, 0));
                for (uint16_t i = 1; i < t.nkids; ++i) {
                    Operand kids[2] = {acc, operand(m_.kid(id, i))};
                    acc = apply(rs_.add_cell(acc.state, kids[1].state), id, kids, kNoTerm);
                }
                out = acc;
                break;
            }
            default:
                // A closure-typed value that is not a closure term (a free closure
                // input): it contributes nothing, so it is the null form.
                out = {rs_.null_state, nfields_};
                if (std::find(approximated.begin(), approximated.end(), "free closure input") == approximated.end())
                    approximated.push_back("free closure input");
                break;
        }
        s_.forms[id] = {uint16_t(out.state), out.fbeg};
    }

    // Tries the candidates of a cell in order; the checker guarantees the last one
    // matches unconditionally.
    Operand apply(const Cell& cell, TermId node, const Operand* kids, TermId weight) {
        for (uint32_t i = 0; i < cell.count; ++i) {
            const Candidate& c = rs_.candidates[cell.begin + i];
            Operand out;
            if (try_rule(c.rule, c.swapped != 0, node, kids, weight, out)) {
                ++applied;
                if (opt_.trace) opt_.trace->push_back({c.rule, node, out.state});
                if (opt_.rule_hits && c.rule < opt_.rule_hits->size()) ++(*opt_.rule_hits)[c.rule];
                return out;
            }
        }
        // Unreachable for a checked rule set; keep going with the null form.
        return {rs_.null_state, nfields_};
    }

    bool try_rule(uint16_t rule, bool swapped, TermId node, const Operand* kids, TermId weight, Operand& out) {
        const Rule& r = rs_.rules[rule];
        s_.memo.begin_application();
        if (!bind(r, r.field_copies.empty() ? r.binds : r.other_binds, swapped, node, kids, weight)) return false;
        if (rs_.has_rule_program(rule)) {
            // The rule's program: where-bindings, guards and fields in one loop; the
            // constant fields are copied in first, as one block.
            const size_t nf = r.field_tmpls.size();
            out.fbeg = push_fields(nf);
            Val* fields = s_.fields.data() + out.fbeg;
            if (!r.const_fields.empty())
                std::memcpy(static_cast<void*>(fields), r.const_fields.data(), nf * sizeof(Val));
            const TProgram& p = rs_.rule_programs[rule];
            if (p.count && !ev_.run_rule(p, fields)) {
                nfields_ = out.fbeg;
                return false;
            }
            if (r.passthrough >= 0) {
                nfields_ = out.fbeg;
                out = kids[r.shape == Shape::Scale ? 1 : (swapped ? r.passthrough ^ 1 : r.passthrough)];
                return true;
            }
            out.state = r.result_state;
            return true;
        }
        for (auto& [slot, tmpl] : r.wheres) slots_[slot] = canonical(ev_.val(tmpl));
        for (const Guard& g : r.guards) {
            Val v = ev_.val(g.tmpl);  // a constant guard never touches the arena
            if (g.maybe ? (v.is_const && v.c.v[0] == 0) : (!v.is_const || v.c.v[0] == 0)) return false;
        }
        if (r.passthrough >= 0) {
            int k = r.shape == Shape::Scale ? 1 : (swapped ? r.passthrough ^ 1 : r.passthrough);
            out = kids[k];
            return true;
        }
        // Field templates read only the slots, so the values go straight to the end.
        size_t nf = r.field_tmpls.size();
        out.state = r.result_state;
        out.fbeg = push_fields(nf);
        for (size_t i = 0; i < nf; ++i) s_.fields[out.fbeg + i] = canonical(ev_.val(r.field_tmpls[i]));
        return true;
    }

    // Binds the pattern variables of rule r to the slots: first the planned block
    // copies of child fields (Rule::field_copies), then `binds` in order. False if a
    // repeated variable differs.
    bool bind(const Rule& r, const std::vector<Binding>& binds, bool swapped, TermId node, const Operand* kids,
              TermId weight) {
        for (const FieldCopy& c : r.field_copies) {
            const Operand& k = kids[swapped ? c.child ^ 1 : c.child];
            std::memcpy(static_cast<void*>(slots_ + c.slot), s_.fields.data() + k.fbeg + c.index,
                        c.count * sizeof(Val));
        }
        for (const Binding& b : binds) {
            // Straight into the slot, unless a repeated variable is compared with it
            // (the temporary is only built then: most bindings are not repeats).
            if (!b.equality) {
                load_binding(b, swapped, node, kids, weight, slots_[b.slot]);
                continue;
            }
            Val repeated;
            load_binding(b, swapped, node, kids, weight, repeated);
            if (!same_value(slots_[b.slot], repeated)) return false;
        }
        return true;
    }

    void load_binding(const Binding& b, bool swapped, TermId node, const Operand* kids, TermId weight, Val& v) const {
        switch (b.kind) {
            case Binding::Arg: ev_.load_term(m_.kid(node, b.index), v); break;
            case Binding::Weight: ev_.load_term(weight, v); break;
            default: {
                const Operand& k = kids[swapped ? b.child ^ 1 : b.child];
                v = s_.fields[k.fbeg + b.index];
                break;
            }
        }
    }

    // Room for n more field values at the end; returns where they start. The buffer
    // only grows (no value is initialised twice): its values are written before read.
    uint32_t push_fields(size_t n) {
        const uint32_t beg = nfields_;
        if (s_.fields.size() < beg + n) s_.fields.resize(std::max(2 * s_.fields.size(), beg + n));
        nfields_ = beg + uint32_t(n);
        return beg;
    }

    Material& m_;
    const RuleSet& rs_;
    const RewriteOptions& opt_;
    Scratch& s_;
    TemplateEval ev_;
    Val* slots_;
    size_t n_ = 0;        // the input's term count
    uint32_t nfields_ = 0;  // the field values in use in s_.fields
};

// The root's FormFields, one per (field, value) pair, as an iterator range for
// std::vector's constructor, which then allocates once and constructs each field in
// place. Random access, so that the range's length is one subtraction (only the
// operations the vector uses are defined).
class FormFieldSource {
public:
    using iterator_category = std::random_access_iterator_tag;
    using value_type = FormField;
    using difference_type = std::ptrdiff_t;
    using pointer = const FormField*;
    using reference = FormField;

    FormFieldSource(const NormalForm& nf, size_t field, const Val* value) : nf_(&nf), field_(field), value_(value) {}
    FormField operator*() const { return {nf_->field_name(field_), value_->id, value_->c}; }
    FormFieldSource& operator++() {
        ++field_;
        ++value_;
        return *this;
    }
    FormFieldSource operator++(int) {
        FormFieldSource old = *this;
        ++*this;
        return old;
    }
    FormFieldSource& operator+=(difference_type n) {
        field_ += size_t(n);
        value_ += n;
        return *this;
    }
    difference_type operator-(const FormFieldSource& o) const { return difference_type(field_) - difference_type(o.field_); }
    bool operator==(const FormFieldSource& o) const { return field_ == o.field_; }

private:
    const NormalForm* nf_;
    size_t field_;
    const Val* value_;
};

Scratch& thread_scratch() {
    thread_local Scratch s;
    return s;
}

}  // namespace

std::string check_option_overrides(const RuleSet& rs, const std::vector<std::pair<std::string, double>>& overrides) {
    for (auto& [name, value] : overrides) {
        (void)value;
        if (rs.option_index(name) >= 0) continue;
        std::string valid;
        for (const Option& o : rs.options) valid += (valid.empty() ? "" : ", ") + o.name;
        return fmt::format("target '{}' has no option '{}' (options: {})", rs.target, name, valid.empty() ? "none" : valid);
    }
    return {};
}

NormalFormValue rewrite_in_place(Material& m, const RuleSet& rs, const RewriteOptions& opt,
                                 std::vector<std::string>* approximated, size_t* applied) {
    Scratch& s = thread_scratch();
    Pass pass(m, rs, opt, s);
    TermId roots[64];
    size_t nroots = 0;
    if (m.root != kNoTerm) roots[nroots++] = m.root;
    for (const ShaderOutput& o : m.outputs)
        if (o.value != kNoTerm && m.term(o.value).is_closure() && nroots < 64) roots[nroots++] = o.value;
    pass.run(std::span<const TermId>(roots, nroots));

    NormalFormValue form;
    TermId old_root = kNoTerm;
    if (m.root != kNoTerm) {
        old_root = m.root;
        Operand o = pass.operand(old_root);
        const NormalForm& nf = rs.states[o.state];
        form.state = o.state;
        form.name = nf.name;
        // Built straight into the vector's storage from (field, value) pairs: a sized
        // vector value-initialised every field before it was filled, and emplace_back
        // re-reads both sizes per field. The values are read before the realisation,
        // whose slots they are.
        const Val* values = &pass.field(o, 0);
        form.fields = std::vector<FormField>(FormFieldSource{nf, 0, values},
                                             FormFieldSource{nf, nf.fields.size(), values + nf.fields.size()});
        m.root = pass.realise(old_root);
        for (ShaderOutput& out : m.outputs)
            if (out.value == old_root) out.value = m.root;
    }
    for (ShaderOutput& out : m.outputs) {
        // An input whose root is its own realisation (e.g. diffuse(N) for a target
        // whose form realises as diffuse(N)) leaves the root's outputs on the old
        // root: realising it again would only find the same terms again.
        if (rs.realise_shortcuts && out.value == old_root && m.root == old_root) continue;
        if (out.value != kNoTerm && pass.has_form(out.value)) out.value = pass.realise(out.value);
    }
    for (const std::string& a : pass.approximated)
        m.notes.push_back("approximated: opaque closure '" + a + "' by target '" + rs.target + "'");
    if (approximated) *approximated = std::move(pass.approximated);
    if (applied) *applied = pass.applied;
    return form;
}

void intern_fields(Material& m, NormalFormValue& form) {
    for (FormField& f : form.fields)
        if (f.term == kNoTerm) f.term = intern_constant(m, f.value);
}

RewriteResult rewrite(const Material& in, const RuleSet& rs, const RewriteOptions& opt) {
    RewriteResult r{in, {}, {}, 0};
    r.form = rewrite_in_place(r.material, rs, opt, &r.approximated, &r.rules_applied);
    intern_fields(r.material, r.form);
    return r;
}

TermId build_template(Material& m, const RuleSet& rs, uint32_t tmpl) {
    std::vector<TermId> consts(rs.consts.size(), kNoTerm);
    std::vector<double> values;
    for (const Option& o : rs.options) values.push_back(o.value);
    TemplateMemo memo;
    memo.begin_pass(rs.tnodes.size());
    TemplateEval ev(m, rs, consts.data(), values.data(), memo);
    return ev.eval(tmpl);
}

std::string format_trace(const TraceEvent& e, const Material& m, const RuleSet& rs, const Diagnostics& diag) {
    const Rule& r = rs.rules[e.rule];
    const Term& t = m.term(e.node);
    std::string what = t.op == Op::Closure ? m.closure_decl(uint32_t(t.ival)).name : op_name(t.op);
    return fmt::format("{}: rule '{}' rewrote {} #{} at {} -> {}", diag.where(r.loc), r.name, what, e.node,
                       diag.where(t.loc), e.state >= 0 ? rs.states[e.state].name : "?");
}

}  // namespace cl::rw
