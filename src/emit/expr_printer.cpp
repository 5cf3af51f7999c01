#include "emit/expr_printer.h"

#include <fmt/format.h>

#include <algorithm>
#include <climits>
#include <cmath>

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

std::string osl_string(const std::string& s) {
    std::string out = "\"";
    for (unsigned char c : s) {
        switch (c) {
            case '"': out += "\\\""; break;
            case '\\': out += "\\\\"; break;
            case '\n': out += "\\n"; break;
            case '\t': out += "\\t"; break;
            case '\r': out += "\\r"; break;
            default:
                if (c < 0x20 || c == 0x7F)
                    out += fmt::format("\\{:03o}", c);
                else
                    out += static_cast<char>(c);
        }
    }
    return out + "\"";
}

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
    return pieces_[id].text;
}

std::string ExprPrinter::print_definition(TermId id) {
    build(id);
    return pieces_[id].text;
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
        pieces_[id] = make(id);
        pieces_[id].done = true;
    }
}

std::string ExprPrinter::operand(TermId id, int min_prec) const {
    if (const std::string* n = name_of_(id)) return *n;
    const Piece& p = pieces_[id];
    return p.prec < min_prec ? "(" + p.text + ")" : p.text;
}

std::string ExprPrinter::args(TermId id, size_t from) const {
    std::string out;
    auto kids = m_.kids(id);
    for (size_t i = from; i < kids.size(); ++i) {
        if (i > from) out += ", ";
        out += operand(kids[i], kTernary);
    }
    return out;
}

ExprPrinter::Piece ExprPrinter::make(TermId id) {
    const Term& t = m_.term(id);
    auto kids = m_.kids(id);
    switch (t.op) {
        case Op::Const: {
            if (t.type == Type::String) return {osl_string(m_.const_str(id)), kPrimary};
            if (t.type == Type::Int) return {osl_int(t.ival), t.ival < 0 ? kUnary : kPrimary};
            if (is_triple(t.type)) {
                std::string ty = osl_type(t.type);
                if (t.f[0] == t.f[1] && t.f[1] == t.f[2])
                    return {ty + "(" + osl_float(t.f[0]) + ")", kPrimary};
                return {fmt::format("{}({}, {}, {})", ty, osl_float(t.f[0]), osl_float(t.f[1]),
                                    osl_float(t.f[2])),
                        kPrimary};
            }
            std::string s = osl_float(t.f[0]);
            return {s, s[0] == '-' ? kUnary : kPrimary};
        }
        case Op::Global: return {std::string(global_name(t.global())), kPrimary};
        case Op::Param: {
            auto i = static_cast<size_t>(t.ival);
            return {i < m_.params.size() ? m_.params[i].name : fmt::format("param{}", i), kPrimary};
        }
        case Op::Call: break;
        case Op::Closure: {
            const ClosureDecl& d = m_.closure_decl(static_cast<uint32_t>(t.ival));
            std::string out = d.name + "(";
            size_t np = std::min(d.params.size(), kids.size());
            for (size_t i = 0; i < np; ++i) out += (i ? ", " : "") + operand(kids[i], kTernary);
            for (size_t i = np; i < kids.size(); ++i) {
                size_t k = i - d.params.size();
                if (k < d.keywords.size() && is_default_keyword(m_, d.keywords[k], kids[i])) continue;
                std::string kw = k < d.keywords.size() ? d.keywords[k].name : fmt::format("arg{}", i);
                out += (out.back() == '(' ? "" : ", ") + osl_string(kw) + ", " + operand(kids[i], kTernary);
            }
            return {out + ")", kPrimary};
        }
        case Op::Scale: {
            // A constant grey weight reads better (and lowers the same) as a float.
            TermId w = kids[0];
            std::string ws;
            const Term& wt = m_.term(w);
            if (wt.op == Op::Const && is_triple(wt.type) && wt.f[0] == wt.f[1] && wt.f[1] == wt.f[2] &&
                !name_of_(w)) {
                ws = osl_float(wt.f[0]);
                if (ws[0] == '-') ws = "(" + ws + ")";
            } else {
                ws = operand(w, kMul);
            }
            return {ws + " * " + operand(kids[1], kMul + 1), kMul};
        }
        case Op::Sum: {
            if (kids.empty()) return {"0", kPrimary};
            std::string out;
            for (size_t i = 0; i < kids.size(); ++i)
                out += (i ? " + " : "") + operand(kids[i], i == 0 ? kAdd : kAdd + 1);
            return {out, kids.size() == 1 ? pieces_[kids[0]].prec : kAdd};
        }
        case Op::Layer: return {"layer(" + args(id) + ")", kPrimary};
    }

    Fn fn = t.fn();
    if (const BinOp* b = binary_op(fn))
        return {operand(kids[0], b->prec) + " " + b->spelling + " " + operand(kids[1], b->prec + 1),
                b->prec};
    switch (fn) {
        case Fn::Neg:
        case Fn::Not:
        case Fn::BitNot: {
            const char* op = fn == Fn::Neg ? "-" : fn == Fn::Not ? "!" : "~";
            std::string x = operand(kids[0], kUnary);
            if (x[0] == '-' || x[0] == '+') x = "(" + x + ")";  // never `--x`
            return {op + x, kUnary};
        }
        case Fn::Select:
            return {operand(kids[0], kTernary + 1) + " ? " + operand(kids[1], kTernary + 1) + " : " +
                        operand(kids[2], kTernary),
                    kTernary};
        case Fn::MakeTriple:
        case Fn::Cast: return {osl_type(t.type) + "(" + args(id) + ")", kPrimary};
        case Fn::MakeMatrix: return {"matrix(" + args(id) + ")", kPrimary};
        case Fn::MakeArray: {
            std::string s(1, '{');  // (not "{" + ...: g++ 12 warns falsely on that)
            s += args(id);
            s += '}';
            return {s, kPrimary};
        }
        case Fn::Comp: {
            std::string x = operand(kids[0], kPostfix);
            const Term& i = m_.term(kids[1]);
            std::string idx = i.op == Op::Const && i.type == Type::Int ? osl_int(i.ival)
                                                                       : operand(kids[1], kTernary);
            return {x + "[" + idx + "]", kPostfix};
        }
        default: return {std::string(builtin_info(fn).name) + "(" + args(id) + ")", kPrimary};
    }
}

}  // namespace cl::emit
