// The shader interface: globals, parameters (bound to their defaults, overridden,
// connected in a group, or left as Param terms), closure inputs (free opaque closures),
// the body, and the outputs and root closure of the material.
#include "frontend/lexer.h"
#include "frontend/lowerer.h"
#include "frontend/parser.h"
#include "frontend/prelude.h"

namespace cl::lower {

namespace {

void add_globals(Lowerer& L) {
    Material& m = L.m;
    for (int g = 0; g < static_cast<int>(GlobalId::Count); ++g) {
        GlobalId id = static_cast<GlobalId>(g);
        L.globals_[std::string(global_name(id))] = Value::of(scalar_type(global_type(id)), m.global(id));
    }
    L.globals_["Ci"] = Value::of(scalar_type(Type::Closure), m.null_closure());
    size_t n = 0;
    const PreludeConstant* k = stdosl_constants(&n);
    for (size_t i = 0; i < n; ++i)
        L.globals_[std::string(k[i].name)] =
            Value::of(scalar_type(Type::Float), m.const_float(static_cast<float>(k[i].value)));
}

Type interface_type(const LType& t) {
    if (t.is_array()) return Type::Array;
    if (t.struct_id >= 0) return Type::Void;
    return t.base;
}

}  // namespace

bool Lowerer::lower_expression(const ast::Expr& e) {
    size_t errors_before = diag.error_count();
    m.kind = "expr";
    if (m.name.empty()) m.name = "expr";
    add_globals(*this);
    frames_.push_back(Frame{});
    frames_.back().scopes.emplace_back();
    try {
        LType ct = scalar_type(Type::Closure);
        Value v = coerce(expr(e, &ct), ct, e.loc, "the closure expression");
        m.root = v.term;
        m.outputs.push_back({"Ci", v.term});
    } catch (const LowerError&) {
    }
    frames_.clear();
    return diag.error_count() == errors_before;
}

bool Lowerer::lower_shader(const ast::ShaderDecl& shader, bool bind_params,
                           const std::map<std::string, ParamBinding>& bindings) {
    size_t errors_before = diag.error_count();
    shader_ = &shader;
    bindings_ = bindings;
    m.name = shader.name;
    m.kind = shader.kind;
    add_globals(*this);
    frames_.push_back(Frame{});
    frames_.back().scopes.emplace_back();

    for (const ast::Param& p : shader.params) {
        ShaderParam sp;
        sp.name = p.name;
        sp.is_output = p.is_output;
        sp.loc = p.loc;
        for (const ast::Metadatum& md : p.metadata) sp.metadata.emplace_back(md.name, md.value);
        uint32_t index = static_cast<uint32_t>(m.params.size());
        try {
            LType t = resolve_type(p.type);
            sp.type = interface_type(t);
            Value def = init_value(*p.default_value, t, p.default_value->loc);
            if (def.type.is_term()) sp.default_value = def.term;
            Value v = def;
            auto b = bindings.find(p.name);
            if (b != bindings.end() && b->second.connected && !p.is_output) {
                v = coerce(b->second.value, t, p.loc, fmt::format("the connection to parameter '{}'", p.name));
            } else if (b != bindings.end() && !b->second.override_expr.empty()) {
                uint32_t fid = sm.add(fmt::format("<value of {}>", p.name), b->second.override_expr);
                TokenList toks = lex(fid, sm, diag);
                ast::ExprPtr oe = parse_expression(toks, diag);
                if (!oe) throw LowerError{};
                v = init_value(*oe, t, oe->loc);
            } else if (t.is_closure() && !p.is_output) {
                ClosureDecl d;
                d.name = p.name;
                d.section = "input";
                d.flags = kOpaque;
                d.doc = "closure-typed shader input, left free";
                uint32_t id = m.add_opaque_closure(std::move(d));
                v = Value::of(t, m.closure(id, {}, p.loc));
                note(fmt::format("closure input '{}' left free", p.name));
            } else if (!bind_params && !p.is_output && t.is_term()) {
                v = Value::of(t, m.param(index, p.loc));
            }
            m.params.push_back(std::move(sp));
            declare(p.name, std::move(v), p.loc);
        } catch (const LowerError&) {
            m.params.push_back(std::move(sp));
            frames_.back().scopes.back().try_emplace(p.name, Value::poisoned());
            if (diag.saturated()) break;
        }
    }

    if (!diag.saturated()) {
        frames_.back().scopes.emplace_back();  // the body's own scope
        try {
            block_from(shader.body->body, 0);
        } catch (const LowerError&) {
        }
        frames_.back().scopes.pop_back();
    }

    // Outputs: every output parameter, then Ci when the shader sets it.
    try {
        settle_all();
    } catch (const LowerError&) {
    }
    TermId first_closure = kNoTerm;
    const Scope& params = frames_.back().scopes.front();
    for (const ast::Param& p : shader.params) {
        if (!p.is_output) continue;
        auto it = params.find(p.name);
        if (it == params.end() || it->second.poison) continue;
        outputs_[p.name] = it->second;
        if (!it->second.type.is_term()) continue;
        m.outputs.push_back({p.name, it->second.term});
        if (it->second.type.is_closure() && first_closure == kNoTerm) first_closure = it->second.term;
    }
    const Value& ci = globals_["Ci"];
    if (!ci.poison && (!m.is_null_closure(ci.term) || first_closure == kNoTerm)) m.outputs.push_back({"Ci", ci.term});
    m.root = first_closure != kNoTerm ? first_closure : (ci.poison ? m.null_closure() : ci.term);
    frames_.clear();
    return diag.error_count() == errors_before;
}

}  // namespace cl::lower
