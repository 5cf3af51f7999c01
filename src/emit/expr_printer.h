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
    // A term's expression as literal text and references to its unnamed operands, so
    // that a deep expression takes linear memory; render() writes it out iteratively.
    struct Part {
        TermId kid = kNoTerm;  // kNoTerm: `text` is literal
        int min_prec = 0;      // the operand is parenthesised if its precedence is lower
        std::string text;
    };
    struct Piece {
        std::vector<Part> parts;
        int prec = 0;
        char first = 0;  // the first character of the rendered text
        bool done = false;
    };
    void build(TermId root);
    Piece make(TermId id) const;
    std::string render(TermId id) const;
    static void put(Piece& p, std::string text);
    void put_operand(Piece& p, TermId id, int min_prec) const;  // its name, or a reference
    void put_args(Piece& p, TermId id, size_t from = 0) const;  // ", "-separated operands
    char first_of_operand(TermId id, int min_prec) const;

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
