// Statements and control flow. A branch on a constant runs one side. A branch on a
// varying condition runs both sides from the same state and merges the results. After
// a statement that may have returned (or broken out of a loop) under a varying
// condition, the rest of the block runs as if not stopped and is merged back with the
// stopped state under that condition: this gives early return and break their exact
// meaning without any control flow in the term DAG.
#include "frontend/lowerer.h"

namespace cl::lower {

namespace {
struct LoopSpec {
    const ast::Stmt* stmt;
    const ast::Expr* cond;
    const ast::Expr* step;
    const ast::Stmt* body;
    bool test_first;
};
}  // namespace

void Lowerer::declare(const std::string& name, Value v, SourceLoc loc) {
    Scope& s = frames_.back().scopes.back();
    auto [it, fresh] = s.try_emplace(name, std::move(v));
    if (!fresh) {
        if (it->second.poison) return;
        fail(loc, "'{}' is already declared in this scope", name);
    }
}

void Lowerer::restore(State s) {
    frames_.back() = std::move(s.frame);
    globals_ = std::move(s.globals);
    flow_ = s.flow;
}

TermId Lowerer::stop_condition(SourceLoc loc) {
    TermId stop = flag_false();
    for (TermId f : {flow_.returned, flow_.broken, flow_.continued})
        if (f != kNoTerm) stop = m.apply(Fn::Or, {stop, f}, loc);
    return stop;
}

void Lowerer::merge_into(TermId cond, const State& a, const State& b, SourceLoc loc) {
    auto merge_scope = [&](const Scope& sa, const Scope& sb) {
        Scope r = sb;
        for (const auto& [k, va] : sa) {
            auto it = r.find(k);
            if (it == r.end()) r.emplace(k, va);
            else if (it->second.type == va.type || it->second.poison || va.poison)
                it->second = merge(cond, va, it->second, loc);
        }
        return r;
    };
    State r;
    r.frame.fn = a.frame.fn;
    r.frame.ret_type = a.frame.ret_type;
    size_t n = std::max(a.frame.scopes.size(), b.frame.scopes.size());
    for (size_t i = 0; i < n; ++i) {
        if (i >= a.frame.scopes.size()) r.frame.scopes.push_back(b.frame.scopes[i]);
        else if (i >= b.frame.scopes.size()) r.frame.scopes.push_back(a.frame.scopes[i]);
        else r.frame.scopes.push_back(merge_scope(a.frame.scopes[i], b.frame.scopes[i]));
    }
    r.frame.ret = merge(cond, a.frame.ret, b.frame.ret, loc);
    r.globals = merge_scope(a.globals, b.globals);
    auto flag = [&](TermId fa, TermId fb) -> TermId {
        if (fa == kNoTerm && fb == kNoTerm) return kNoTerm;
        if (fa == kNoTerm) fa = flag_false();
        if (fb == kNoTerm) fb = flag_false();
        return m.call(Fn::Select, Type::Int, {cond, fa, fb}, loc);
    };
    r.flow.returned = flag(a.flow.returned, b.flow.returned);
    r.flow.broken = flag(a.flow.broken, b.flow.broken);
    r.flow.continued = flag(a.flow.continued, b.flow.continued);
    restore(std::move(r));
}

void Lowerer::block_from(const std::vector<ast::StmtPtr>& body, size_t begin) {
    for (size_t i = begin; i < body.size(); ++i) {
        try {
            stmt(*body[i]);
        } catch (const LowerError&) {
            // Reported. The shader body goes on to find more errors; an inlined body
            // unwinds to its call site, which adds a note.
            if (diag.saturated() || frames_.size() > 1) throw;
            continue;
        }
        TermId stop = stop_condition(body[i]->loc);
        int k;
        if (const_int_of(stop, k)) {
            if (k) return;
            continue;
        }
        State stopped = snapshot();
        flow_ = Flow{};
        block_from(body, i + 1);
        State ran = snapshot();
        merge_into(stop, stopped, ran, body[i]->loc);
        return;
    }
}

static void run_loop(Lowerer& L, const LoopSpec& spec, int trips, bool first) {
    Material& m = L.m;
    for (;;) {
        if (!first && spec.step) L.expr(*spec.step);
        if ((!first || spec.test_first) && spec.cond) {
            TermId c = L.truth(L.expr(*spec.cond), spec.cond->loc);
            int k;
            if (!L.const_int_of(c, k))
                L.fail(spec.cond->loc,
                       "loop condition is not constant: only loops with constant bounds can be unrolled");
            if (!k) return;
        }
        first = false;
        if (++trips > kMaxLoopTrips)
            L.fail(spec.stmt->loc, "loop runs more than {} iterations: only short bounded loops are unrolled",
                   kMaxLoopTrips);
        L.stmt(*spec.body);
        L.flow_.continued = kNoTerm;
        TermId stop = L.flag_false();
        for (TermId f : {L.flow_.returned, L.flow_.broken})
            if (f != kNoTerm) stop = m.apply(Fn::Or, {stop, f}, spec.stmt->loc);
        int k;
        if (L.const_int_of(stop, k)) {
            if (k) return;
            continue;
        }
        Lowerer::State stopped = L.snapshot();
        L.flow_ = Lowerer::Flow{};
        run_loop(L, spec, trips, false);
        Lowerer::State ran = L.snapshot();
        L.merge_into(stop, stopped, ran, spec.stmt->loc);
        return;
    }
}

void Lowerer::stmt(const ast::Stmt& s) {
    using K = ast::StmtKind;
    switch (s.kind) {
        case K::Empty: return;
        case K::Block: {
            frames_.back().scopes.emplace_back();
            try {
                block_from(s.body, 0);
            } catch (...) {
                frames_.back().scopes.pop_back();
                throw;
            }
            frames_.back().scopes.pop_back();
            return;
        }
        case K::Expr:
            if (!add_closure_statement(*s.expr)) expr(*s.expr);
            return;
        case K::VarDecl: {
            LType t = resolve_type(s.type);
            for (const ast::VarDeclarator& v : s.vars) {
                LType vt = t;
                if (v.array_len >= 0) vt.array_len = v.array_len;
                try {
                    Value val;
                    if (v.init) val = init_value(*v.init, vt, v.loc);
                    else if (vt.is_array() && vt.array_len == 0)
                        fail(v.loc, "array '{}' needs a length or an initialiser", v.name);
                    else val = zero_value(vt, v.loc);
                    declare(v.name, std::move(val), v.loc);
                } catch (const LowerError&) {
                    frames_.back().scopes.back().try_emplace(v.name, Value::poisoned());
                    throw;
                }
            }
            return;
        }
        case K::If: {
            TermId c = truth(expr(*s.expr), s.expr->loc);
            int k;
            if (const_int_of(c, k)) {
                if (k) stmt(*s.body[0]);
                else if (s.body.size() > 1) stmt(*s.body[1]);
                return;
            }
            State before = snapshot();
            stmt(*s.body[0]);
            State then_state = snapshot();
            restore(std::move(before));
            if (s.body.size() > 1) stmt(*s.body[1]);
            State else_state = snapshot();
            merge_into(c, then_state, else_state, s.loc);
            return;
        }
        case K::For:
        case K::While:
        case K::DoWhile: {
            frames_.back().scopes.emplace_back();
            ++loop_depth_;
            try {
                LoopSpec spec{&s, s.expr.get(), s.step.get(), s.body.back().get(), s.kind != K::DoWhile};
                if (s.kind == K::For) stmt(*s.body[0]);
                run_loop(*this, spec, 0, true);
            } catch (...) {
                --loop_depth_;
                frames_.back().scopes.pop_back();
                throw;
            }
            --loop_depth_;
            frames_.back().scopes.pop_back();
            flow_.broken = kNoTerm;
            return;
        }
        case K::Return: {
            Frame& f = frames_.back();
            if (s.expr) {
                if (!f.fn) fail(s.loc, "a shader body cannot return a value");
                if (f.ret_type.base == Type::Void && !f.ret_type.is_struct())
                    fail(s.expr->loc, "void function '{}' cannot return a value", f.fn->name);
                // (a call inside the expression may grow frames_ and move f: copy first)
                LType ret_type = f.ret_type;
                Value ret = init_value(*s.expr, ret_type, s.expr->loc);
                frames_.back().ret = std::move(ret);
            } else if (f.fn && !(f.ret_type.base == Type::Void && f.ret_type.struct_id < 0)) {
                fail(s.loc, "function '{}' must return a {}", f.fn->name, type_str(f.ret_type));
            }
            flow_.returned = flag_true();
            return;
        }
        case K::Break:
        case K::Continue:
            if (loop_depth_ == 0) fail(s.loc, "'{}' outside a loop", s.kind == K::Break ? "break" : "continue");
            (s.kind == K::Break ? flow_.broken : flow_.continued) = flag_true();
            return;
    }
}

}  // namespace cl::lower
