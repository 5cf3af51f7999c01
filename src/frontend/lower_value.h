#pragma once
#include <string>
#include <vector>

#include "algebra/term.h"
#include "algebra/types.h"

// Front-end values: what a variable holds while a shader is being lowered. The term
// arena only knows scalars, triples, strings and closures; structs, arrays and matrices
// exist only here, as aggregates of terms, and disappear into their fields.
namespace cl::lower {

// A front-end type. struct_id >= 0 names a struct; array_len >= 0 makes it an array
// of the element type (0: size not known yet, "float a[] = {...}").
struct LType {
    Type base = Type::Void;
    int struct_id = -1;
    int array_len = -1;

    bool is_array() const { return array_len >= 0; }
    bool is_struct() const { return struct_id >= 0 && !is_array(); }
    bool is_closure() const { return base == Type::Closure && !is_array() && struct_id < 0; }
    bool is_matrix() const { return base == Type::Matrix && !is_array(); }
    // A value held by one term: int, float, triples, string, closure.
    bool is_term() const { return !is_array() && struct_id < 0 && base != Type::Matrix && base != Type::Void; }
    LType element() const {
        LType e = *this;
        e.array_len = -1;
        return e;
    }
    friend bool operator==(const LType&, const LType&) = default;
};

inline LType scalar_type(Type t) { return LType{t, -1, -1}; }

// A value: one term (is_term types), or elements (struct fields in declaration order,
// array elements, or the 16 float entries of a matrix, row-major).
struct Value {
    LType type;
    TermId term = kNoTerm;
    std::vector<Value> elems;
    // Set on the result of an expression that already reported an error, so that one
    // mistake does not cascade into a page of follow-up errors.
    bool poison = false;
    // A stored closure variable only: closures added by `x += c;` statements and not
    // yet summed into term (Lowerer::settle does, before the variable is read), so
    // that 10^4 such statements cost one n-ary sum instead of 10^4 growing ones.
    std::vector<TermId> addends;
    SourceLoc addends_loc;

    static Value of(LType t, TermId id) {
        Value v;
        v.type = t;
        v.term = id;
        return v;
    }
    static Value poisoned() {
        Value v;
        v.poison = true;
        return v;
    }
    bool same_as(const Value& o) const {
        if (term != o.term || elems.size() != o.elems.size() || poison != o.poison || addends != o.addends)
            return false;
        for (size_t i = 0; i < elems.size(); ++i)
            if (!elems[i].same_as(o.elems[i])) return false;
        return true;
    }
};

}  // namespace cl::lower
