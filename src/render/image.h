#pragma once
// A float RGB image (row 0 = top) and its file I/O: EXR through OIIO (float, the
// tracer's output), PNG previews through an OCIO display transform, and plain 8-bit
// PNGs (false-colour error maps). Every write goes through core/atomic_file.h.
#include <cstdint>
#include <string>
#include <vector>

#include "metrics/image.h"
#include "render/math.h"

namespace cl::render {

struct ImageRgb {
    int width = 0, height = 0;
    std::vector<float> data;  // 3 floats per pixel, rows top to bottom

    ImageRgb() = default;
    ImageRgb(int w, int h) : width(w), height(h), data(size_t(w) * size_t(h) * 3, 0.0f) {}
    Rgb at(int x, int y) const {
        const float* p = &data[(size_t(y) * size_t(width) + size_t(x)) * 3];
        return {p[0], p[1], p[2]};
    }
    void set(int x, int y, Rgb c) {
        float* p = &data[(size_t(y) * size_t(width) + size_t(x)) * 3];
        p[0] = c.x;
        p[1] = c.y;
        p[2] = c.z;
    }
};

// The same pixels as the metrics library's image type (metrics does not depend on render).
inline metrics::RgbImage to_metrics(const ImageRgb& im) { return metrics::RgbImage{im.width, im.height, im.data}; }
inline ImageRgb from_metrics(const metrics::RgbImage& im) {
    ImageRgb out;
    out.width = im.width;
    out.height = im.height;
    out.data = im.rgb;
    return out;
}

// Reads the first three channels (R, G, B by name where present) as float.
bool read_image(const std::string& path, ImageRgb& img, std::string& error);
// Float EXR, channels R G B, ZIP compressed. Returns "" or an error message.
std::string write_exr(const std::string& path, const ImageRgb& img);
// sRGB display preview: OCIO's display/view of $OCIO when set, else the sRGB curve
// built as an OCIO transform; values clipped to [0, 1] after the transform.
std::string write_png_preview(const std::string& path, const ImageRgb& img);
// 8-bit RGB PNG of already display-ready values in [0, 1].
std::string write_png_raw(const std::string& path, const ImageRgb& img);

}  // namespace cl::render
