#include "core/diagnostics.h"

namespace cl {

void Diagnostics::report(Severity s, SourceLoc loc, std::string msg) {
    if (s == Severity::Error) {
        ++errors_;
        if (errors_ > max_errors_) return;
    }
    if (list_.size() > 4 * max_errors_) return;  // notes and warnings are capped too
    list_.push_back({s, loc, std::move(msg)});
}

std::string Diagnostics::where(SourceLoc loc) const {
    if (!loc.valid()) return "<unknown>";
    if (loc.line == 0) return sm_.name(loc.file);
    return fmt::format("{}:{}:{}", sm_.name(loc.file), loc.line, loc.col);
}

std::string Diagnostics::format(const Diagnostic& d) const {
    const char* sev = d.severity == Severity::Error ? "error" : d.severity == Severity::Warning ? "warning" : "note";
    std::string out = fmt::format("{}: {}: {}\n", where(d.loc), sev, d.message);
    if (d.loc.valid() && d.loc.line > 0) {
        std::string_view line = sm_.line(d.loc.file, d.loc.line);
        if (line.size() > 200) line = line.substr(0, 200);  // keep huge one-line files readable
        std::string caret;
        for (uint32_t i = 1; i < d.loc.col && i <= line.size(); ++i) caret += line[i - 1] == '\t' ? '\t' : ' ';
        out += fmt::format("  {}\n  {}^\n", line, caret);
    }
    return out;
}

std::string Diagnostics::format_all() const {
    std::string out;
    for (const Diagnostic& d : list_) out += format(d);
    if (errors_ > max_errors_)
        out += fmt::format("error: too many errors ({} in all, {} shown)\n", errors_, max_errors_);
    return out;
}

void Diagnostics::print(std::FILE* out) const {
    std::string s = format_all();
    std::fwrite(s.data(), 1, s.size(), out);
}

}  // namespace cl
