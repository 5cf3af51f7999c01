#include "core/source_manager.h"

#include <fstream>
#include <sstream>

namespace cl {

uint32_t SourceManager::add(std::string name, std::string text) {
    auto f = std::make_unique<File>();
    f->name = std::move(name);
    f->text = std::move(text);
    f->line_starts.push_back(0);
    for (uint32_t i = 0; i < f->text.size(); ++i)
        if (f->text[i] == '\n') f->line_starts.push_back(i + 1);
    files_.push_back(std::move(f));
    return static_cast<uint32_t>(files_.size());
}

std::optional<uint32_t> SourceManager::load(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) return std::nullopt;
    std::ostringstream ss;
    ss << in.rdbuf();
    if (in.bad()) return std::nullopt;
    return add(path, ss.str());
}

SourceLoc SourceManager::file_location(std::string path) {
    return SourceLoc{add(std::move(path), ""), 0, 0};
}

const std::string& SourceManager::name(uint32_t id) const {
    static const std::string none = "<unknown>";
    if (id == 0 || id > files_.size()) return none;
    return files_[id - 1]->name;
}

std::string_view SourceManager::text(uint32_t id) const {
    if (id == 0 || id > files_.size()) return {};
    return files_[id - 1]->text;
}

std::string_view SourceManager::line(uint32_t id, uint32_t line) const {
    if (id == 0 || id > files_.size() || line == 0) return {};
    const File& f = *files_[id - 1];
    if (line > f.line_starts.size()) return {};
    uint32_t b = f.line_starts[line - 1];
    uint32_t e = line < f.line_starts.size() ? f.line_starts[line] - 1 : f.text.size();
    std::string_view v(f.text.data() + b, e - b);
    if (!v.empty() && v.back() == '\r') v.remove_suffix(1);
    return v;
}

}  // namespace cl
