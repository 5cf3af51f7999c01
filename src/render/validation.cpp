#include "render/validation.h"

#include <cmath>
#include <stdexcept>

#include "render/world.h"

namespace cl::render {
namespace {

struct TwoPass {
    ImageRgb mean, p1, p2;
};

TwoPass render_two(const Scene& scene, const RenderOptions& opt, uint64_t seed, ValidationResult& r) {
    World world(scene, eval::CompileOptions{});
    RenderOptions o = opt;
    int spp = opt.spp > 0 ? opt.spp : scene.film.spp;
    o.spp = std::max(1, spp / 2);
    TwoPass t;
    RenderStats st;
    o.seed = seed;
    t.p1 = render(world, o, &st);
    r.seconds += st.seconds;
    r.samples += st.samples;
    o.seed = seed + 1;
    t.p2 = render(world, o, &st);
    r.seconds += st.seconds;
    r.samples += st.samples;
    t.mean = t.p1;
    for (size_t i = 0; i < t.mean.data.size(); ++i) t.mean.data[i] = 0.5f * (t.p1.data[i] + t.p2.data[i]);
    return t;
}

Rgb ramp(double t) {
    // Black -> blue -> magenta -> orange -> yellow -> white (monotone in luminance).
    static const Rgb stops[] = {{0, 0, 0}, {0.1f, 0.1f, 0.6f}, {0.7f, 0.1f, 0.6f}, {1.0f, 0.5f, 0.1f},
                                {1.0f, 0.95f, 0.2f}, {1, 1, 1}};
    t = std::min(1.0, std::max(0.0, t)) * 5.0;
    int i = std::min(4, int(t));
    float f = float(t - i);
    return stops[i] * (1 - f) + stops[i + 1] * f;
}

}  // namespace

ImageRgb false_colour_error(const ImageRgb& a, const ImageRgb& b, double scale) {
    ImageRgb out(a.width, a.height);
    for (int y = 0; y < a.height; ++y)
        for (int x = 0; x < a.width; ++x) {
            Rgb pa = a.at(x, y), pb = b.at(x, y);
            double e = 0;
            for (int c = 0; c < 3; ++c) e = std::max(e, std::fabs(double(pa[c]) - pb[c]) / (std::fabs(pa[c]) + 0.01));
            out.set(x, y, ramp(scale > 0 ? e / scale : 0.0));
        }
    return out;
}

ValidationResult validate_materials(Scene& scene, std::unique_ptr<Material> original,
                                    std::unique_ptr<Material> simplified, const RenderOptions& opt) {
    if (scene.objects.empty()) throw std::runtime_error("the validation scene has no object to put the material on");
    ValidationResult r;
    std::unique_ptr<Material> kept = std::move(scene.objects[0].material);
    struct Restore {
        Scene& s;
        std::unique_ptr<Material>& m;
        ~Restore() { s.objects[0].material = std::move(m); }
    } restore{scene, kept};
    scene.objects[0].material = std::move(original);
    TwoPass a = render_two(scene, opt, 1000, r);
    scene.objects[0].material = std::move(simplified);
    TwoPass b = render_two(scene, opt, 2000, r);

    double mse = 0, rel = 0, noise = 0, noise_rel = 0, bias_sq = 0;
    size_t n = a.mean.data.size();
    for (size_t i = 0; i < n; ++i) {
        double A = a.mean.data[i], B = b.mean.data[i];
        // The symmetric denominator keeps the noise of A out of the weighting.
        double m = 0.5 * (A + B);
        double d2 = (A - B) * (A - B), denom = m * m + 0.01;
        double va = 0.25 * double(a.p1.data[i] - a.p2.data[i]) * double(a.p1.data[i] - a.p2.data[i]);
        double vb = 0.25 * double(b.p1.data[i] - b.p2.data[i]) * double(b.p1.data[i] - b.p2.data[i]);
        mse += d2;
        rel += d2 / denom;
        noise += va + vb;
        noise_rel += (va + vb) / denom;
        double term = (d2 - va - vb) / denom;  // per-sample estimate of the bias part
        bias_sq += term * term;
    }
    double inv = n ? 1.0 / double(n) : 0.0;
    r.rmse = std::sqrt(mse * inv);
    r.rel_mse = rel * inv;
    r.noise_mse = noise * inv;
    r.noise_rel_mse = noise_rel * inv;
    r.bias_rel_mse = std::max(0.0, r.rel_mse - r.noise_rel_mse);
    double mean_term = r.rel_mse - r.noise_rel_mse;
    r.bias_rel_mse_se = n > 1 ? std::sqrt(std::max(0.0, bias_sq * inv - mean_term * mean_term) / double(n - 1)) : 0.0;
    r.bias_rmse = std::sqrt(std::max(0.0, r.rmse * r.rmse - r.noise_mse));
    for (int y = 0; y < a.mean.height; ++y)
        for (int x = 0; x < a.mean.width; ++x) {
            double e = max_comp(vmax(a.mean.at(x, y) - b.mean.at(x, y), 0.0f));
            e = std::max(e, double(max_comp(vmax(b.mean.at(x, y) - a.mean.at(x, y), 0.0f))));
            if (e > r.max_error) {
                r.max_error = e;
                r.max_x = x;
                r.max_y = y;
            }
        }
    r.error_map = false_colour_error(a.mean, b.mean, 0.25);
    r.original = std::move(a.mean);
    r.simplified = std::move(b.mean);
    return r;
}

}  // namespace cl::render
