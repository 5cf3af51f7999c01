#include "algebra/types.h"

#include <array>

namespace cl {

namespace {
constexpr std::array<std::string_view, 11> kTypeNames = {
    "void", "int", "float", "color", "point", "vector", "normal", "string", "matrix", "array", "closure color"};
constexpr std::array<std::string_view, static_cast<size_t>(GlobalId::Count)> kGlobalNames = {
    "P", "N", "Ng", "I", "u", "v", "dPdu", "dPdv", "time", "dtime", "dPdtime", "Ps"};
}  // namespace

std::string_view type_name(Type t) { return kTypeNames[static_cast<size_t>(t)]; }

std::optional<Type> type_from_name(std::string_view name) {
    for (size_t i = 0; i < kTypeNames.size(); ++i)
        if (kTypeNames[i] == name) return static_cast<Type>(i);
    if (name == "closure") return Type::Closure;
    return std::nullopt;
}

std::string_view global_name(GlobalId g) { return kGlobalNames[static_cast<size_t>(g)]; }

std::optional<GlobalId> global_from_name(std::string_view name) {
    for (size_t i = 0; i < kGlobalNames.size(); ++i)
        if (kGlobalNames[i] == name) return static_cast<GlobalId>(i);
    return std::nullopt;
}

Type global_type(GlobalId g) {
    switch (g) {
        case GlobalId::P: case GlobalId::Ps: return Type::Point;
        case GlobalId::N: case GlobalId::Ng: return Type::Normal;
        case GlobalId::I: case GlobalId::dPdu: case GlobalId::dPdv: case GlobalId::dPdtime: return Type::Vector;
        default: return Type::Float;
    }
}

}  // namespace cl
