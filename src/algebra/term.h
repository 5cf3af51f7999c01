#pragma once
#include <cstdint>
#include <limits>

#include "algebra/builtins.h"
#include "algebra/types.h"
#include "core/source_loc.h"

namespace cl {

using TermId = uint32_t;
constexpr TermId kNoTerm = std::numeric_limits<TermId>::max();

// Term operators. The function graph uses Const, Global, Param and Call; closures
// use Closure, Scale, Sum and Layer. Everything lives in one arena (see Material).
enum class Op : uint8_t {
    Const,    // ival: int value or string id; f[0..2]: float or triple value
    Global,   // ival: GlobalId
    Param,    // ival: index into Material::params (a free, uniform shader parameter)
    Call,     // ival: Fn; children: arguments
    Closure,  // ival: closure id (catalog id, or Material opaque id); children: all args
    Scale,    // children: weight (color), closure
    Sum,      // children: closures, n-ary; zero children is the null closure
    Layer,    // children: top, base
};

const char* op_name(Op op);

// One node of the DAG. Identity (for hash-consing) is op, type, ival, f and the
// children; loc is the location of the first construction and not part of identity.
struct Term {
    Op op;
    Type type;
    uint16_t nkids;
    uint32_t kids_begin;  // index into the arena's child array
    int32_t ival;
    float f[3];
    SourceLoc loc;

    Fn fn() const { return static_cast<Fn>(ival); }
    GlobalId global() const { return static_cast<GlobalId>(ival); }
    bool is_closure() const { return type == Type::Closure; }
};

}  // namespace cl
