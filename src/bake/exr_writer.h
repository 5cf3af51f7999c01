#pragma once
// Writing a baked image as EXR: the half/float decision, the replacement of
// non-finite values, compression, metadata, optional MIP-mapping, atomic rename.
#include <string>
#include <utility>
#include <vector>

#include "bake/baker.h"

namespace cl::bake {

struct BakedImage {
    int width = 0, height = 0, channels = 0;
    std::vector<float> px;  // interleaved; +-FLT_MAX marks a texel that was +-Inf
};

struct ExrWriteOptions {
    Compression compression = Compression::Zip;
    PixelFormat format = PixelFormat::Auto;
    bool mipmap = false;
    std::vector<std::pair<std::string, std::string>> metadata;
};

struct ExrWriteReport {
    bool is_float = false;
    std::string reason;
    size_t infinite = 0;  // +-FLT_MAX markers replaced by the format's largest finite value
    size_t clamped = 0;   // finite values beyond half's range clamped (format forced to half)
};

// Decides the pixel format (see baker.h), replaces markers, and writes `path`
// atomically. Throws BakeError with the path and OIIO's message on failure.
ExrWriteReport write_exr(const std::string& path, BakedImage& img, const ExrWriteOptions& opt);

// The format decision alone (for tests and the summary).
bool needs_float(const BakedImage& img, std::string* reason);

}  // namespace cl::bake
