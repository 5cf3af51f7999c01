// Recursive-descent parser for OSL. Binary operators use precedence climbing with a
// loop per precedence level, so a flat chain `a+b+...` costs no stack and no nesting;
// parentheses, calls, unary operators and ?: do, and kMaxNesting bounds them.
#include "frontend/parser.h"

#include <algorithm>
#include <charconv>
#include <cstdlib>
#include <set>
#include <string>

namespace cl {

namespace {

using namespace ast;

constexpr std::string_view kBuiltinTypes[] = {"int",    "float",  "color",  "point", "vector",
                                              "normal", "matrix", "string", "void"};
constexpr std::string_view kShaderKinds[] = {"shader", "surface", "volume", "displacement", "light"};

// Thrown after an error has been reported; caught where the parser can resynchronise.
struct SyntaxError {};
// Thrown when the nesting limit is hit: parsing stops altogether.
struct TooDeep {};

struct BinOp {
    std::string_view text;
    int prec;
};
// Higher binds tighter. Assignment (right-assoc) and ?: are handled above these.
constexpr BinOp kBinOps[] = {
    {"||", 1}, {"&&", 2}, {"|", 3},  {"^", 4},  {"&", 5},  {"==", 6}, {"!=", 6},
    {"<", 7},  {"<=", 7}, {">", 7},  {">=", 7}, {"<<", 8}, {">>", 8}, {"+", 9},
    {"-", 9},  {"*", 10}, {"/", 10}, {"%", 10},
};
constexpr std::string_view kAssignOps[] = {"=", "+=", "-=", "*=", "/=", "%=", "&=", "|=", "^=", "<<=", ">>="};

// Both run once per operand, so they reject most tokens on the first character
// before any string comparison.
int binary_prec(const Token& t) {
    if (t.kind != Tok::Punct || t.text.size() > 2) return -1;
    for (const BinOp& b : kBinOps)
        if (b.text[0] == t.text[0] && b.text == t.text) return b.prec;
    return -1;
}

bool is_assign_op(const Token& t) {
    if (t.kind != Tok::Punct || t.text.back() != '=') return false;
    return std::find(std::begin(kAssignOps), std::end(kAssignOps), t.text) != std::end(kAssignOps);
}

std::string describe(const Token& t) {
    switch (t.kind) {
        case Tok::End: return "end of input";
        case Tok::StringLit: return "string literal";
        case Tok::IntLit:
        case Tok::FloatLit: return "number '" + t.text + "'";
        default: return "'" + t.text + "'";
    }
}

class Parser {
public:
    // Reads toks[begin, end); toks[end] (or the list's final End) stands for the end.
    Parser(const TokenList& toks, size_t begin, size_t end, Diagnostics& diag)
        : toks_(toks), diag_(diag), pos_(begin), end_(end) {
        end_tok_.kind = Tok::End;
        end_tok_.loc = toks_[end_].loc;
        end_tok_.at_line_start = true;
    }
    void declare_struct(const std::string& name) { structs_.insert(name); }

    Unit unit() {
        Unit u;
        try {
            while (!at_end() && !diag_.saturated()) {
                try {
                    top_level(u);
                } catch (const SyntaxError&) {
                    sync_top_level();
                }
            }
        } catch (const TooDeep&) {
        }
        return u;
    }

    ExprPtr single_expression() {
        try {
            if (at_end()) {
                error_here("expected an expression");
                return nullptr;
            }
            ExprPtr e = expression();
            if (!at_end()) {
                error_here("expected end of expression");
                return nullptr;
            }
            return e;
        } catch (const SyntaxError&) {
        } catch (const TooDeep&) {
        }
        return nullptr;
    }

private:
    // ---- token access ----------------------------------------------------------
    const Token& peek(size_t k = 0) const {
        size_t i = pos_ + k;
        return i < end_ ? toks_[i] : end_tok_;
    }
    bool at_end() const { return peek().kind == Tok::End; }
    const Token& next() {
        const Token& t = peek();
        if (pos_ < end_) ++pos_;
        return t;
    }
    bool is_punct(std::string_view p, size_t k = 0) const {
        return peek(k).kind == Tok::Punct && peek(k).text == p;
    }
    bool is_ident(std::string_view w, size_t k = 0) const {
        return peek(k).kind == Tok::Ident && peek(k).text == w;
    }
    bool accept(std::string_view p) {
        if (!is_punct(p)) return false;
        next();
        return true;
    }
    [[noreturn]] void error_here(const std::string& what) {
        diag_.error(peek().loc, "{}, found {}", what, describe(peek()));
        throw SyntaxError{};
    }
    const Token& expect(std::string_view p, std::string_view context = {}) {
        if (!is_punct(p)) {
            std::string msg = "expected '" + std::string(p) + "'";
            if (!context.empty()) msg += " " + std::string(context);
            error_here(msg);
        }
        return next();
    }
    std::string expect_ident(std::string_view what) {
        if (peek().kind != Tok::Ident) error_here("expected " + std::string(what));
        return next().text;
    }

    // Guards every recursive descent into a nested construct.
    struct DepthGuard {
        Parser& p;
        explicit DepthGuard(Parser& parser) : p(parser) {
            if (++p.depth_ > kMaxNesting) {
                p.diag_.error(p.peek().loc, "nesting too deep: more than {} levels of parentheses, blocks or operators",
                              kMaxNesting);
                throw TooDeep{};
            }
        }
        ~DepthGuard() { --p.depth_; }
    };

    // Skips to just after the next ';' or to the next '}' at the current level.
    void sync_statement() {
        int depth = 0;
        while (!at_end()) {
            if (is_punct("{")) ++depth;
            if (is_punct("}")) {
                if (depth == 0) return;
                if (--depth == 0) {
                    next();
                    return;
                }
            }
            if (is_punct(";") && depth == 0) {
                next();
                return;
            }
            next();
        }
    }
    // Skips past the current top-level declaration: a balanced '}' (optionally ';') or a ';'.
    void sync_top_level() {
        int depth = 0;
        while (!at_end()) {
            const Token& t = next();
            if (t.kind != Tok::Punct) continue;
            if (t.text == "{") ++depth;
            else if (t.text == "}" && depth > 0 && --depth == 0) {
                accept(";");
                return;
            } else if (t.text == ";" && depth == 0)
                return;
        }
    }

    // ---- types -------------------------------------------------------------------
    bool is_type_start(size_t k = 0) const {
        const Token& t = peek(k);
        if (t.kind != Tok::Ident) return false;
        if (t.text == "closure") return is_ident("color", k + 1);
        return is_builtin_type_name(t.text) || structs_.count(t.text) > 0;
    }
    TypeSpec type_spec() {
        TypeSpec ts;
        ts.loc = peek().loc;
        if (is_ident("closure")) {
            next();
            if (!is_ident("color")) error_here("expected 'color' after 'closure'");
            next();
            ts.closure = true;
            ts.name = "color";
            return ts;
        }
        if (!is_type_start()) error_here("expected a type name");
        ts.name = next().text;
        return ts;
    }
    // "[N]" or "[]" after a declarator name; returns -1 when absent.
    int array_suffix() {
        if (!accept("[")) return -1;
        if (accept("]")) return 0;
        if (peek().kind != Tok::IntLit) error_here("expected a constant array length");
        int n = static_cast<int>(std::strtol(peek().text.c_str(), nullptr, 0));
        if (n <= 0) error_here("array length must be positive");
        next();
        expect("]", "after array length");
        return n;
    }

    // ---- metadata ------------------------------------------------------------------
    std::vector<Metadatum> metadata() {
        std::vector<Metadatum> md;
        if (!accept("[[")) return md;
        while (!is_punct("]]")) {
            Metadatum m;
            m.loc = peek().loc;
            TypeSpec ts = type_spec();
            m.type = ts.name;
            m.name = expect_ident("a metadata name");
            if (accept("[")) expect("]", "in metadata array type");
            expect("=", "in metadata");
            int depth = 0;
            while (!at_end()) {
                if (depth == 0 && (is_punct(",") || is_punct("]]"))) break;
                if (is_punct("{")) ++depth;
                if (is_punct("}")) --depth;
                if (!m.value.empty() && peek().kind != Tok::Punct) m.value += ' ';
                m.value += next().text;
            }
            md.push_back(std::move(m));
            if (!accept(",")) break;
        }
        expect("]]", "to close metadata");
        return md;
    }

    // ---- top level -------------------------------------------------------------------
    void top_level(Unit& u) {
        if (accept(";")) return;
        const Token& t = peek();
        if (t.kind == Tok::Ident && t.text == "struct") return struct_decl(u);
        if (t.kind == Tok::Ident &&
            std::find(std::begin(kShaderKinds), std::end(kShaderKinds), t.text) != std::end(kShaderKinds) &&
            peek(1).kind == Tok::Ident)
            return shader_decl(u);
        if (is_type_start()) return function_decl(u);
        error_here("expected a shader, function or struct declaration");
    }

    void struct_decl(Unit& u) {
        StructDecl s;
        s.loc = next().loc;
        s.name = expect_ident("a struct name");
        structs_.insert(s.name);  // visible inside its own body is harmless and lets later code use it
        expect("{", "to open the struct body");
        while (!accept("}")) {
            TypeSpec ts = type_spec();
            do {
                StructField f;
                f.loc = peek().loc;
                f.name = expect_ident("a field name");
                f.type = ts;
                int n = array_suffix();
                if (n >= 0) f.type.array_len = n;
                s.fields.push_back(std::move(f));
            } while (accept(","));
            expect(";", "after struct field");
        }
        accept(";");
        u.structs.push_back(std::move(s));
    }

    std::vector<Param> param_list(bool shader) {
        std::vector<Param> ps;
        expect("(", shader ? "to open the shader parameters" : "to open the parameter list");
        if (accept(")")) return ps;
        do {
            if (shader && is_punct(")")) break;  // tolerate a trailing comma
            Param p;
            p.loc = peek().loc;
            if (is_ident("output")) {
                next();
                p.is_output = true;
            }
            if (is_ident("const")) next();
            p.type = type_spec();
            p.name = expect_ident("a parameter name");
            int n = array_suffix();
            if (n >= 0) p.type.array_len = n;
            if (accept("=")) p.default_value = is_punct("{") ? brace_list() : assignment();
            else if (shader)
                error_here("expected '=' and a default value for shader parameter '" + p.name + "'");
            p.metadata = metadata();
            ps.push_back(std::move(p));
        } while (accept(","));
        expect(")", "to close the parameter list");
        return ps;
    }

    void shader_decl(Unit& u) {
        ShaderDecl s;
        s.loc = peek().loc;
        s.kind = next().text;
        s.name = expect_ident("a shader name");
        s.metadata = metadata();
        s.params = param_list(true);
        auto more = metadata();
        s.metadata.insert(s.metadata.end(), std::make_move_iterator(more.begin()), std::make_move_iterator(more.end()));
        if (!is_punct("{")) error_here("expected '{' to open the shader body");
        s.body = block();
        u.shaders.push_back(std::move(s));
    }

    void function_decl(Unit& u) {
        FunctionDecl f;
        f.loc = peek().loc;
        f.ret = type_spec();
        f.name = expect_ident("a function name");
        if (!is_punct("(")) {
            // A global variable: OSL has none outside shader parameters.
            error_here("expected '(' after function name '" + f.name + "' (global variables are not supported)");
        }
        f.params = param_list(false);
        f.metadata = metadata();
        if (is_ident("BUILTIN") || is_ident("BUILTIN_DERIV")) {
            next();
            f.builtin = true;
        }
        for (const Metadatum& m : f.metadata)
            if (m.name == "builtin" && m.value != "0") f.builtin = true;
        if (accept(";")) {
            u.functions.push_back(std::move(f));
            return;
        }
        if (!is_punct("{")) error_here("expected '{' or ';' after the function parameters");
        f.body = block();
        u.functions.push_back(std::move(f));
    }

    // ---- statements ------------------------------------------------------------------
    StmtPtr make_stmt(StmtKind k, SourceLoc loc) {
        auto s = std::make_unique<Stmt>();
        s->kind = k;
        s->loc = loc;
        return s;
    }

    StmtPtr block() {
        DepthGuard g(*this);
        auto b = make_stmt(StmtKind::Block, expect("{").loc);
        while (!is_punct("}")) {
            if (at_end()) error_here("expected '}' to close the block");
            if (diag_.saturated()) throw TooDeep{};
            try {
                b->body.push_back(statement());
            } catch (const SyntaxError&) {
                sync_statement();
            }
        }
        next();
        return b;
    }

    StmtPtr statement() {
        DepthGuard g(*this);
        SourceLoc loc = peek().loc;
        if (is_punct("{")) return block();
        if (accept(";")) return make_stmt(StmtKind::Empty, loc);
        if (peek().kind == Tok::Ident) {
            const std::string& w = peek().text;
            if (w == "if") return if_stmt();
            if (w == "for") return for_stmt();
            if (w == "while") return while_stmt();
            if (w == "do") return do_stmt();
            if (w == "return") {
                next();
                auto s = make_stmt(StmtKind::Return, loc);
                if (!is_punct(";")) s->expr = expression();
                expect(";", "after return");
                return s;
            }
            if (w == "break" || w == "continue") {
                next();
                expect(";", "after " + w);
                return make_stmt(w == "break" ? StmtKind::Break : StmtKind::Continue, loc);
            }
            if (w == "struct") error_here("struct declarations are only allowed at file scope");
            if (w == "const" && is_type_start(1)) next();
            if (is_type_start() && (peek(1).kind == Tok::Ident || (is_ident("closure") && peek(2).kind == Tok::Ident)))
                return var_decl();
        }
        auto s = make_stmt(StmtKind::Expr, loc);
        s->expr = expression();
        expect(";", "after expression");
        return s;
    }

    StmtPtr var_decl() {
        auto s = make_stmt(StmtKind::VarDecl, peek().loc);
        s->type = type_spec();
        do {
            VarDeclarator v;
            v.loc = peek().loc;
            v.name = expect_ident("a variable name");
            v.array_len = array_suffix();
            if (accept("=")) v.init = is_punct("{") ? brace_list() : assignment();
            s->vars.push_back(std::move(v));
        } while (accept(","));
        expect(";", "after variable declaration");
        return s;
    }

    StmtPtr if_stmt() {
        auto s = make_stmt(StmtKind::If, next().loc);
        expect("(", "after 'if'");
        s->expr = expression();
        expect(")", "after the if condition");
        s->body.push_back(statement());
        if (is_ident("else")) {
            next();
            s->body.push_back(statement());
        }
        return s;
    }

    StmtPtr for_stmt() {
        auto s = make_stmt(StmtKind::For, next().loc);
        expect("(", "after 'for'");
        SourceLoc init_loc = peek().loc;
        if (accept(";")) {
            s->body.push_back(make_stmt(StmtKind::Empty, init_loc));
        } else if (is_type_start() && peek(1).kind == Tok::Ident) {
            s->body.push_back(var_decl());
        } else {
            auto e = make_stmt(StmtKind::Expr, init_loc);
            e->expr = expression();
            expect(";", "after the for initialiser");
            s->body.push_back(std::move(e));
        }
        if (!is_punct(";")) s->expr = expression();
        expect(";", "after the for condition");
        if (!is_punct(")")) s->step = expression();
        expect(")", "to close the for header");
        s->body.push_back(statement());
        return s;
    }

    StmtPtr while_stmt() {
        auto s = make_stmt(StmtKind::While, next().loc);
        expect("(", "after 'while'");
        s->expr = expression();
        expect(")", "after the while condition");
        s->body.push_back(statement());
        return s;
    }

    StmtPtr do_stmt() {
        auto s = make_stmt(StmtKind::DoWhile, next().loc);
        s->body.push_back(statement());
        if (!is_ident("while")) error_here("expected 'while' after the do body");
        next();
        expect("(", "after 'while'");
        s->expr = expression();
        expect(")", "after the do-while condition");
        expect(";", "after do-while");
        return s;
    }

    // ---- expressions -----------------------------------------------------------------
    ExprPtr make(ExprKind k, SourceLoc loc, std::string text = {}) {
        auto e = std::make_unique<Expr>();
        e->kind = k;
        e->loc = loc;
        e->text = std::move(text);
        return e;
    }
    // Records a child and bounds the height of the tree.
    void adopt(Expr& parent, ExprPtr kid) {
        parent.depth = std::max<uint32_t>(parent.depth, kid->depth + 1);
        if (parent.depth > kMaxNesting) {
            diag_.error(parent.loc, "expression nested too deeply: more than {} levels", kMaxNesting);
            throw TooDeep{};
        }
        parent.kids.push_back(std::move(kid));
    }

    ExprPtr expression() {
        // OSL has no comma operator outside argument lists and for headers.
        return assignment();
    }

    ExprPtr assignment() {
        DepthGuard g(*this);
        ExprPtr lhs = ternary();
        if (is_assign_op(peek())) {
            const Token& op = next();
            auto e = make(ExprKind::Assign, op.loc, op.text);
            adopt(*e, std::move(lhs));
            adopt(*e, assignment());
            return e;
        }
        return lhs;
    }

    ExprPtr ternary() {
        ExprPtr cond = binary(1);
        if (!is_punct("?")) return cond;
        SourceLoc loc = next().loc;
        auto e = make(ExprKind::Ternary, loc);
        adopt(*e, std::move(cond));
        adopt(*e, assignment());
        expect(":", "in conditional expression");
        {
            DepthGuard g(*this);
            adopt(*e, ternary());
        }
        return e;
    }

    ExprPtr binary(int min_prec) {
        ExprPtr lhs = unary();
        for (;;) {
            int prec = binary_prec(peek());
            if (prec < min_prec) return lhs;
            const Token& op = next();
            ExprPtr rhs;
            {
                DepthGuard g(*this);
                rhs = binary(prec + 1);
            }
            // The chain grows to the left without nesting (see Expr::depth): only the
            // right operand, parsed one level down, adds a level.
            auto e = make(ExprKind::Binary, op.loc, op.text);
            e->depth = lhs->depth;
            adopt(*e, std::move(rhs));
            e->kids.insert(e->kids.begin(), std::move(lhs));
            lhs = std::move(e);
        }
    }

    ExprPtr unary() {
        DepthGuard g(*this);
        const Token& t = peek();
        if (t.kind == Tok::Punct) {
            if (t.text == "-" || t.text == "+" || t.text == "!" || t.text == "~") {
                next();
                auto e = make(ExprKind::Unary, t.loc, t.text);
                adopt(*e, unary());
                return e;
            }
            if (t.text == "++" || t.text == "--") {
                next();
                auto e = make(ExprKind::PreIncr, t.loc, t.text);
                adopt(*e, unary());
                return e;
            }
            // A cast: '(' type ')' followed by an operand.
            if (t.text == "(" && is_type_start(1)) {
                size_t close = is_ident("closure", 1) ? 3 : 2;
                if (is_punct(")", close)) {
                    next();
                    auto e = make(ExprKind::Cast, t.loc);
                    e->type = type_spec();
                    expect(")");
                    adopt(*e, unary());
                    return e;
                }
            }
        }
        return postfix(primary());
    }

    ExprPtr postfix(ExprPtr e) {
        for (;;) {
            if (is_punct("[")) {
                SourceLoc loc = next().loc;
                auto ix = make(ExprKind::Index, loc);
                adopt(*ix, std::move(e));
                adopt(*ix, expression());
                expect("]", "to close the index");
                e = std::move(ix);
            } else if (is_punct(".")) {
                SourceLoc loc = next().loc;
                auto f = make(ExprKind::Field, loc, expect_ident("a field name after '.'"));
                adopt(*f, std::move(e));
                e = std::move(f);
            } else if (is_punct("++") || is_punct("--")) {
                const Token& op = next();
                auto p = make(ExprKind::PostIncr, op.loc, op.text);
                adopt(*p, std::move(e));
                e = std::move(p);
            } else {
                return e;
            }
        }
    }

    void call_args(Expr& call) {
        expect("(");
        if (accept(")")) return;
        do {
            adopt(call, assignment());
        } while (accept(","));
        expect(")", "to close the argument list");
    }

    ExprPtr brace_list() {
        DepthGuard g(*this);
        auto e = make(ExprKind::BraceList, expect("{").loc);
        if (accept("}")) return e;
        do {
            if (is_punct("}")) break;
            adopt(*e, is_punct("{") ? brace_list() : assignment());
        } while (accept(","));
        expect("}", "to close the initialiser list");
        return e;
    }

    ExprPtr primary() {
        const Token& t = peek();
        switch (t.kind) {
            case Tok::IntLit: {
                next();
                auto e = make(ExprKind::IntLit, t.loc, t.text);
                e->ival = std::strtoll(t.text.c_str(), nullptr, 0);
                return e;
            }
            case Tok::FloatLit: {
                next();
                auto e = make(ExprKind::FloatLit, t.loc, t.text);
                e->fval = std::strtod(t.text.c_str(), nullptr);
                return e;
            }
            case Tok::StringLit: {
                next();
                auto e = make(ExprKind::StringLit, t.loc, t.text);
                while (peek().kind == Tok::StringLit) e->text += next().text;  // "a" "b" concatenates
                return e;
            }
            case Tok::Ident: {
                if (is_ident("closure") && is_ident("color", 1))
                    error_here("expected an expression ('closure color' is a type)");
                next();
                if (is_builtin_type_name(t.text) && t.text != "void") {
                    if (!is_punct("(")) error_here("expected '(' after type name '" + t.text + "'");
                    auto e = make(ExprKind::TypeCtor, t.loc);
                    e->type.name = t.text;
                    e->type.loc = t.loc;
                    call_args(*e);
                    return e;
                }
                if (is_punct("(")) {
                    auto e = make(ExprKind::Call, t.loc, t.text);
                    call_args(*e);
                    return e;
                }
                return make(ExprKind::Ident, t.loc, t.text);
            }
            case Tok::Punct:
                if (t.text == "(") {
                    next();
                    ExprPtr e = expression();
                    expect(")", "to close the parenthesis");
                    return e;
                }
                if (t.text == "{") return brace_list();
                break;
            case Tok::End: break;
        }
        error_here("expected an expression");
    }

    const TokenList& toks_;
    Diagnostics& diag_;
    size_t pos_ = 0;
    size_t end_ = 0;
    Token end_tok_;
    size_t depth_ = 0;
    std::set<std::string, std::less<>> structs_;
};

const TokenList& nonempty(const TokenList& toks) {
    static const TokenList end_only{Token{}};
    return toks.empty() ? end_only : toks;
}

}  // namespace

bool is_builtin_type_name(std::string_view name) {
    return std::find(std::begin(kBuiltinTypes), std::end(kBuiltinTypes), name) != std::end(kBuiltinTypes);
}

ast::Unit parse_unit(const TokenList& tokens, Diagnostics& diag) {
    const TokenList& toks = nonempty(tokens);
    Parser p(toks, 0, toks.size() - 1, diag);
    return p.unit();
}

ast::Unit parse_unit_range(const TokenList& tokens, size_t begin, size_t end, Diagnostics& diag,
                           const std::vector<std::string>& known_structs) {
    const TokenList& toks = nonempty(tokens);
    end = std::min(end, toks.size() - 1);
    Parser p(toks, std::min(begin, end), end, diag);
    for (const std::string& s : known_structs) p.declare_struct(s);
    return p.unit();
}

ast::ExprPtr parse_expression(const TokenList& tokens, Diagnostics& diag) {
    const TokenList& toks = nonempty(tokens);
    Parser p(toks, 0, toks.size() - 1, diag);
    return p.single_expression();
}

}  // namespace cl
