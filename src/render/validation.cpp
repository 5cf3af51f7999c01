#include "render/validation.h"

#include <stdexcept>

#include "render/world.h"

namespace cl::render {
namespace {

struct TwoPass {
    metrics::RgbImage p1, p2;
};

TwoPass render_two(const Scene& scene, const RenderOptions& opt, uint64_t seed, ValidationResult& r) {
    World world(scene, eval::CompileOptions{});
    RenderOptions o = opt;
    int spp = opt.spp > 0 ? opt.spp : scene.film.spp;
    o.spp = std::max(1, spp / 2);
    TwoPass t;
    for (metrics::RgbImage* pass : {&t.p1, &t.p2}) {
        RenderStats st;
        o.seed = seed++;
        *pass = to_metrics(render(world, o, &st));
        r.seconds += st.seconds;
        r.samples += st.samples;
    }
    return t;
}

}  // namespace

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

    r.error = metrics::bias_and_noise(a.p1, a.p2, b.p1, b.p2);
    metrics::RgbImage ma = metrics::mean_of(a.p1, a.p2), mb = metrics::mean_of(b.p1, b.p2);
    r.error_map = from_metrics(metrics::false_colour_error(ma, mb, kErrorMapScale));
    r.original = from_metrics(ma);
    r.simplified = from_metrics(mb);
    return r;
}

}  // namespace cl::render
