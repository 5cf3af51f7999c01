// Two sets of figures:
//
// Issue 7's figures on the real-world corpus (--corpus):
//  - the parse and simplify success rate per corpus folder (osl, materialx, cycles,
//    appleseed), with every failure and its first error;
//  - for 5 named MaterialX materials, the lobe count as written (closure calls the
//    shader evaluates), after canonicalisation, and after each target.
//
// Issue 5's lobe costs (--lobes): CPU nanoseconds per eval_pdf, sample and albedo of
// every lobe of tests/render/lobe_catalog.h (roughness 0.3, IOR 1.5; the hair lobes
// included), median of 5 runs over the same random directions; the same per Bsdf call
// for five one-lobe BSDFs (add+prepare, sample, eval); the environment's eval, eval
// with pdf and sample, constant and lat-long; and a unit sphere under
// a white sky, 64 x 64 x 16 spp on 2 threads, for each hair closure against a diffuse
// sphere in the same run (M samples per CPU-second x threads, and the ratio).
//
//   bench_lobes [--corpus] [--lobes]      (neither: both)
#include <algorithm>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <string>
#include <vector>

#include "../corpus/corpus_sweep.h"
#include "../render/lobe_catalog.h"
#include "../render/scene_util.h"
#include "render/bsdf.h"
#include "render/environment.h"
#include "render/renderer.h"
#include "render/rng.h"
#include "render_anchors.h"

using namespace cl;

namespace {

std::string load_average() {
    std::ifstream in("/proc/loadavg");
    std::string a, b, c;
    in >> a >> b >> c;
    return a + " " + b + " " + c;
}

// Median over runs of the CPU nanoseconds per call of op(i) for i in [0, n).
template <class Op>
double median_ns(int runs, int n, Op&& op) {
    std::vector<double> t;
    for (int r = 0; r < runs; ++r) {
        double c0 = bench::process_cpu_seconds();
        for (int i = 0; i < n; ++i) op(i);
        t.push_back((bench::process_cpu_seconds() - c0) * 1e9 / n);
    }
    std::sort(t.begin(), t.end());
    return t[t.size() / 2];
}

void lobe_costs() {
    using namespace cl::render;
    constexpr int kPairs = 20000, kRuns = 5;
    std::vector<Vec3> wi(kPairs), wo(kPairs), u(kPairs);
    Rng rng(5, 5);
    auto dir = [&] { return normalize(Vec3(2 * rng.next() - 1, 2 * rng.next() - 1, 2 * rng.next() - 0.6f)); };
    for (int i = 0; i < kPairs; ++i) wi[i] = dir(), wo[i] = dir(), u[i] = Vec3(rng.next(), rng.next(), rng.next());
    std::printf("lobe costs: CPU ns per call, median of %d runs x %d direction pairs (roughness 0.3, IOR 1.5), "
                "load %s\n",
                kRuns, kPairs, load_average().c_str());
    std::printf("%-28s %10s %10s %10s\n", "lobe", "eval_pdf", "sample", "albedo");
    double sink = 0;
    for (const test::NamedLobe& l : test::lobe_catalog(0.3f, 1.5f)) {
        Lobe lobe{Frame(Vec3(0, 0, 1)), l.model};
        double e = median_ns(kRuns, kPairs, [&](int i) {
            float p;
            sink += lobe.eval_pdf(wi[i], wo[i], &p).x + p;
        });
        double s = median_ns(kRuns, kPairs, [&](int i) {
            LobeSample ls;
            if (lobe.sample(wi[i], u[i], ls)) sink += ls.weight.x;
        });
        double a = median_ns(kRuns, kPairs, [&](int i) { sink += lobe.albedo(wi[i]).x; });
        std::printf("%-28s %10.1f %10.1f %10.1f\n", l.name.c_str(), e, s, a);
    }
    std::printf("(checksum %g)\n", sink);
}

// The Bsdf layer around one lobe, as the integrator drives it per vertex: add() and
// prepare() (a plan's shade), sample(), and eval() (next-event estimation); CPU ns per
// call, over the same directions as lobe_costs().
void bsdf_costs() {
    using namespace cl::render;
    constexpr int kPairs = 20000, kRuns = 5;
    std::vector<Vec3> wi(kPairs), wo(kPairs), u(kPairs);
    Rng rng(7, 3);
    auto dir = [&] { return normalize(Vec3(2 * rng.next() - 1, 2 * rng.next() - 1, 2 * rng.next() - 0.6f)); };
    for (int i = 0; i < kPairs; ++i) wi[i] = dir(), wo[i] = dir(), u[i] = Vec3(rng.next(), rng.next(), rng.next());
    std::printf("\nBsdf with one lobe: CPU ns per call, median of %d runs x %d directions, load %s\n", kRuns, kPairs,
                load_average().c_str());
    std::printf("%-28s %14s %10s %10s\n", "lobe", "add+prepare", "sample", "eval");
    double sink = 0;
    const Frame frame(normalize(Vec3(0.1f, 0.2f, 1.0f)));
    for (const test::NamedLobe& l : test::lobe_catalog(0.3f, 1.5f)) {
        if (l.name != "diffuse" && l.name != "ggx_conductor" && l.name != "ggx_dielectric" && l.name != "reflection" &&
            l.name != "smooth_dielectric")
            continue;
        Bsdf b;
        double a = median_ns(kRuns, kPairs, [&](int i) {
            b.clear();
            b.add(frame, l.model, Rgb(0.8f));
            b.prepare(wi[i]);
            sink += double(b.has_smooth());
        });
        b.clear();
        b.add(frame, l.model, Rgb(0.8f));
        b.prepare(Vec3(0, 0, 1));
        double s = median_ns(kRuns, kPairs, [&](int i) {
            BsdfSample bs;
            if (b.sample(Vec3(0, 0, 1), u[i].z, u[i], bs)) sink += bs.weight.x;
        });
        double e = median_ns(kRuns, kPairs, [&](int i) {
            float p;
            sink += b.eval(Vec3(0, 0, 1), wo[i], &p).x + p;
        });
        std::printf("%-28s %14.1f %10.1f %10.1f\n", l.name.c_str(), a, s, e);
    }
    std::printf("(checksum %g)\n", sink);
}

// The environment's three calls, for a constant one and for a 1024 x 512 lat-long map
// (a gradient sky with a sun of 4 x 4 texels): eval(d) (a camera ray that misses),
// eval(d, pdf) (an escaping path, with MIS), sample() (next-event estimation).
void environment_costs() {
    using namespace cl::render;
    constexpr int kDirs = 50000, kRuns = 5;
    ImageRgb map(1024, 512);
    for (int j = 0; j < map.height; ++j)
        for (int i = 0; i < map.width; ++i) {
            Rgb c(0.2f + 0.3f * float(j) / 512, 0.4f, 0.9f - 0.5f * float(j) / 512);
            if (i >= 600 && i < 604 && j >= 100 && j < 104) c = Rgb(5e4f);
            map.set(i, j, c);
        }
    const Environment envs[2] = {Environment::constant(Rgb(0.5f, 0.6f, 0.7f)), Environment::latlong(std::move(map), 1)};
    const char* names[2] = {"constant", "latlong 1024x512"};
    std::vector<Vec3> d(kDirs);
    std::vector<float> u1(kDirs), u2(kDirs);
    Rng rng(9, 1);
    for (int i = 0; i < kDirs; ++i) {
        d[i] = normalize(Vec3(2 * rng.next() - 1, 2 * rng.next() - 1, 2 * rng.next() - 1));
        u1[i] = rng.next(), u2[i] = rng.next();
    }
    std::printf("\nenvironment: CPU ns per call, median of %d runs x %d directions, load %s\n", kRuns, kDirs,
                load_average().c_str());
    std::printf("%-28s %10s %12s %10s\n", "environment", "eval", "eval+pdf", "sample");
    double sink = 0;
    for (int k = 0; k < 2; ++k) {
        const Environment& env = envs[k];
        double e = median_ns(kRuns, kDirs, [&](int i) { sink += env.eval(d[i]).x; });
        double ep = median_ns(kRuns, kDirs, [&](int i) {
            float p;
            sink += env.eval(d[i], &p).x + p;
        });
        double s = median_ns(kRuns, kDirs, [&](int i) {
            Vec3 w;
            float p;
            sink += env.sample(u1[i], u2[i], &w, &p).x + p + w.x;
        });
        std::printf("%-28s %10.1f %12.1f %10.1f\n", names[k], e, ep, s);
    }
    std::printf("(checksum %g)\n", sink);
}

void hair_renders() {
    using namespace cl::render;
    struct Case {
        const char* name;
        const char* expr;
    };
    const Case cases[] = {
        {"diffuse (anchor)", "color(0.5) * diffuse(N)"},
        {"hair_chiang", "hair_chiang(N, color(0.25, 0.5, 1), 0.3, 0.3, 1, 0.035, 1.55)"},
        {"hair_huang (as Chiang)", "hair_huang(N, color(0.25, 0.5, 1), 0.3, 0.035, 1.55, 0.85, 1, 1, 1)"},
        {"chiang_hair_bsdf", "chiang_hair_bsdf(N, vector(0), color(1), color(1), color(1), 1.55, 0.05, 0.02, 0.2, "
                             "0.2, 0.2, 0.2, 0.52, color(0.25, 0.5, 1))"},
        {"hair_reflection", "hair_reflection(N, 0.1, 0.4, vector(0), 0)"},
        {"hair_transmission", "color(0.8) * hair_transmission(N, 0.1, 0.4, vector(0), 0)"},
    };
    std::printf("\nhair spheres under a white sky: 64 x 64 x 16 spp, 2 threads, median of 3 runs, load %s\n",
                load_average().c_str());
    std::printf("%-24s %14s %14s %10s %12s\n", "closure", "Msamples/s", "Mrays/s", "vs diffuse", "mean pixel");
    double anchor = 0;
    for (const Case& c : cases) {
        auto l = test::load_world(test::write_scene(
            "bench_hair.json", test::sphere_scene(c.expr, R"({"type": "constant", "radiance": [1, 1, 1]})", 16)));
        if (!l->world) {
            std::printf("%-24s does not load: %s\n", c.name, l->diag.format_all().c_str());
            continue;
        }
        RenderOptions opt;
        opt.progress = false;
        opt.width = opt.height = 64;
        opt.spp = 16;
        opt.threads = 2;
        std::vector<double> sps, rps;
        double mean = 0;
        for (int r = 0; r < 3; ++r) {
            RenderStats st;
            double c0 = bench::process_cpu_seconds();
            ImageRgb img = render::render(*l->world, opt, &st);
            double cpu = (bench::process_cpu_seconds() - c0) / opt.threads;  // per-thread CPU seconds
            sps.push_back(double(st.samples) / cpu * 1e-6);
            rps.push_back(double(st.rays) / cpu * 1e-6);
            mean = 0;
            for (float v : img.data) mean += v;
            mean /= double(img.data.size());
        }
        std::sort(sps.begin(), sps.end());
        std::sort(rps.begin(), rps.end());
        double m = sps[1];
        if (anchor == 0) anchor = m;
        std::printf("%-24s %14.3f %14.3f %10.2f %12.4f\n", c.name, m, rps[1], m / anchor, mean);
    }
}

}  // namespace

static void corpus_figures() {
    std::vector<corpus::Outcome> all;
    for (const auto& f : corpus::corpus_shaders()) all.push_back(corpus::sweep_one(f));

    std::printf("bench_lobes: parse and simplify (to %zu targets) per corpus folder\n", corpus::targets().size());
    std::printf("%-10s %7s %7s %7s %10s %10s\n", "folder", "shaders", "parsed", "simpl.", "parse %", "simplify %");
    for (const auto& [folder, r] : corpus::rates(all)) {
        double n = r.shaders ? static_cast<double>(r.shaders) : 1.0;
        std::printf("%-10s %7zu %7zu %7zu %9.1f%% %9.1f%%\n", folder.c_str(), r.shaders, r.parsed, r.simplified,
                    100.0 * r.parsed / n, 100.0 * r.simplified / n);
    }
    for (const corpus::Outcome& o : all) {
        if (o.simplified()) continue;
        std::string why = o.parsed ? o.failed.begin()->first + ": " + o.failed.begin()->second
                                   : o.errors.substr(0, o.errors.find('\n'));
        std::printf("  failed: %s: %s\n", o.rel.c_str(), why.c_str());
    }

    std::printf("\nlobes per material: as written (closure calls evaluated), canonical, after each target\n");
    std::printf("%-48s %8s %9s", "material", "written", "canonical");
    for (const std::string& t : corpus::targets()) std::printf(" %18s", t.c_str());
    std::printf("\n");
    for (const corpus::NamedMaterial& nm : corpus::named_materials()) {
        corpus::Outcome o = corpus::sweep_one(corpus::corpus_dir() / nm.rel);
        if (!o.parsed) {
            std::printf("%-48s does not load: %s\n", nm.label, o.errors.c_str());
            continue;
        }
        std::printf("%-48s %8zu %9zu", nm.label, o.lobes_written, o.lobes_canonical);
        for (const std::string& t : corpus::targets()) {
            auto it = o.lobes_after.find(t);
            if (it == o.lobes_after.end()) std::printf(" %18s", "failed");
            else std::printf(" %18zu", it->second);
        }
        std::printf("   (%s)\n", nm.rel);
    }
}

int main(int argc, char** argv) {
    bool corpus = false, lobes = false;
    for (int i = 1; i < argc; ++i) {
        if (std::strcmp(argv[i], "--corpus") == 0) corpus = true;
        else if (std::strcmp(argv[i], "--lobes") == 0) lobes = true;
        else {
            std::fprintf(stderr, "usage: bench_lobes [--corpus] [--lobes]\n");
            return 2;
        }
    }
    if (!corpus && !lobes) corpus = lobes = true;
    if (corpus) corpus_figures();
    if (lobes) {
        if (corpus) std::printf("\n");
        lobe_costs();
        bsdf_costs();
        environment_costs();
        hair_renders();
    }
    return 0;
}
