#pragma once
#include <cstddef>
#include <vector>

namespace cl::metrics {

// A linear RGB float image, row-major, row 0 at the top.
struct RgbImage {
    int width = 0, height = 0;
    std::vector<float> rgb;  // 3 * width * height
    float* px(int x, int y) { return rgb.data() + 3 * (size_t(y) * width + x); }
    const float* px(int x, int y) const { return rgb.data() + 3 * (size_t(y) * width + x); }
};

}  // namespace cl::metrics
