#pragma once
#include <cstdint>

namespace cl {

// A position in a source file registered with the SourceManager. Lines and columns
// are 1-based; column counts bytes. file == 0 means "no location" (built-in terms).
struct SourceLoc {
    uint32_t file = 0;
    uint32_t line = 0;
    uint32_t col = 0;
    bool valid() const { return file != 0; }
    friend bool operator==(const SourceLoc&, const SourceLoc&) = default;
};

}  // namespace cl
