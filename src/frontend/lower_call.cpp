// Calls: struct and type constructors, user functions (inlined, with overloads and
// output parameters), operator overloads of structs, and the built-in function table.
#include <algorithm>

#include "frontend/lowerer.h"

namespace cl::lower {

void Lowerer::report_once(SourceLoc loc, std::string msg) {
    if (reported_.emplace(loc.file, loc.line, loc.col, msg).second) diag.error(loc, "{}", msg);
}

void Lowerer::note(std::string msg) {
    if (std::find(m.notes.begin(), m.notes.end(), msg) == m.notes.end()) m.notes.push_back(std::move(msg));
}

namespace {
bool is_lvalue(const ast::Expr& e) {
    using K = ast::ExprKind;
    if (e.kind == K::Ident) return true;
    if (e.kind == K::Field || e.kind == K::Index) return is_lvalue(*e.kids[0]);
    return false;
}
}  // namespace

Value Lowerer::construct(const LType& t, std::vector<Value>& args, SourceLoc loc, const ast::Expr* ctor) {
    (void)ctor;
    for (const Value& a : args)
        if (a.poison) throw LowerError{};
    if (t.is_struct()) {
        const StructInfo& s = prog.structs[t.struct_id];
        if (args.size() != s.field_types.size())
            fail(loc, "constructor of struct '{}' takes {} arguments (one per field), got {}", s.name,
                 s.field_types.size(), args.size());
        Value v;
        v.type = t;
        for (size_t i = 0; i < args.size(); ++i)
            v.elems.push_back(coerce(args[i], s.field_types[i], loc, fmt::format("field '{}' of '{}'", s.field_names[i], s.name)));
        return v;
    }
    if (t.is_matrix()) {
        if (args.size() == 1) return coerce(args[0], t, loc, "matrix()");
        if (args.size() == 16) {
            std::vector<TermId> e;
            for (Value& a : args) e.push_back(m.convert(numeric_term(a, loc, "matrix()"), Type::Float, loc));
            return matrix_from_term_list(e);
        }
        fail(loc, "matrix() takes 1 or 16 numbers here (space-name forms are not supported), got {} arguments",
             args.size());
    }
    if (t.is_term() && is_triple(t.base)) {
        std::string space;
        size_t first = 0;
        if (!args.empty() && args[0].type.is_term() && args[0].type.base == Type::String) {
            if (!m.is_const(args[0].term)) fail(loc, "the space name of {}() must be a constant string", type_str(t));
            space = m.const_str(args[0].term);
            first = 1;
        }
        size_t n = args.size() - first;
        TermId v;
        if (n == 1) {
            v = coerce(args[first], t, loc, fmt::format("{}()", type_str(t))).term;
        } else if (n == 3) {
            TermId c[3];
            for (int i = 0; i < 3; ++i)
                c[i] = coerce(args[first + i], scalar_type(Type::Float), loc, fmt::format("{}()", type_str(t))).term;
            v = m.call(Fn::MakeTriple, t.base, {c[0], c[1], c[2]}, loc);
        } else {
            fail(loc, "{}() takes 1 or 3 components{}, got {} arguments", type_str(t),
                 first ? " after the space name" : "", args.size());
        }
        if (!space.empty()) {
            TermId sp = args[0].term;
            if (t.base == Type::Color) {
                if (space != "rgb" && space != "RGB")
                    v = m.call(Fn::Transformc, Type::Color, {sp, m.const_string("rgb", loc), v}, loc);
            } else if (space != "common" && space != "world") {
                v = m.call(Fn::Transform, t.base, {sp, m.const_string("common", loc), v}, loc);
            }
        }
        return Value::of(t, v);
    }
    if (t.is_term() && is_scalar(t.base)) {
        if (args.size() != 1) fail(loc, "{}() takes 1 argument, got {}", type_str(t), args.size());
        if (t.base == Type::Int && args[0].type.is_term() && args[0].type.base == Type::Float)
            return Value::of(t, m.call(Fn::Cast, Type::Int, {args[0].term}, loc));
        return coerce(args[0], t, loc, fmt::format("{}()", type_str(t)));
    }
    fail(loc, "cannot construct a {}", type_str(t));
}

Value Lowerer::call_user(const std::string& name, SourceLoc loc, const std::vector<const ast::FunctionDecl*>& cands,
                         std::vector<Value>& args, const std::vector<ast::ExprPtr>* arg_exprs, bool* matched) {
    // Overload resolution: the candidate with the cheapest implicit conversions.
    const ast::FunctionDecl* best = nullptr;
    int best_cost = 1 << 30;
    for (const ast::FunctionDecl* f : cands) {
        if (!f->body || f->params.size() != args.size()) continue;
        int cost = 0;
        for (size_t i = 0; i < args.size() && cost >= 0; ++i) {
            LType pt = resolve_type(f->params[i].type);
            int c = conversion_cost(args[i], pt);
            // Output parameters are references: only the triple kinds may differ.
            if (f->params[i].is_output && c != 0 &&
                !(args[i].type.is_term() && pt.is_term() && is_triple(args[i].type.base) && is_triple(pt.base)))
                c = -1;
            cost = c < 0 ? -1 : cost + c;
        }
        if (cost >= 0 && cost < best_cost) {
            best = f;
            best_cost = cost;
        }
    }
    *matched = best != nullptr;
    if (!best) return {};
    if (std::find(call_stack_.begin(), call_stack_.end(), best) != call_stack_.end())
        fail(loc, "recursive call to '{}': functions are inlined, so recursion is not supported", name);
    if (call_stack_.size() >= kMaxInlineDepth)
        fail(loc, "function calls nested more than {} deep (at '{}')", kMaxInlineDepth, name);

    Frame f;
    f.fn = best;
    f.ret_type = resolve_type(best->ret);
    f.ret = f.ret_type.base == Type::Void && f.ret_type.struct_id < 0 ? Value{} : zero_value(f.ret_type, loc);
    f.scopes.emplace_back();
    for (size_t i = 0; i < args.size(); ++i) {
        const ast::Param& p = best->params[i];
        if (p.is_output && (!arg_exprs || !is_lvalue(*(*arg_exprs)[i])))
            fail(arg_exprs ? (*arg_exprs)[i]->loc : loc, "argument {} of '{}' is an output parameter: it needs a variable",
                 i + 1, name);
        f.scopes[0][p.name] = coerce(args[i], resolve_type(p.type), loc, fmt::format("argument {} of '{}'", i + 1, name));
    }
    Flow saved_flow = flow_;
    int saved_loops = loop_depth_;
    flow_ = Flow{};
    loop_depth_ = 0;
    frames_.push_back(std::move(f));
    call_stack_.push_back(best);
    auto unwind = [&] {
        call_stack_.pop_back();
        flow_ = saved_flow;
        loop_depth_ = saved_loops;
    };
    try {
        block_from(best->body->body, 0);
    } catch (const LowerError&) {
        frames_.pop_back();
        unwind();
        diag.note(loc, "in the call to '{}' here", name);
        throw;
    }
    Frame done = std::move(frames_.back());
    frames_.pop_back();
    unwind();
    settle_frame(done);
    for (size_t i = 0; i < args.size(); ++i)
        if (best->params[i].is_output) assign(*(*arg_exprs)[i], done.scopes[0][best->params[i].name], loc);
    if (done.ret.type.base == Type::Void && done.ret.type.struct_id < 0) done.ret.type = LType{};
    return done.ret;
}

Value Lowerer::operator_overload(std::string_view fname, std::vector<Value>& args, SourceLoc loc, std::string_view op) {
    std::string name(fname);
    auto it = prog.functions.find(name);
    bool matched = false;
    Value r;
    if (it != prog.functions.end()) r = call_user(name, loc, it->second, args, nullptr, &matched);
    if (!matched) {
        std::string types;
        for (const Value& a : args) types += (types.empty() ? "" : ", ") + type_str(a.type);
        fail(loc, "operator '{}' is not defined for ({}): no {} overload matches", op, types, name);
    }
    return r;
}

Value Lowerer::call(const ast::Expr& e, const LType* hint) {
    const std::string& name = e.text;
    // isconnected(param) looks at the binding, not at the value.
    if (name == "isconnected") {
        if (e.kids.size() != 1 || e.kids[0]->kind != ast::ExprKind::Ident)
            fail(e.loc, "isconnected() takes one shader parameter name");
        auto b = bindings_.find(e.kids[0]->text);
        return Value::of(scalar_type(Type::Int), m.const_int(b != bindings_.end() && b->second.connected, e.loc));
    }
    std::vector<Value> args;
    args.reserve(e.kids.size());
    for (const auto& k : e.kids) {
        args.push_back(expr(*k));
        if (args.back().poison) throw LowerError{};
    }
    // arraylength(a): arrays are unrolled, so their length is a constant.
    if (name == "arraylength" && prog.functions.find(name) == prog.functions.end()) {
        if (args.size() != 1 || !args[0].type.is_array())
            fail(e.loc, "arraylength() takes one array argument{}",
                 args.size() == 1 ? ", got a " + type_str(args[0].type) : "");
        return Value::of(scalar_type(Type::Int), m.const_int(static_cast<int>(args[0].elems.size()), e.loc));
    }
    if (auto s = prog.struct_ids.find(name); s != prog.struct_ids.end())
        return construct(LType{Type::Void, s->second, -1}, args, e.loc, &e);

    auto uf = prog.functions.find(name);
    bool has_user_body = false;
    if (uf != prog.functions.end()) {
        for (const ast::FunctionDecl* f : uf->second) has_user_body |= f->body != nullptr;
        if (has_user_body) {
            bool matched = false;
            Value r = call_user(name, e.loc, uf->second, args, &e.kids, &matched);
            if (matched) return r;
        }
    }
    Value out;
    if (try_closure_call(e, args, out)) return out;
    if (name == "select") {
        // select(a, b, cond): cond ? b : a (OSL's argument order).
        if (args.size() != 3) fail(e.loc, "'select' takes 3 arguments, got {}", args.size());
        TermId a = numeric_term(args[0], e.kids[0]->loc, "argument 1 of select()");
        TermId b = numeric_term(args[1], e.kids[1]->loc, "argument 2 of select()");
        TermId r = m.apply(Fn::Select, {truth(args[2], e.kids[2]->loc), b, a}, e.loc);
        return Value::of(scalar_type(m.term(r).type), r);
    }
    if (builtin_from_name(name)) return call_builtin(e, args, hint);
    if (has_user_body) {
        std::string types;
        for (const Value& a : args) types += (types.empty() ? "" : ", ") + type_str(a.type);
        std::string cands;
        for (const ast::FunctionDecl* f : uf->second) {
            std::string ps;
            for (const ast::Param& p : f->params)
                ps += (ps.empty() ? "" : ", ") + std::string(p.is_output ? "output " : "") + type_str(resolve_type(p.type));
            cands += fmt::format("{}{}({})", cands.empty() ? "" : "; ", name, ps);
        }
        fail(e.loc, "no overload of '{}' takes ({}); candidates: {}", name, types, cands);
    }
    fail(e.loc, "unknown function or closure '{}'", name);
}

Value Lowerer::call_builtin(const ast::Expr& e, std::vector<Value>& args, const LType* hint) {
    const std::string& name = e.text;
    Fn fn = *builtin_from_name(name);
    const BuiltinInfo& info = builtin_info(fn);
    SourceLoc loc = e.loc;

    if (fn == Fn::Mix && args.size() == 3 && (args[0].type.is_closure() || args[1].type.is_closure())) {
        // The closure overload of stdosl.h: mix(a, b, t) = (1-t)*a + t*b.
        Value a = coerce(args[0], scalar_type(Type::Closure), e.kids[0]->loc, "argument 1 of mix()");
        Value b = coerce(args[1], scalar_type(Type::Closure), e.kids[1]->loc, "argument 2 of mix()");
        TermId t = numeric_term(args[2], e.kids[2]->loc, "the weight of mix()");
        if (!is_triple(m.term(t).type)) t = m.convert(t, Type::Float, loc);
        else t = m.convert(t, Type::Color, loc);
        return Value::of(scalar_type(Type::Closure), m.mix(a.term, b.term, t, loc));
    }
    if (args.size() < info.min_args || args.size() > info.max_args) {
        if (info.min_args == info.max_args)
            fail(loc, "'{}' takes {} argument{}, got {}", name, info.min_args, info.min_args == 1 ? "" : "s", args.size());
        fail(loc, "'{}' takes {} to {} arguments, got {}", name, info.min_args, info.max_args, args.size());
    }
    std::vector<TermId> terms;
    for (size_t i = 0; i < args.size(); ++i) {
        const Value& a = args[i];
        if (a.type.is_matrix()) {
            terms.push_back(matrix_term(a, loc));
            continue;
        }
        if (a.type.is_closure())
            fail(e.kids[i]->loc, "a closure cannot be passed to the built-in function '{}' (argument {})", name, i + 1);
        if (!a.type.is_term())
            fail(e.kids[i]->loc, "argument {} of '{}' is a {}; built-in functions take numbers and strings", i + 1, name,
                 type_str(a.type));
        terms.push_back(a.term);
    }
    Type want = hint && hint->is_term() && is_numeric(hint->base) && hint->base != Type::Int ? hint->base : Type::Void;
    switch (fn) {
        case Fn::GetAttribute: {
            // getattribute([object,] name, [index,] dest): the destination gets a value
            // term (last child 1), the call returns the status term (last child 0).
            const ast::Expr& dest = *e.kids.back();
            if (!is_lvalue(dest)) fail(dest.loc, "the last argument of getattribute() must be a variable");
            std::vector<TermId> q(terms.begin(), terms.end() - 1);
            std::vector<TermId> qv = q;
            qv.push_back(m.const_int(1, loc));
            q.push_back(m.const_int(0, loc));
            Value cur = args.back();
            if (cur.type.is_term() && cur.type.base != Type::String && is_numeric(cur.type.base))
                assign(dest, Value::of(cur.type, m.call(Fn::GetAttribute, cur.type.base, qv, loc)), loc);
            else if (cur.type.is_term() && cur.type.base == Type::String)
                assign(dest, Value::of(cur.type, m.call(Fn::GetAttribute, Type::String, qv, loc)), loc);
            else
                fail(dest.loc, "getattribute() into a {} is not supported", type_str(cur.type));
            return Value::of(scalar_type(Type::Int), m.call(Fn::GetAttribute, Type::Int, q, loc));
        }
        case Fn::Transform: {
            Type t = m.term(terms.back()).type;
            if (!is_triple(t)) fail(e.kids.back()->loc, "transform() needs a point, vector or normal as last argument");
            return Value::of(scalar_type(t), m.call(fn, t, terms, loc));
        }
        case Fn::Texture:
        case Fn::Texture3d:
        case Fn::Environment: {
            Type t = want == Type::Void ? Type::Color : (want == Type::Float ? Type::Float : Type::Color);
            return Value::of(scalar_type(t), m.call(fn, t, terms, loc));
        }
        case Fn::Noise:
        case Fn::Snoise:
        case Fn::Pnoise:
        case Fn::Psnoise:
        case Fn::Cellnoise:
        case Fn::Hashnoise: {
            Type t = want == Type::Void ? Type::Float : (is_triple(want) ? (want == Type::Color ? Type::Color : Type::Vector) : Type::Float);
            return Value::of(scalar_type(t), m.call(fn, t, terms, loc));
        }
        default: break;
    }
    if (info.result == ResultRule::Context) {
        Type t = want == Type::Void ? m.term(terms.back()).type : want;
        return Value::of(scalar_type(t), m.call(fn, t, terms, loc));
    }
    for (size_t i = 0; i < terms.size(); ++i)
        if (m.term(terms[i]).type == Type::String && fn != Fn::Raytype && fn != Fn::Transformc)
            fail(e.kids[i]->loc, "argument {} of '{}' must be a number, got a string", i + 1, name);
    TermId r = m.apply(fn, terms, loc);
    return Value::of(scalar_type(m.term(r).type), r);
}

}  // namespace cl::lower
