#include "emit/expr_printer.h"

#include <fmt/format.h>

#include <algorithm>
#include <climits>
#include <cmath>

#include "core/string_literal.h"

namespace cl::emit {
namespace {

// OSL (C) precedence, higher binds tighter.
enum Prec : int {
    kTernary = 2,
    kOr,
    kAnd,
    kBitOr,
    kBitXor,
    kBitAnd,
    kEq,
    kRel,
    kShift,
    kAdd,
    kMul,
    kUnary,
    kPostfix,
    kPrimary,
};

struct BinOp {
    const char* spelling;
    int prec;
};

// The infix spelling of an operator built-in, or null.
const BinOp* binary_op(Fn fn) {
    static const BinOp kAddOp{"+", kAdd}, kSubOp{"-", kAdd}, kMulOp{"*", kMul}, kDivOp{"/", kMul},
        kModOp{"%", kMul}, kEqOp{"==", kEq}, kNeOp{"!=", kEq}, kLtOp{"<", kRel}, kLeOp{"<=", kRel},
        kGtOp{">", kRel}, kGeOp{">=", kRel}, kAndOp{"&&", kAnd}, kOrOp{"||", kOr},
        kBitAndOp{"&", kBitAnd}, kBitOrOp{"|", kBitOr}, kBitXorOp{"^", kBitXor},
        kShlOp{"<<", kShift}, kShrOp{">>", kShift};
    switch (fn) {
        case Fn::Add: return &kAddOp;
        case Fn::Sub: return &kSubOp;
        case Fn::Mul: return &kMulOp;
        case Fn::Div: return &kDivOp;
        case Fn::Mod: return &kModOp;
        case Fn::Eq: return &kEqOp;
        case Fn::Ne: return &kNeOp;
        case Fn::Lt: return &kLtOp;
        case Fn::Le: return &kLeOp;
        case Fn::Gt: return &kGtOp;
        case Fn::Ge: return &kGeOp;
        case Fn::And: return &kAndOp;
        case Fn::Or: return &kOrOp;
        case Fn::BitAnd: return &kBitAndOp;
        case Fn::BitOr: return &kBitOrOp;
        case Fn::BitXor: return &kBitXorOp;
        case Fn::Shl: return &kShlOp;
        case Fn::Shr: return &kShrOp;
        default: return nullptr;
    }
}

}  // namespace

std::string osl_float(float v) {
    // OSL has no literal for these; 1e39 overflows to +inf when read as a float.
    if (std::isinf(v)) return v > 0 ? "1e39" : "-1e39";
    if (std::isnan(v)) return "(0.0 / 0.0)";
    std::string s = fmt::format("{}", v);  // shortest text that reads back as this float
    if (s.find_first_of(".e") == std::string::npos) s += ".0";
    return s;
}

std::string osl_int(int v) {
    if (v == INT_MIN) return "(-2147483647 - 1)";  // 2147483648 is no int literal
    return fmt::format("{}", v);
}

std::string osl_string(const std::string& s) { return quote_string_literal(s); }

std::string osl_type(Type t) { return std::string(type_name(t)); }

ExprPrinter::ExprPrinter(const Material& m, Namer name_of)
    : m_(m), name_of_(std::move(name_of)), pieces_(m.size()), seen_(m.size(), 0) {}

bool ExprPrinter::is_default_keyword(const Material& m, const ClosureParam& kw, TermId value) {
    if (!m.is_const(value)) return false;
    const Term& t = m.term(value);
    if (t.type == Type::String) return kw.type == Type::String && m.const_str(value) == kw.str_default;
    if (kw.type == Type::String) return false;
    float v[3];
    if (!m.const_value(value, v)) return false;
    auto d = static_cast<float>(kw.num_default);
    int n = is_triple(t.type) ? 3 : 1;
    for (int i = 0; i < n; ++i)
        if (v[i] != d) return false;
    return true;
}

std::string ExprPrinter::print(TermId id) {
    if (const std::string* n = name_of_(id)) return *n;
    build(id);
    return render(id);
}

std::string ExprPrinter::print_definition(TermId id) {
    build(id);
    return render(id);
}

void ExprPrinter::build(TermId root) {
    if (pieces_[root].done) return;
    // Collect the unbuilt terms under root (stopping at named ones), then build them in
    // increasing id order: children always come first.
    std::vector<TermId> todo, stack{root};
    ++generation_;
    seen_[root] = generation_;
    while (!stack.empty()) {
        TermId id = stack.back();
        stack.pop_back();
        todo.push_back(id);
        for (TermId k : m_.kids(id)) {
            if (seen_[k] == generation_ || pieces_[k].done || name_of_(k)) continue;
            seen_[k] = generation_;
            stack.push_back(k);
        }
    }
    std::sort(todo.begin(), todo.end());
    for (TermId id : todo) {
        Piece p = make(id);
        if (!p.parts.empty()) {
            const Part& f = p.parts.front();
            p.first = f.kid == kNoTerm ? f.text[0] : first_of_operand(f.kid, f.min_prec);
        }
        p.done = true;
        pieces_[id] = std::move(p);
    }
}

std::string ExprPrinter::render(TermId id) const {
    std::string out;
    struct Open {
        const Piece* piece;
        size_t next;
        bool close;  // write ')' when done
    };
    std::vector<Open> stack{{&pieces_[id], 0, false}};
    while (!stack.empty()) {
        Open& top = stack.back();
        if (top.next == top.piece->parts.size()) {
            if (top.close) out += ')';
            stack.pop_back();
            continue;
        }
        const Part& part = top.piece->parts[top.next++];
        if (part.kid == kNoTerm) {
            out += part.text;
            continue;
        }
        const Piece& kid = pieces_[part.kid];
        bool paren = kid.prec < part.min_prec;
        if (paren) out += '(';
        stack.push_back({&kid, 0, paren});  // (top is not used after this)
    }
    return out;
}

void ExprPrinter::put(Piece& p, std::string text) {
    if (text.empty()) return;
    if (!p.parts.empty() && p.parts.back().kid == kNoTerm) {
        p.parts.back().text += text;
        return;
    }
    p.parts.push_back({kNoTerm, 0, std::move(text)});
}

void ExprPrinter::put_operand(Piece& p, TermId id, int min_prec) const {
    if (const std::string* n = name_of_(id)) return put(p, *n);
    p.parts.push_back({id, min_prec, {}});
}

void ExprPrinter::put_args(Piece& p, TermId id, size_t from) const {
    auto kids = m_.kids(id);
    for (size_t i = from; i < kids.size(); ++i) {
        if (i > from) put(p, ", ");
        put_operand(p, kids[i], kTernary);
    }
}

char ExprPrinter::first_of_operand(TermId id, int min_prec) const {
    if (const std::string* n = name_of_(id)) return n->empty() ? 0 : (*n)[0];
    const Piece& k = pieces_[id];
    return k.prec < min_prec ? '(' : k.first;
}

ExprPrinter::Piece ExprPrinter::make(TermId id) const {
    const Term& t = m_.term(id);
    auto kids = m_.kids(id);
    Piece p;
    p.prec = kPrimary;
    auto text = [](std::string s, int prec) {
        Piece q;
        q.prec = prec;
        put(q, std::move(s));
        return q;
    };
    switch (t.op) {
        case Op::Const: {
            if (t.type == Type::String) return text(osl_string(m_.const_str(id)), kPrimary);
            if (t.type == Type::Int) return text(osl_int(t.ival), t.ival < 0 ? kUnary : kPrimary);
            if (is_triple(t.type)) {
                std::string ty = osl_type(t.type);
                if (t.f[0] == t.f[1] && t.f[1] == t.f[2]) return text(ty + "(" + osl_float(t.f[0]) + ")", kPrimary);
                return text(fmt::format("{}({}, {}, {})", ty, osl_float(t.f[0]), osl_float(t.f[1]), osl_float(t.f[2])),
                            kPrimary);
            }
            std::string s = osl_float(t.f[0]);
            int prec = s[0] == '-' ? kUnary : kPrimary;
            return text(std::move(s), prec);
        }
        case Op::Global: return text(std::string(global_name(t.global())), kPrimary);
        case Op::Param: {
            auto i = static_cast<size_t>(t.ival);
            return text(i < m_.params.size() ? m_.params[i].name : fmt::format("param{}", i), kPrimary);
        }
        case Op::Call: break;
        case Op::Closure: {
            const ClosureDecl& d = m_.closure_decl(static_cast<uint32_t>(t.ival));
            put(p, d.name + "(");
            bool first = true;
            size_t np = std::min(d.params.size(), kids.size());
            for (size_t i = 0; i < np; ++i) {
                if (!first) put(p, ", ");
                first = false;
                put_operand(p, kids[i], kTernary);
            }
            for (size_t i = np; i < kids.size(); ++i) {
                size_t k = i - d.params.size();
                if (k < d.keywords.size() && is_default_keyword(m_, d.keywords[k], kids[i])) continue;
                std::string kw = k < d.keywords.size() ? d.keywords[k].name : fmt::format("arg{}", i);
                put(p, (first ? "" : ", ") + osl_string(kw) + ", ");
                first = false;
                put_operand(p, kids[i], kTernary);
            }
            put(p, ")");
            return p;
        }
        case Op::Scale: {
            // A constant grey weight reads better (and lowers the same) as a float.
            TermId w = kids[0];
            const Term& wt = m_.term(w);
            if (wt.op == Op::Const && is_triple(wt.type) && wt.f[0] == wt.f[1] && wt.f[1] == wt.f[2] &&
                !name_of_(w)) {
                std::string ws = osl_float(wt.f[0]);
                put(p, ws[0] == '-' ? "(" + ws + ")" : ws);
            } else {
                put_operand(p, w, kMul);
            }
            put(p, " * ");
            put_operand(p, kids[1], kMul + 1);
            p.prec = kMul;
            return p;
        }
        case Op::Sum: {
            if (kids.empty()) return text("0", kPrimary);
            for (size_t i = 0; i < kids.size(); ++i) {
                if (i) put(p, " + ");
                put_operand(p, kids[i], i == 0 ? kAdd : kAdd + 1);
            }
            p.prec = kids.size() == 1 ? pieces_[kids[0]].prec : kAdd;
            return p;
        }
        case Op::Layer:
            put(p, "layer(");
            put_args(p, id);
            put(p, ")");
            return p;
    }

    Fn fn = t.fn();
    if (const BinOp* b = binary_op(fn)) {
        put_operand(p, kids[0], b->prec);
        put(p, std::string(" ") + b->spelling + " ");
        put_operand(p, kids[1], b->prec + 1);
        p.prec = b->prec;
        return p;
    }
    switch (fn) {
        case Fn::Neg:
        case Fn::Not:
        case Fn::BitNot: {
            put(p, fn == Fn::Neg ? "-" : fn == Fn::Not ? "!" : "~");
            char c = first_of_operand(kids[0], kUnary);
            bool wrap = c == '-' || c == '+';  // never `--x`
            if (wrap) put(p, "(");
            put_operand(p, kids[0], kUnary);
            if (wrap) put(p, ")");
            p.prec = kUnary;
            return p;
        }
        case Fn::Select:
            put_operand(p, kids[0], kTernary + 1);
            put(p, " ? ");
            put_operand(p, kids[1], kTernary + 1);
            put(p, " : ");
            put_operand(p, kids[2], kTernary);
            p.prec = kTernary;
            return p;
        case Fn::MakeTriple:
        case Fn::Cast:
        case Fn::MakeMatrix:
        case Fn::MakeArray: {
            bool array = fn == Fn::MakeArray;
            put(p, array ? "{" : fn == Fn::MakeMatrix ? "matrix(" : osl_type(t.type) + "(");
            put_args(p, id);
            put(p, array ? "}" : ")");
            return p;
        }
        case Fn::Comp: {
            put_operand(p, kids[0], kPostfix);
            put(p, "[");
            const Term& i = m_.term(kids[1]);
            if (i.op == Op::Const && i.type == Type::Int) put(p, osl_int(i.ival));
            else put_operand(p, kids[1], kTernary);
            put(p, "]");
            p.prec = kPostfix;
            return p;
        }
        default:
            put(p, std::string(builtin_info(fn).name) + "(");
            put_args(p, id);
            put(p, ")");
            return p;
    }
}

}  // namespace cl::emit
