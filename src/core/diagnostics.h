#pragma once
#include <fmt/format.h>

#include <cstdio>
#include <string>
#include <vector>

#include "core/source_loc.h"
#include "core/source_manager.h"

namespace cl {

enum class Severity { Note, Warning, Error };

struct Diagnostic {
    Severity severity;
    SourceLoc loc;
    std::string message;
};

// Collects the diagnostics of a run. Each one prints as
//   file:line:col: error: message
//     <source line>
//     ^
// Errors beyond the cap are counted but not stored, so a 50 MB file of garbage
// cannot flood the terminal; one "too many errors" line is printed instead.
class Diagnostics {
public:
    explicit Diagnostics(const SourceManager& sm, size_t max_errors = 50)
        : sm_(sm), max_errors_(max_errors) {}

    void report(Severity s, SourceLoc loc, std::string msg);
    template <class... A>
    void error(SourceLoc loc, fmt::format_string<A...> f, A&&... a) {
        report(Severity::Error, loc, fmt::format(f, std::forward<A>(a)...));
    }
    template <class... A>
    void warning(SourceLoc loc, fmt::format_string<A...> f, A&&... a) {
        report(Severity::Warning, loc, fmt::format(f, std::forward<A>(a)...));
    }
    template <class... A>
    void note(SourceLoc loc, fmt::format_string<A...> f, A&&... a) {
        report(Severity::Note, loc, fmt::format(f, std::forward<A>(a)...));
    }

    size_t error_count() const { return errors_; }
    bool has_errors() const { return errors_ > 0; }
    // True once the error cap is reached: parsers may stop early.
    bool saturated() const { return errors_ >= max_errors_; }
    const std::vector<Diagnostic>& all() const { return list_; }

    // "file:line:col" (or the file name alone, or "<unknown>").
    std::string where(SourceLoc loc) const;
    // One diagnostic with its source line and caret.
    std::string format(const Diagnostic& d) const;
    // Everything collected, formatted, in report order.
    std::string format_all() const;
    void print(std::FILE* out = stderr) const;
    void clear() { list_.clear(); errors_ = 0; }

private:
    const SourceManager& sm_;
    size_t max_errors_;
    size_t errors_ = 0;
    std::vector<Diagnostic> list_;
};

}  // namespace cl
