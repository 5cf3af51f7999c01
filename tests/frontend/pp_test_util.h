#pragma once
// Helpers shared by the preprocessor and shader-group tests: a scratch folder of files
// and a compact spelling of token lists.
#include <unistd.h>

#include <atomic>
#include <filesystem>
#include <fstream>
#include <string>

#include "frontend/token.h"

namespace cl::test {

// A fresh folder under the system temp dir, removed at the end of the test.
class ScratchDir {
public:
    ScratchDir() {
        static std::atomic<int> counter{0};
        path_ = std::filesystem::temp_directory_path() /
                ("cl_test_" + std::to_string(::getpid()) + "_" + std::to_string(counter++));
        std::filesystem::remove_all(path_);
        std::filesystem::create_directories(path_);
    }
    ~ScratchDir() {
        std::error_code ec;
        std::filesystem::remove_all(path_, ec);
    }
    ScratchDir(const ScratchDir&) = delete;
    ScratchDir& operator=(const ScratchDir&) = delete;

    // Writes `text` to `rel` (creating folders) and returns the full path.
    std::string write(const std::string& rel, const std::string& text) const {
        std::filesystem::path p = path_ / rel;
        std::filesystem::create_directories(p.parent_path());
        std::ofstream(p, std::ios::binary) << text;
        return p.string();
    }
    std::string path(const std::string& rel = "") const {
        return rel.empty() ? path_.string() : (path_ / rel).string();
    }

private:
    std::filesystem::path path_;
};

// Token texts joined by single spaces (strings quoted), End excluded.
inline std::string spell(const TokenList& toks) {
    std::string out;
    for (const Token& t : toks) {
        if (t.kind == Tok::End) break;
        if (!out.empty()) out += ' ';
        if (t.kind == Tok::StringLit)
            out += '"' + t.text + '"';
        else
            out += t.text;
    }
    return out;
}

}  // namespace cl::test
