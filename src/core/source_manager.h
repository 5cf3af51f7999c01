#pragma once
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/source_loc.h"

namespace cl {

// Owns the text of every file (and command-line expression) read in a run, so that a
// diagnostic can print the source line under its message. Ids start at 1.
class SourceManager {
public:
    // Registers text under a display name ("shader.osl", "<expr>"); returns its id.
    uint32_t add(std::string name, std::string text);
    // Reads a file; nullopt if it cannot be read (the caller reports the error).
    std::optional<uint32_t> load(const std::string& path);
    // A location that names a whole file (no line or column), for errors about the file
    // itself: one that cannot be read, or a rule file that does not exist.
    SourceLoc file_location(std::string path);

    const std::string& name(uint32_t id) const;
    std::string_view text(uint32_t id) const;
    // The text of 1-based line `line` of file `id`, without its newline.
    std::string_view line(uint32_t id, uint32_t line) const;
    size_t file_count() const { return files_.size(); }

private:
    struct File {
        std::string name;
        std::string text;
        std::vector<uint32_t> line_starts;
    };
    std::vector<std::unique_ptr<File>> files_;
};

}  // namespace cl
