#pragma once
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "algebra/material.h"

namespace cl::emit {

// Prints terms of a Material as OSL expressions with minimal correct parentheses
// (the C/OSL precedence table; binary operators are left-associative, so a right operand
// of equal precedence is parenthesised). Shared by the OSL and tree printers.
//
// `name_of(id)` may return a name for a term (a local variable, "%12" ...); a named term
// is printed as its name, except at the top of print_definition(). Printing runs
// bottom-up over ids (children first), so deep expressions cannot overflow the stack.
class ExprPrinter {
public:
    using Namer = std::function<const std::string*(TermId)>;
    ExprPrinter(const Material& m, Namer name_of);

    // The expression for `id` (its name if it has one).
    std::string print(TermId id);
    // The expression for `id` itself, even if it has a name (for `name = <expr>`).
    std::string print_definition(TermId id);

    // Whether a keyword argument of a closure call holds its catalog default.
    static bool is_default_keyword(const Material& m, const ClosureParam& kw, TermId value);

private:
    struct Piece {
        std::string text;
        int prec = 0;
        bool done = false;
    };
    void build(TermId root);
    Piece make(TermId id);
    const Piece& piece(TermId id) const { return pieces_[id]; }
    std::string operand(TermId id, int min_prec) const;  // parenthesised if prec < min_prec
    std::string args(TermId id, size_t from = 0) const;

    const Material& m_;
    Namer name_of_;
    std::vector<Piece> pieces_;  // per term id, filled on demand
    std::vector<uint32_t> seen_;  // build()'s visited marks, by generation
    uint32_t generation_ = 0;
};

// Spellings shared by the printers.
std::string osl_float(float v);  // shortest round-trip, always a float literal ("1.0")
std::string osl_int(int v);
std::string osl_string(const std::string& s);  // quoted and escaped
std::string osl_type(Type t);                  // "float", "closure color" ...

}  // namespace cl::emit
