#include "metrics/flip.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace cl::metrics {

namespace {

constexpr float kPi = 3.14159265358979f;
constexpr float kQc = 0.7f, kPc = 0.4f, kPt = 0.95f, kQf = 0.5f;
constexpr float kFeatureWidthDeg = 0.082f;
// D65 reference white of the sRGB primaries.
constexpr float kXn = 0.950428545f, kYn = 1.0f, kZn = 1.088900371f;

struct Planes {
    int w = 0, h = 0;
    std::vector<float> c[3];
    void init(int w_, int h_) {
        w = w_;
        h = h_;
        for (auto& p : c) p.assign(size_t(w) * h, 0.0f);
    }
};

float srgb_to_linear(float v) {
    return v <= 0.04045f ? v / 12.92f : std::pow((v + 0.055f) / 1.055f, 2.4f);
}

void rgb_to_xyz(const float* rgb, float* xyz) {
    xyz[0] = 0.4124564f * rgb[0] + 0.3575761f * rgb[1] + 0.1804375f * rgb[2];
    xyz[1] = 0.2126729f * rgb[0] + 0.7151522f * rgb[1] + 0.0721750f * rgb[2];
    xyz[2] = 0.0193339f * rgb[0] + 0.1191920f * rgb[1] + 0.9503041f * rgb[2];
}

void xyz_to_rgb(const float* xyz, float* rgb) {
    rgb[0] = 3.2404542f * xyz[0] - 1.5371385f * xyz[1] - 0.4985314f * xyz[2];
    rgb[1] = -0.9692660f * xyz[0] + 1.8760108f * xyz[1] + 0.0415560f * xyz[2];
    rgb[2] = 0.0556434f * xyz[0] - 0.2040259f * xyz[1] + 1.0572252f * xyz[2];
}

// YCxCz: CIELAB with the cube root left out, so that it is linear in XYZ and can be
// filtered; the CSF filtering happens here.
void xyz_to_ycxcz(const float* xyz, float* o) {
    float y = xyz[1] / kYn;
    o[0] = 116.0f * y - 16.0f;
    o[1] = 500.0f * (xyz[0] / kXn - y);
    o[2] = 200.0f * (y - xyz[2] / kZn);
}

void ycxcz_to_xyz(const float* o, float* xyz) {
    float y = (o[0] + 16.0f) / 116.0f;
    xyz[1] = y * kYn;
    xyz[0] = (o[1] / 500.0f + y) * kXn;
    xyz[2] = (y - o[2] / 200.0f) * kZn;
}

float lab_f(float t) {
    constexpr float d = 6.0f / 29.0f;
    return t > d * d * d ? std::cbrt(t) : t / (3 * d * d) + 4.0f / 29.0f;
}

// CIELAB with the Hunt adjustment (chroma scaled by 0.01 L), which FLIP compares.
void rgb_to_hunt_lab(const float* rgb, float* lab) {
    float xyz[3];
    rgb_to_xyz(rgb, xyz);
    float fx = lab_f(xyz[0] / kXn), fy = lab_f(xyz[1] / kYn), fz = lab_f(xyz[2] / kZn);
    float L = 116.0f * fy - 16.0f;
    lab[0] = L;
    lab[1] = 0.01f * L * 500.0f * (fx - fy);
    lab[2] = 0.01f * L * 200.0f * (fy - fz);
}

float hyab(const float* a, const float* b) {
    float da = a[1] - b[1], db = a[2] - b[2];
    return std::fabs(a[0] - b[0]) + std::sqrt(da * da + db * db);
}

// 1D separable convolution with clamp-to-edge borders.
void convolve_rows(const std::vector<float>& in, std::vector<float>& out, int w, int h, const std::vector<float>& k) {
    int r = static_cast<int>(k.size() / 2);
    out.assign(in.size(), 0.0f);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            float s = 0;
            for (int i = -r; i <= r; ++i) s += k[i + r] * in[size_t(y) * w + std::clamp(x + i, 0, w - 1)];
            out[size_t(y) * w + x] = s;
        }
}

void convolve_cols(const std::vector<float>& in, std::vector<float>& out, int w, int h, const std::vector<float>& k) {
    int r = static_cast<int>(k.size() / 2);
    out.assign(in.size(), 0.0f);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            float s = 0;
            for (int i = -r; i <= r; ++i) s += k[i + r] * in[size_t(std::clamp(y + i, 0, h - 1)) * w + x];
            out[size_t(y) * w + x] = s;
        }
}

// Contrast sensitivity of one opponent channel as a sum of two Gaussians in visual
// degrees: g(x) = a1 sqrt(pi/b1) exp(-pi^2 x^2/b1) + a2 sqrt(pi/b2) exp(-pi^2 x^2/b2).
struct Csf {
    float a1, b1, a2, b2;
};
constexpr Csf kCsf[3] = {{1.0f, 0.0047f, 0.0f, 1e-5f}, {1.0f, 0.0053f, 0.0f, 1e-5f}, {34.1f, 0.04f, 13.5f, 0.025f}};

void csf_filter(std::vector<float>& plane, int w, int h, const Csf& c, float ppd) {
    const float bmax = 0.04f;
    int r = static_cast<int>(std::ceil(3.0f * std::sqrt(bmax / (2 * kPi * kPi)) * ppd));
    float deg = 1.0f / ppd;
    std::vector<float> k1(2 * r + 1), k2(2 * r + 1);
    float s1 = 0, s2 = 0;
    for (int i = -r; i <= r; ++i) {
        float x = i * deg;
        k1[i + r] = std::exp(-kPi * kPi * x * x / c.b1);
        k2[i + r] = std::exp(-kPi * kPi * x * x / c.b2);
        s1 += k1[i + r];
        s2 += k2[i + r];
    }
    // Weights of the two separable terms in the 2D kernel, normalised to sum 1.
    float w1 = c.a1 * std::sqrt(kPi / c.b1) * s1 * s1;
    float w2 = c.a2 * std::sqrt(kPi / c.b2) * s2 * s2;
    float total = w1 + w2;
    std::vector<float> tmp, t1, t2;
    for (auto& v : k1) v /= s1;
    for (auto& v : k2) v /= s2;
    convolve_rows(plane, tmp, w, h, k1);
    convolve_cols(tmp, t1, w, h, k1);
    if (w2 > 0) {
        convolve_rows(plane, tmp, w, h, k2);
        convolve_cols(tmp, t2, w, h, k2);
    }
    for (size_t i = 0; i < plane.size(); ++i) plane[i] = (w1 * t1[i] + (w2 > 0 ? w2 * t2[i] : 0.0f)) / total;
}

// |gradient| and |second derivative| of the achromatic channel, with Gaussian
// derivative kernels whose positive and negative weights each sum to +-1.
void feature_maps(const std::vector<float>& lum, int w, int h, float ppd, std::vector<float>& edges,
                  std::vector<float>& points) {
    float sigma = 0.5f * kFeatureWidthDeg * ppd;
    int r = static_cast<int>(std::ceil(3.0f * sigma));
    std::vector<float> g(2 * r + 1), d1(2 * r + 1), d2(2 * r + 1);
    float gs = 0, d1pos = 0, d2pos = 0, d2neg = 0;
    for (int i = -r; i <= r; ++i) {
        float e = std::exp(-(i * i) / (2 * sigma * sigma));
        g[i + r] = e;
        d1[i + r] = -i * e;
        d2[i + r] = (i * i / (sigma * sigma) - 1) * e;
        gs += e;
        if (d1[i + r] > 0) d1pos += d1[i + r];
        if (d2[i + r] > 0) d2pos += d2[i + r];
        else d2neg -= d2[i + r];
    }
    for (int i = 0; i <= 2 * r; ++i) {
        g[i] /= gs;
        d1[i] /= d1pos;
        d2[i] = d2[i] > 0 ? d2[i] / d2pos : d2[i] / d2neg;
    }
    std::vector<float> tmp, ex, ey, px, py;
    convolve_rows(lum, tmp, w, h, d1);
    convolve_cols(tmp, ex, w, h, g);
    convolve_rows(lum, tmp, w, h, g);
    convolve_cols(tmp, ey, w, h, d1);
    convolve_rows(lum, tmp, w, h, d2);
    convolve_cols(tmp, px, w, h, g);
    convolve_rows(lum, tmp, w, h, g);
    convolve_cols(tmp, py, w, h, d2);
    edges.resize(lum.size());
    points.resize(lum.size());
    for (size_t i = 0; i < lum.size(); ++i) {
        edges[i] = std::sqrt(ex[i] * ex[i] + ey[i] * ey[i]);
        points[i] = std::sqrt(px[i] * px[i] + py[i] * py[i]);
    }
}

// The LDR pipeline on linear RGB in [0,1].
std::vector<float> ldr_flip_linear(const RgbImage& ref, const RgbImage& test, float ppd) {
    const int w = ref.width, h = ref.height;
    const size_t n = size_t(w) * h;
    Planes opp[2];
    std::vector<float> lum[2];
    const RgbImage* imgs[2] = {&ref, &test};
    for (int k = 0; k < 2; ++k) {
        opp[k].init(w, h);
        lum[k].resize(n);
        for (size_t i = 0; i < n; ++i) {
            float rgb[3], xyz[3], o[3];
            for (int c = 0; c < 3; ++c) rgb[c] = std::clamp(imgs[k]->rgb[3 * i + c], 0.0f, 1.0f);
            rgb_to_xyz(rgb, xyz);
            xyz_to_ycxcz(xyz, o);
            for (int c = 0; c < 3; ++c) opp[k].c[c][i] = o[c];
            lum[k][i] = (o[0] + 16.0f) / 116.0f;  // achromatic channel in [0,1] for features
        }
        for (int c = 0; c < 3; ++c) csf_filter(opp[k].c[c], w, h, kCsf[c], ppd);
    }
    // Normalisation: the largest colour difference, between pure green and pure blue.
    float green[3] = {0, 1, 0}, blue[3] = {0, 0, 1}, lg[3], lb[3];
    rgb_to_hunt_lab(green, lg);
    rgb_to_hunt_lab(blue, lb);
    const float cmax = std::pow(hyab(lg, lb), kQc);
    std::vector<float> e_ref, p_ref, e_test, p_test;
    feature_maps(lum[0], w, h, ppd, e_ref, p_ref);
    feature_maps(lum[1], w, h, ppd, e_test, p_test);
    std::vector<float> err(n);
    for (size_t i = 0; i < n; ++i) {
        float lab[2][3];
        for (int k = 0; k < 2; ++k) {
            float o[3] = {opp[k].c[0][i], opp[k].c[1][i], opp[k].c[2][i]}, xyz[3], rgb[3];
            ycxcz_to_xyz(o, xyz);
            xyz_to_rgb(xyz, rgb);
            for (float& v : rgb) v = std::clamp(v, 0.0f, 1.0f);
            rgb_to_hunt_lab(rgb, lab[k]);
        }
        float dc = std::pow(hyab(lab[0], lab[1]), kQc);
        // Compress large differences: the first pc of the range maps to pt.
        dc = dc < kPc * cmax ? (kPt / (kPc * cmax)) * dc
                             : kPt + ((dc - kPc * cmax) / (cmax - kPc * cmax)) * (1.0f - kPt);
        float df = std::max(std::fabs(e_ref[i] - e_test[i]), std::fabs(p_ref[i] - p_test[i]));
        df = std::pow(std::min(1.0f, df / std::sqrt(2.0f)), kQf);
        err[i] = std::clamp(std::pow(dc, 1.0f - df), 0.0f, 1.0f);
    }
    return err;
}

// ACES filmic curve (Narkowicz's fit), with FLIP's 0.6 pre-scale.
float aces(float x) {
    x *= 0.6f;
    return std::clamp((x * (2.51f * x + 0.03f)) / (x * (2.43f * x + 0.59f) + 0.14f), 0.0f, 1.0f);
}

// The input value that the curve maps to y (y < 1), solving the quadratic.
float aces_inverse(float y) {
    // y (2.43 x^2 + 0.59 x + 0.14) = 2.51 x^2 + 0.03 x
    float a = 2.43f * y - 2.51f, b = 0.59f * y - 0.03f, c = 0.14f * y;
    float disc = std::sqrt(std::max(0.0f, b * b - 4 * a * c));
    float x = (-b - disc) / (2 * a);
    return x / 0.6f;
}

FlipResult summarise(std::vector<float> err) {
    FlipResult r;
    r.error = std::move(err);
    if (r.error.empty()) return r;
    double s = 0;
    for (float e : r.error) {
        s += e;
        r.max = std::max(r.max, e);
    }
    r.mean = static_cast<float>(s / r.error.size());
    std::vector<float> sorted = r.error;
    std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
    r.median = sorted[sorted.size() / 2];
    return r;
}

void check_sizes(const RgbImage& a, const RgbImage& b) {
    if (a.width != b.width || a.height != b.height || a.rgb.size() != size_t(3) * a.width * a.height ||
        b.rgb.size() != a.rgb.size())
        throw std::invalid_argument("flip: images differ in size");
}

}  // namespace

FlipResult ldr_flip(const RgbImage& reference, const RgbImage& test, float ppd) {
    check_sizes(reference, test);
    RgbImage a = reference, b = test;
    for (float& v : a.rgb) v = srgb_to_linear(std::clamp(v, 0.0f, 1.0f));
    for (float& v : b.rgb) v = srgb_to_linear(std::clamp(v, 0.0f, 1.0f));
    return summarise(ldr_flip_linear(a, b, ppd));
}

FlipResult hdr_flip(const RgbImage& reference, const RgbImage& test, float ppd) {
    check_sizes(reference, test);
    const size_t n = size_t(reference.width) * reference.height;
    if (n == 0) return {};
    // Exposure range from the reference: from where its maximum luminance reaches the
    // bright end of the curve (0.85) to where its median does.
    std::vector<float> lum(n);
    for (size_t i = 0; i < n; ++i) {
        const float* p = &reference.rgb[3 * i];
        float y = 0.2126f * p[0] + 0.7152f * p[1] + 0.0722f * p[2];
        lum[i] = std::isfinite(y) ? std::max(y, 0.0f) : 0.0f;
    }
    float ymax = *std::max_element(lum.begin(), lum.end());
    std::nth_element(lum.begin(), lum.begin() + n / 2, lum.end());
    float ymed = lum[n / 2];
    const float target = aces_inverse(0.85f);
    const float tiny = 1e-6f;
    float c_start = std::log2(target / std::max(ymax, tiny));
    float c_stop = std::log2(target / std::max(ymed, tiny));
    if (!(c_stop >= c_start)) c_stop = c_start;
    int exposures = std::max(2, static_cast<int>(std::ceil(c_stop - c_start)));
    exposures = std::min(exposures, 16);
    std::vector<float> best(n, 0.0f);
    RgbImage a = reference, b = test;
    for (int e = 0; e < exposures; ++e) {
        float c = c_start + (c_stop - c_start) * e / float(exposures - 1);
        float scale = std::exp2(c);
        for (size_t i = 0; i < 3 * n; ++i) {
            float ra = reference.rgb[i], tb = test.rgb[i];
            a.rgb[i] = aces(std::isfinite(ra) ? std::max(ra, 0.0f) * scale : 0.0f);
            b.rgb[i] = aces(std::isfinite(tb) ? std::max(tb, 0.0f) * scale : 0.0f);
        }
        std::vector<float> err = ldr_flip_linear(a, b, ppd);
        for (size_t i = 0; i < n; ++i) best[i] = std::max(best[i], err[i]);
    }
    return summarise(std::move(best));
}

}  // namespace cl::metrics
