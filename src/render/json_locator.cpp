#include "render/json_locator.h"

#include <algorithm>

namespace cl::render {

JsonLocator::JsonLocator(std::string_view text) : text_(text) {
    line_starts_.push_back(0);
    for (size_t i = 0; i < text.size(); ++i)
        if (text[i] == '\n') line_starts_.push_back(i + 1);
    walk(skip_ws(0), "");
}

size_t JsonLocator::skip_ws(size_t pos) const {
    while (pos < text_.size() && (text_[pos] == ' ' || text_[pos] == '\t' || text_[pos] == '\n' || text_[pos] == '\r'))
        ++pos;
    return pos;
}

size_t JsonLocator::skip_string(size_t pos, std::string* out) const {
    ++pos;  // opening quote
    while (pos < text_.size() && text_[pos] != '"') {
        if (text_[pos] == '\\' && pos + 1 < text_.size()) {
            if (out) out->push_back(text_[pos + 1]);
            pos += 2;
            continue;
        }
        if (out) out->push_back(text_[pos]);
        ++pos;
    }
    return pos + 1;
}

// JSON pointer escaping: '~' -> "~0", '/' -> "~1".
static std::string escape_token(const std::string& s) {
    std::string r;
    for (char c : s) {
        if (c == '~') r += "~0";
        else if (c == '/') r += "~1";
        else r += c;
    }
    return r;
}

size_t JsonLocator::walk(size_t pos, const std::string& path) {
    if (pos >= text_.size()) return pos;
    offsets_[path] = pos;
    char c = text_[pos];
    if (c == '{') {
        pos = skip_ws(pos + 1);
        while (pos < text_.size() && text_[pos] != '}') {
            std::string key;
            if (text_[pos] != '"') return text_.size();
            pos = skip_string(pos, &key);
            pos = skip_ws(pos);
            if (pos < text_.size() && text_[pos] == ':') pos = skip_ws(pos + 1);
            pos = skip_ws(walk(pos, path + "/" + escape_token(key)));
            if (pos < text_.size() && text_[pos] == ',') pos = skip_ws(pos + 1);
        }
        return pos + 1;
    }
    if (c == '[') {
        pos = skip_ws(pos + 1);
        for (size_t i = 0; pos < text_.size() && text_[pos] != ']'; ++i) {
            pos = skip_ws(walk(pos, path + "/" + std::to_string(i)));
            if (pos < text_.size() && text_[pos] == ',') pos = skip_ws(pos + 1);
        }
        return pos + 1;
    }
    if (c == '"') return skip_string(pos, nullptr);
    while (pos < text_.size() && text_[pos] != ',' && text_[pos] != ']' && text_[pos] != '}' && text_[pos] != ' ' &&
           text_[pos] != '\n' && text_[pos] != '\r' && text_[pos] != '\t')
        ++pos;
    return pos;
}

std::pair<uint32_t, uint32_t> JsonLocator::position_of_offset(size_t offset) const {
    auto it = std::upper_bound(line_starts_.begin(), line_starts_.end(), offset);
    size_t line = size_t(it - line_starts_.begin());
    return {uint32_t(line), uint32_t(offset - line_starts_[line - 1] + 1)};
}

std::pair<uint32_t, uint32_t> JsonLocator::position(const std::string& pointer) const {
    std::string p = pointer;
    while (true) {
        auto it = offsets_.find(p);
        if (it != offsets_.end()) return position_of_offset(it->second);
        if (p.empty()) return {1, 1};
        p.erase(p.rfind('/'));
    }
}

}  // namespace cl::render
