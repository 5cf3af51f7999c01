#pragma once
#include <map>
#include <set>
#include <tuple>
#include <memory>
#include <string>
#include <unordered_map>
#include <vector>

#include "algebra/material.h"
#include "core/diagnostics.h"
#include "core/source_manager.h"
#include "frontend/ast.h"
#include "frontend/lower_value.h"
#include "frontend/token.h"

// The lowering of an OSL AST into a Material: a symbolic execution of the shader body.
// Variables hold terms; a branch on a constant picks its side; a branch on a varying
// condition runs both sides and merges every variable they change (Fn::Select for
// values, condition-weighted sums for closures); loops with constant bounds unroll;
// user functions inline. The implementation is split by concept:
//   lower_types.cpp    type names, conversions, zero values, merging
//   lower_expr.cpp     expressions and operators
//   lower_stmt.cpp     statements, control flow, loops, inlined function bodies
//   lower_call.cpp     calls: built-ins, constructors, user functions, overloads
//   lower_closure.cpp  closure calls against the catalog, opaque closures
//   lower_shader.cpp   the shader interface: parameters, globals, outputs
namespace cl::lower {

// Thrown after a lowering error has been reported: unwinds to the statement level.
struct LowerError {};

struct StructInfo {
    std::string name;
    std::vector<std::string> field_names;
    std::vector<LType> field_types;
    SourceLoc loc;
    int field_index(std::string_view n) const {
        for (size_t i = 0; i < field_names.size(); ++i)
            if (field_names[i] == n) return static_cast<int>(i);
        return -1;
    }
};

// The declarations visible to a shader: its own file (and includes) plus the prelude.
struct Program {
    std::vector<StructInfo> structs;
    std::unordered_map<std::string, int> struct_ids;
    std::unordered_map<std::string, std::vector<const ast::FunctionDecl*>> functions;
    // Closures declared in the source with [[ int builtin = 1 ]]: name -> closure id.
    std::unordered_map<std::string, uint32_t> declared_closures;
    // Keeps the ASTs alive; the prelude's is shared between the loads of a process.
    std::vector<std::shared_ptr<const ast::Unit>> units;
};

// How a parameter is bound (see FrontendOptions::bind_params and shader groups).
struct ParamBinding {
    // Connected upstream value (a shader group connection); used instead of the default.
    bool connected = false;
    Value value;
    // An override's expression text, lowered in the shader's parameter scope.
    std::string override_expr;
};

class Lowerer {
public:
    Lowerer(Material& m, SourceManager& sm, Diagnostics& diag, Program& prog);

    // Lowers one shader into the material (params, outputs, root). Returns false when
    // errors were reported. `bindings` maps parameter names to overrides/connections.
    bool lower_shader(const ast::ShaderDecl& shader, bool bind_params,
                      const std::map<std::string, ParamBinding>& bindings);
    // Lowers a bare expression (the -e form) in a scope holding only the globals.
    bool lower_expression(const ast::Expr& e);
    // The final values of the shader's output parameters (after lower_shader).
    const std::map<std::string, Value>& output_values() const { return outputs_; }
    // Closure constructor calls evaluated so far (LoadStats::closure_calls).
    size_t closure_calls() const { return closure_calls_; }

    // ---- shared by the lower_*.cpp files ------------------------------------------
    Material& m;
    SourceManager& sm;
    Diagnostics& diag;
    Program& prog;

    // Reports an error (once per location and message: an inlined function body is
    // lowered at every call) and unwinds to the nearest recovery point.
    template <class... A>
    [[noreturn]] void fail(SourceLoc loc, fmt::format_string<A...> f, A&&... a) {
        report_once(loc, fmt::format(f, std::forward<A>(a)...));
        throw LowerError{};
    }
    void report_once(SourceLoc loc, std::string msg);
    void note(std::string msg);  // a Material note, once

    // types (lower_types.cpp)
    LType resolve_type(const ast::TypeSpec& ts);
    std::string type_str(const LType& t) const;
    Value zero_value(const LType& t, SourceLoc loc);
    // Converts v to type `to` or reports "cannot convert ... (what)".
    Value coerce(const Value& v, const LType& to, SourceLoc loc, std::string_view what);
    bool can_coerce(const LType& from, const LType& to) const;
    // Cost of an implicit conversion for overload resolution; -1 when impossible.
    int conversion_cost(const Value& v, const LType& to) const;
    Value merge(TermId cond, const Value& a_if_true, const Value& b_if_false, SourceLoc loc);
    // The term of a numeric value, or an error naming `what`.
    TermId numeric_term(const Value& v, SourceLoc loc, std::string_view what);
    // A matrix value as one Fn::MakeMatrix term.
    TermId matrix_term(const Value& v, SourceLoc loc);
    Value matrix_from_term_list(const std::vector<TermId>& entries);
    // Folds to a constant int when possible: condition or index.
    bool const_int_of(TermId t, int& out) const;
    TermId truth(const Value& v, SourceLoc loc);  // v != 0 as an Int term

    // expressions (lower_expr.cpp)
    Value expr(const ast::Expr& e, const LType* hint = nullptr);
    Value binary_op(std::string_view op, const Value& a, const Value& b, SourceLoc loc);
    // closure sums (lower_sum.cpp)
    // A Binary node and the chain down its left operand, lowered with a loop.
    Value binary_chain(const ast::Expr& e);
    // m.sum with a clear error beyond the arena's limit on summands.
    TermId sum_closures(std::vector<TermId>& closures, SourceLoc loc);
    // `x += closure;` as a statement: appends to x's pending addends. False when e is
    // not of that form (nothing is evaluated then).
    bool add_closure_statement(const ast::Expr& e);
    // The variable or struct field an Ident/Field chain names, or null.
    Value* stored_value(const ast::Expr& e);
    // Sums pending addends (Value::addends) into the value, its elements, or every
    // variable of the current frame and the globals.
    void settle(Value& v);
    void settle_all();
    Value unary_op(std::string_view op, const Value& a, SourceLoc loc);
    void assign(const ast::Expr& lhs, const Value& v, SourceLoc loc);
    Value* lookup(const std::string& name);
    Value init_value(const ast::Expr& init, const LType& t, SourceLoc loc);

    // statements (lower_stmt.cpp)
    void stmt(const ast::Stmt& s);
    void block_from(const std::vector<ast::StmtPtr>& body, size_t begin);
    void declare(const std::string& name, Value v, SourceLoc loc);

    // calls (lower_call.cpp, lower_closure.cpp)
    Value call(const ast::Expr& e, const LType* hint);
    // Inlines the best-matching overload; *matched = false when none fits. arg_exprs
    // (may be null for operators) are the lvalues that output parameters write back to.
    Value call_user(const std::string& name, SourceLoc loc, const std::vector<const ast::FunctionDecl*>& cands,
                    std::vector<Value>& args, const std::vector<ast::ExprPtr>* arg_exprs, bool* matched);
    Value call_builtin(const ast::Expr& e, std::vector<Value>& args, const LType* hint);
    Value construct(const LType& t, std::vector<Value>& args, SourceLoc loc, const ast::Expr* ctor);
    // a[i] with a varying i (lower_expr.cpp): a select chain over the elements.
    Value varying_element(const Value& array, TermId index, const ast::Expr& e);
    // Returns true and sets out when `name` is a closure (catalog, declared, renderer).
    bool try_closure_call(const ast::Expr& e, std::vector<Value>& args, Value& out);
    bool emits_nothing(const ClosureDecl& decl, const std::vector<TermId>& args) const;
    Value operator_overload(std::string_view fname, std::vector<Value>& args, SourceLoc loc, std::string_view op);

    // ---- execution state ----------------------------------------------------------
    using Scope = std::unordered_map<std::string, Value>;
    struct Frame {
        std::vector<Scope> scopes;
        const ast::FunctionDecl* fn = nullptr;  // null for the shader body
        LType ret_type;
        Value ret;
    };
    // Control-flow flags: Int terms (constant 0 or 1 when known, else varying).
    struct Flow {
        TermId returned = kNoTerm, broken = kNoTerm, continued = kNoTerm;
    };
    struct State {
        Frame frame;
        Scope globals;
        Flow flow;
    };
    void settle_frame(Frame& f);
    State snapshot() {
        settle_all();
        return State{frames_.back(), globals_, flow_};
    }
    void restore(State s);
    void merge_into(TermId cond, const State& a_if_true, const State& b_if_false, SourceLoc loc);
    TermId flag_false() { return m.const_int(0); }
    TermId flag_true() { return m.const_int(1); }
    TermId stop_condition(SourceLoc loc);  // returned || broken || continued

    std::vector<Frame> frames_;
    Scope globals_;
    Flow flow_;
    std::vector<const ast::FunctionDecl*> call_stack_;
    int loop_depth_ = 0;
    std::map<std::string, Value> outputs_;
    // Closure-typed shader inputs, which are free: the parameter names.
    std::map<std::string, ParamBinding> bindings_;
    const ast::ShaderDecl* shader_ = nullptr;
    std::unordered_map<uint32_t, TokenList> lower_to_tokens_;  // by catalog id
    std::unordered_map<std::string, uint32_t> closure_ids_;     // declared/renderer closures
    std::set<std::tuple<uint32_t, uint32_t, uint32_t, std::string>> reported_;
    size_t closure_calls_ = 0;
};

// Largest number of iterations a loop may unroll to.
constexpr int kMaxLoopTrips = 65536;
// Largest depth of inlined function calls.
constexpr size_t kMaxInlineDepth = 128;

}  // namespace cl::lower
