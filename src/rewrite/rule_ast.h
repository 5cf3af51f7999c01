#pragma once
// The syntax tree of a rule file (see rules/diffuse.rules for the language). Patterns,
// replacements, guards, field defaults and realisations are all parsed as expressions;
// the compiler gives them their meaning by position.
#include <memory>
#include <string>
#include <vector>

#include "core/source_loc.h"

namespace cl::rw::ast {

struct Expr;
using ExprPtr = std::unique_ptr<Expr>;

enum class ExprKind : uint8_t {
    Number,    // num
    String,    // text
    Name,      // text; "_" is the wildcard
    Call,      // text(args)
    Unary,     // text a        ("-", "!")
    Binary,    // a text b      ("+", "*", "==", "&&", ...)
    Ternary,   // a ? b : c
};

// A call argument: positional (name empty) or `name = value`.
struct Arg {
    std::string name;
    SourceLoc name_loc;
    ExprPtr value;
};

struct Expr {
    ExprKind kind = ExprKind::Number;
    SourceLoc loc;
    double num = 0;
    std::string text;
    std::vector<Arg> args;
    ExprPtr a, b, c;
};

struct OptionDecl {
    std::string name;
    SourceLoc loc;
    double value = 0;
};

struct FuncDecl {
    std::string name;
    SourceLoc loc;
    std::vector<std::string> params;
    std::vector<SourceLoc> param_locs;
    ExprPtr body;
};

struct FieldDecl {
    std::string name;
    SourceLoc loc;
    std::string type;
    SourceLoc type_loc;
    ExprPtr default_value;  // may be null: then zero of the type (N for normals)
};

struct NormalDecl {
    std::string name;
    SourceLoc loc;
    std::vector<FieldDecl> fields;
    ExprPtr realisation;  // closure expression over the fields
};

struct Clause {
    enum Kind : uint8_t { If, Maybe, Where } kind = If;
    SourceLoc loc;
    std::string name;  // Where only
    SourceLoc name_loc;
    ExprPtr expr;
};

struct RuleDecl {
    std::string name;
    SourceLoc loc;
    ExprPtr pattern;
    ExprPtr replacement;
    std::vector<Clause> clauses;
};

struct File {
    std::string target;
    SourceLoc target_loc;
    std::vector<OptionDecl> options;
    std::vector<FuncDecl> funcs;
    std::vector<NormalDecl> normals;
    std::vector<RuleDecl> rules;
};

}  // namespace cl::rw::ast
