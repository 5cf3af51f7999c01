#pragma once
// The rule compiler's working state, shared by its parts: declarations
// (compile_decls.cpp), expressions to typed templates (compile_expr.cpp, with calls in
// compile_call.cpp), patterns and replacements (compile_pattern.cpp) and the BURS
// tables (rule_tables.cpp). The entry points are in rule_compiler.h.
#include <initializer_list>
#include <optional>
#include <string>
#include <string_view>
#include <unordered_map>
#include <utility>
#include <vector>

#include "rewrite/rule_ast.h"
#include "rewrite/rule_set.h"

namespace cl::rw::detail {

constexpr uint32_t kBad = 0xffffffffu;
constexpr int kMaxInline = 32;  // user-function inlining depth: catches recursion

// A compiled expression: its template node and its type.
struct TVal {
    uint32_t node = kBad;
    Type type = Type::Void;
    bool ok() const { return node != kBad; }
};

// A name bound in a rule or normal form: a pattern variable, a where-binding or a
// field. A whole-state variable stands for a child normal form as a whole.
struct Var {
    std::string name;
    SourceLoc loc;
    uint16_t slot = 0;
    Type type = Type::Void;
    int uses = 0;
    int whole_child = -1;
    bool is_field = false;
};

struct Env {
    std::vector<Var>* vars = nullptr;
    const std::vector<std::pair<std::string, TVal>>* params = nullptr;  // inside a func
    int depth = 0;
};

// The type a field declaration or type constructor names ("color", "float", ...).
std::optional<Type> field_type(std::string_view s);
inline std::string tname(Type t) { return std::string(type_name(t)); }

class Compiler {
public:
    Compiler(RuleSet& rs, Diagnostics& diag) : rs_(rs), diag_(diag), cat_(*rs.catalog) {}

    // ---- declarations (compile_decls.cpp) ----------------------------------------
    void declare_funcs(const ast::File& f);
    void options(const ast::File& f);
    void normals(const ast::File& f);

    // ---- rules (compile_pattern.cpp) ---------------------------------------------
    void rule(const ast::RuleDecl& rd);

    // A closed expression: no variables (compile_expr.cpp).
    TVal closed(const ast::Expr& e);

    bool function_used(const std::string& name) const { return used_funcs_.count(name) != 0; }

private:
    // ---- template construction (compile_expr.cpp) --------------------------------
    uint32_t node(TOp op, Type t, int32_t a, std::initializer_list<uint32_t> kids);
    uint32_t node_span(TOp op, Type t, int32_t a, const std::vector<uint32_t>& kids);
    uint32_t constant(ConstValue c);
    uint32_t const_float(float v);
    uint32_t zero_of(Type t);
    // Converts a value to type `to`, as OSL would for an argument: scalars widen to
    // triples, ints to floats, triple kinds convert, integral constants become ints.
    TVal coerce(TVal v, Type to, SourceLoc loc, const std::string& what);
    // Widens both operands of a binary operator to their widest type, which it returns.
    Type widen_operands(TVal& a, TVal& b);

    // ---- expressions (compile_expr.cpp, compile_call.cpp) ------------------------
    TVal expr(const ast::Expr& e, Env& env);
    TVal name(const ast::Expr& e, Env& env);
    TVal binary(const ast::Expr& e, Env& env);
    TVal call(const ast::Expr& e, Env& env);
    // A catalog closure call: positional params (trailing defaults may be omitted),
    // keywords by name; every argument is filled in, as closure terms require.
    TVal closure_call(const ast::Expr& e, const ClosureDecl& d, Env& env);

    // ---- patterns and replacements (compile_pattern.cpp) -------------------------
    // Binds variable `n` to a source; a repeated name becomes an equality test.
    bool bind(const ast::Expr& n, Binding b, Type t, Rule& r, std::vector<Var>& vars);
    bool child_pattern(const ast::Expr& e, int child, Rule& r, std::vector<Var>& vars);
    bool pattern(const ast::Expr& e, Rule& r, std::vector<Var>& vars);
    void replacement(const ast::Expr& e, Rule& r, Env& env);
    // The field of `nf` that argument `a` of a Form(...) pattern or replacement gives.
    struct FieldArg {
        enum Status { Ok, UnknownName, TooMany } status = Ok;
        size_t index = 0;
    };
    FieldArg field_arg(const NormalForm& nf, const ast::Arg& a, size_t& pos);

    RuleSet& rs_;
    Diagnostics& diag_;
    const Catalog& cat_;
    std::vector<const ast::NormalDecl*> decls_;
    std::unordered_map<std::string, const ast::FuncDecl*> funcs_;
    std::unordered_map<std::string, bool> used_funcs_;
};

// Fills the tables of a compiled set: each cell lists, in file order, the rules whose
// pattern covers it (rule_tables.cpp).
void build_tables(RuleSet& rs);

// Folds constant sub-templates, merges equal template nodes and sets every live node's
// memo class (template_optimise.cpp). The rewrite's results do not change.
void optimise_templates(RuleSet& rs);
// Plans each rule's bindings as block copies of child fields (binding_plan.cpp). The
// rewrite's results do not change.
void plan_bindings(RuleSet& rs);
// Compiles the pure parts of the templates to flat programs (template_program.cpp);
// part of optimise_templates. The rewrite's results do not change.
void compile_template_programs(RuleSet& rs);

}  // namespace cl::rw::detail
