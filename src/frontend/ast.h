#pragma once
#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "core/source_loc.h"

// The abstract syntax tree of an OSL translation unit. The parser builds it without
// any semantics (names are not resolved, types are only spelled); the lowering in
// lower_*.cpp gives it meaning. Every node carries the SourceLoc of its first token.
namespace cl::ast {

// A type as written: "float", "color", "closure color", a struct name, "vector2"...
// array_len: -1 not an array, 0 unsized ("float a[]"), > 0 fixed size.
struct TypeSpec {
    std::string name;
    bool closure = false;
    int array_len = -1;
    SourceLoc loc;
    bool is_array() const { return array_len >= 0; }
};

// [[ type name = value, ... ]]: kept as spelled so the printers can reproduce it.
struct Metadatum {
    std::string type;
    std::string name;
    std::string value;  // literal text (strings unescaped) or a brace list spelled out
    SourceLoc loc;
};

enum class ExprKind : uint8_t {
    IntLit,     // ival
    FloatLit,   // fval
    StringLit,  // text
    Ident,      // text
    Unary,      // text: "-" "+" "!" "~"; kids[0]
    PreIncr,    // text: "++" / "--"; kids[0]
    PostIncr,   // text: "++" / "--"; kids[0]
    Binary,     // text: operator; kids[0], kids[1]
    Assign,     // text: "=" "+=" "-=" "*=" "/=" "&=" "|=" "^=" "<<=" ">>="; kids[0] lvalue
    Ternary,    // kids: cond, then, else
    Call,       // text: function, closure, struct constructor or type name; kids: args
    TypeCtor,   // type: a built-in type constructor "color(...)"; kids: args
    Cast,       // type: "(float) x"; kids[0]
    Index,      // kids[0][kids[1]]
    Field,      // kids[0].text
    BraceList,  // { a, b, ... }: a struct or array initialiser
};

struct Expr {
    ExprKind kind;
    SourceLoc loc;
    std::string text;
    int64_t ival = 0;
    double fval = 0.0;
    TypeSpec type;
    // Nesting of the subtree: its height, except that the left operand of a Binary node
    // adds no level, because binary chains (`a+b+...`, 10^5 terms) are walked
    // iteratively. The parser bounds it (kMaxNesting); the lowering's recursion is
    // bounded by it.
    uint32_t depth = 1;
    std::vector<std::unique_ptr<Expr>> kids;

    Expr() = default;
    Expr(const Expr&) = delete;
    Expr& operator=(const Expr&) = delete;
    // Frees the subtree without recursion: a flat chain of a million operators is a
    // left spine a million nodes long.
    ~Expr() {
        std::vector<std::unique_ptr<Expr>> pending;
        auto take_inner = [&](std::vector<std::unique_ptr<Expr>>& ks) {
            for (auto& k : ks)
                if (k && !k->kids.empty()) pending.push_back(std::move(k));
        };
        take_inner(kids);
        while (!pending.empty()) {
            std::unique_ptr<Expr> e = std::move(pending.back());
            pending.pop_back();
            take_inner(e->kids);  // e's remaining kids are leaves: its destructor stops there
        }
    }
};
using ExprPtr = std::unique_ptr<Expr>;

enum class StmtKind : uint8_t {
    Empty,
    Block,     // body
    Expr,      // expr
    VarDecl,   // type + vars
    If,        // cond, body[0] then, body[1] else (optional)
    For,       // init (body[0], may be Empty), cond (may be null), step (may be null), body[1]
    While,     // cond, body[0]
    DoWhile,   // body[0], cond
    Return,    // expr (may be null)
    Break,
    Continue,
};

struct VarDeclarator {
    std::string name;
    int array_len = -1;  // overrides the declaration's type array-ness when >= 0
    ExprPtr init;        // may be null
    SourceLoc loc;
};

struct Stmt {
    StmtKind kind;
    SourceLoc loc;
    ExprPtr expr;  // Expr / Return / condition of If, While, DoWhile, For
    ExprPtr step;  // For
    TypeSpec type;                    // VarDecl
    std::vector<VarDeclarator> vars;  // VarDecl
    std::vector<std::unique_ptr<Stmt>> body;
};
using StmtPtr = std::unique_ptr<Stmt>;

struct Param {
    TypeSpec type;
    std::string name;
    bool is_output = false;
    ExprPtr default_value;  // shader params always have one; function params never
    std::vector<Metadatum> metadata;
    SourceLoc loc;
};

struct FunctionDecl {
    TypeSpec ret;
    std::string name;
    std::vector<Param> params;
    std::vector<Metadatum> metadata;
    bool builtin = false;  // [[ int builtin = 1 ]] or BUILTIN: no body
    StmtPtr body;          // a Block, or null for a declaration
    SourceLoc loc;
};

struct StructField {
    TypeSpec type;
    std::string name;
    SourceLoc loc;
};

struct StructDecl {
    std::string name;
    std::vector<StructField> fields;
    SourceLoc loc;
};

struct ShaderDecl {
    std::string kind;  // shader, surface, volume, displacement
    std::string name;
    std::vector<Metadatum> metadata;
    std::vector<Param> params;
    StmtPtr body;
    SourceLoc loc;
};

// One translation unit, declarations in source order.
struct Unit {
    std::vector<StructDecl> structs;
    std::vector<FunctionDecl> functions;
    std::vector<ShaderDecl> shaders;
};

}  // namespace cl::ast
