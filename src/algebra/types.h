#pragma once
#include <cstdint>
#include <optional>
#include <string_view>

namespace cl {

// The value types of the closure algebra. Point, Vector, Normal and Color are all
// three floats ("triples"); they differ in meaning and in how printers spell them.
// Array is only used for the fixed-size colour arrays of a few Cycles closures.
enum class Type : uint8_t { Void, Int, Float, Color, Point, Vector, Normal, String, Matrix, Array, Closure };

constexpr bool is_triple(Type t) {
    return t == Type::Color || t == Type::Point || t == Type::Vector || t == Type::Normal;
}
constexpr bool is_numeric(Type t) { return t == Type::Int || t == Type::Float || is_triple(t); }
constexpr bool is_scalar(Type t) { return t == Type::Int || t == Type::Float; }

std::string_view type_name(Type t);  // "float", "color", "closure color", ...
std::optional<Type> type_from_name(std::string_view name);

// Shader globals (OSL names).
enum class GlobalId : uint8_t { P, N, Ng, I, u, v, dPdu, dPdv, time, dtime, dPdtime, Ps, Count };
std::string_view global_name(GlobalId g);
std::optional<GlobalId> global_from_name(std::string_view name);
Type global_type(GlobalId g);

}  // namespace cl
