#pragma once
// Source positions for the values of a JSON document, by JSON pointer ("/objects/1/mesh"),
// so that semantic errors in a scene file can point at file:line:col. nlohmann-json
// parses the document (and reports syntax errors); this walks the same, already
// valid, text once and records where every value starts.
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

namespace cl::render {

class JsonLocator {
public:
    explicit JsonLocator(std::string_view text);
    // 1-based line and column of the value at `pointer`; its parent's position when the
    // pointer is absent (e.g. a missing key), the document start at worst.
    std::pair<uint32_t, uint32_t> position(const std::string& pointer) const;
    std::pair<uint32_t, uint32_t> position_of_offset(size_t offset) const;

private:
    size_t walk(size_t pos, const std::string& path);
    size_t skip_ws(size_t pos) const;
    size_t skip_string(size_t pos, std::string* out) const;
    std::string_view text_;
    std::unordered_map<std::string, size_t> offsets_;
    std::vector<size_t> line_starts_;
};

}  // namespace cl::render
