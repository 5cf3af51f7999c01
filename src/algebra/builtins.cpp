#include "algebra/builtins.h"

#include <array>
#include <unordered_map>

namespace cl {

namespace {
constexpr std::array<BuiltinInfo, static_cast<size_t>(Fn::Count)> kBuiltins = {{
#define CL_FN_INFO(e, n, lo, hi, r, f) {Fn::e, n, lo, hi, ResultRule::r, f},
    CL_BUILTINS(CL_FN_INFO)
#undef CL_FN_INFO
}};
}  // namespace

const BuiltinInfo& builtin_info(Fn f) { return kBuiltins[static_cast<size_t>(f)]; }

std::optional<Fn> builtin_from_name(std::string_view name) {
    static const std::unordered_map<std::string_view, Fn> by_name = [] {
        std::unordered_map<std::string_view, Fn> m;
        for (const BuiltinInfo& b : kBuiltins)
            if (!b.name.starts_with("__")) m.emplace(b.name, b.fn);
        return m;
    }();
    auto it = by_name.find(name);
    if (it == by_name.end()) return std::nullopt;
    return it->second;
}

Type widest_type(std::span<const Type> args) {
    Type w = Type::Int;
    for (Type t : args) {
        if (is_triple(t)) {
            if (!is_triple(w)) w = t;
        } else if (t == Type::Float && w == Type::Int) {
            w = Type::Float;
        }
    }
    return w;
}

Type builtin_result_type(Fn f, std::span<const Type> args) {
    switch (builtin_info(f).result) {
        case ResultRule::Widest: return widest_type(args);
        case ResultRule::Float: return Type::Float;
        case ResultRule::Int: return Type::Int;
        case ResultRule::Vector: return Type::Vector;
        case ResultRule::Color: return Type::Color;
        case ResultRule::Context: return args.empty() ? Type::Float : args[0];
    }
    return Type::Float;
}

}  // namespace cl
