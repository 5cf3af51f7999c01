#pragma once
// Writing a baked image as EXR: the half/float decision, the replacement of
// non-finite values, compression, metadata, optional MIP-mapping, atomic rename.
#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "bake/baker.h"

namespace cl::bake {

// What the half/float decision needs to know about the values of an image.
struct ValueStats {
    float max_abs = 0;  // over the finite values (markers excluded)
    size_t nonzero = 0, tiny = 0, markers = 0, over_half = 0;
    void add(const float* x, size_t n);  // one pass, vectorised
    void merge(const ValueStats& o);
};

// The format decision for values with these statistics (see baker.h): true for
// float, with its reason.
bool decide_float(const ValueStats& st, std::string* reason);

struct BakedImage {
    int width = 0, height = 0, channels = 0;
    std::vector<float> px;  // interleaved; +-FLT_MAX marks a texel that was +-Inf
    // Or, when the baker converted while evaluating: interleaved half texels
    // (bake/half_rows.h) and the statistics of the float values they came from.
    // write_exr writes them as they are; the format must come out half for them.
    std::unique_ptr<uint16_t[]> half;
    ValueStats half_stats;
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
// atomically. Throws BakeError with the path and OIIO's message on failure, and
// std::logic_error for a half image whose statistics ask for float.
ExrWriteReport write_exr(const std::string& path, BakedImage& img, const ExrWriteOptions& opt);

// The format decision alone (for tests and the summary).
bool needs_float(const BakedImage& img, std::string* reason);

}  // namespace cl::bake
