#pragma once
#include <cstdint>
#include <memory>
#include <string>

#include "core/source_manager.h"
#include "frontend/lexer.h"

// A process-wide cache of lexed files, for the headers that thousands of shaders in one
// run include (a pipeline loads every MaterialX shader with the same mx_funcs.h).
// Tokens carry their file id, so an entry is reused only when the file has the same
// id in the new SourceManager (the common case: each shader loaded into a fresh
// SourceManager includes the same headers in the same order) and the same text;
// otherwise the file is lexed again. Thread-safe.
namespace cl {

std::shared_ptr<const LexResult> lex_cached(const std::string& key, uint32_t file_id, const SourceManager& sm,
                                            size_t max_errors);

}  // namespace cl
