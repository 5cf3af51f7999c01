#pragma once
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "core/source_manager.h"
#include "frontend/ast.h"
#include "frontend/token.h"

// A process-wide cache of the parsed declarations of a shader's leading #includes.
// A pipeline loads thousands of MaterialX shaders that all start with the same
// mx_funcs.h: its 12,000 tokens parse to the same declarations every time. The key is
// the exact token sequence, locations included (so the cached AST's locations are right
// for the SourceManager at hand); a different header, macro or file-id layout misses.
namespace cl {

struct HeaderSplit {
    std::shared_ptr<const ast::Unit> unit;  // null: nothing cached, parse all tokens
    size_t end = 0;                         // index of the first token of the shader's own file
    std::vector<std::string> structs;       // the struct names the headers declare
};

// The tokens before the first one of root_file, when they came from headers and parse
// on their own without errors into declarations only (no shader); else an empty split.
HeaderSplit split_leading_headers(const TokenList& toks, uint32_t root_file, const SourceManager& sm);

}  // namespace cl
