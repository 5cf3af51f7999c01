// Render throughput on the reference scenes: samples/s and rays/s with 1 and 2 threads
// (median of runs), the ratio to two anchors measured in the same run on the same scene
// and thread count (render_anchors.h: raw Embree on incoherent single rays, and a minimal
// diffuse path tracer of 3 segments; the issue's fixed 26 M rays/s and 9 M paths/s on 2
// threads are printed as context only), and
// the time our tracer would need at each case's spp against Mitsuba 3's recorded time
// (and their ratio), and a hash of the image: it must be the same for 1 and 2 threads.
// Each case is rendered once more on 2 threads ray by ray (RenderOptions::ray_by_ray,
// the loop before pixel blocks traced as packets): its CPU time against the packet
// loop's is the speed-up, and its image must equal the packet loop's.
//   bench_render [--spp N] [--runs R] [--case NAME]...
// CPU seconds are printed next to wall seconds: on a shared machine wall time includes
// waiting for the cores, and the CPU-based rate is the one to compare.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <fstream>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include <fmt/format.h>

#include "render/agreement.h"
#include "render/material_loader.h"
#include "render/renderer.h"
#include "render_anchors.h"

using namespace cl;

namespace {

// The issue's figures for this machine (2 threads), printed next to the measured anchors.
constexpr double kIssueEmbreeRaysPerSec = 26e6;  // raw Embree, incoherent single rays
constexpr double kIssueMinimalPathsPerSec = 9e6;  // minimal diffuse path tracer, 3 segments
// The minimal tracer's samples per pixel: enough to take ~0.1 s per run, small next to the renders.
constexpr int kAnchorSpp = 4;

using bench::process_cpu_seconds;

// Median over runs of an anchor rate.
template <class F>
bench::AnchorRate median_anchor(int runs, F&& measure) {
    std::vector<bench::AnchorRate> rs;
    for (int r = 0; r < runs; ++r) rs.push_back(measure());
    std::sort(rs.begin(), rs.end(),
              [](const bench::AnchorRate& a, const bench::AnchorRate& b) { return a.per_cpu_second < b.per_cpu_second; });
    return rs[rs.size() / 2];
}

// The 1, 5 and 15 minute load averages, to judge how loaded the machine was.
std::string load_average() {
    std::ifstream in("/proc/loadavg");
    std::string a, b, c;
    in >> a >> b >> c;
    return a + " " + b + " " + c;
}

struct Measure {
    double wall = 0, cpu = 0, samples = 0, rays = 0;
    size_t hash = 0;  // of the image's bytes
};

size_t image_hash(const render::ImageRgb& img) {
    return std::hash<std::string_view>{}(
        std::string_view(reinterpret_cast<const char*>(img.data.data()), img.data.size() * sizeof(float)));
}

Measure median_run(const render::World& world, int spp, int threads, int runs, bool ray_by_ray = false) {
    std::vector<Measure> ms;
    for (int r = 0; r < runs; ++r) {
        render::RenderOptions opt;
        opt.spp = spp;
        opt.threads = threads;
        opt.seed = 0;  // the same image every run, so its hash can be compared across thread counts
        opt.progress = false;
        opt.ray_by_ray = ray_by_ray;
        render::RenderStats st;
        double c0 = process_cpu_seconds();
        render::ImageRgb img = render::render(world, opt, &st);
        ms.push_back({st.seconds, process_cpu_seconds() - c0, double(st.samples), double(st.rays), image_hash(img)});
    }
    std::sort(ms.begin(), ms.end(), [](const Measure& a, const Measure& b) { return a.wall < b.wall; });
    return ms[ms.size() / 2];
}

}  // namespace

int main(int argc, char** argv) {
    int spp = 16, runs = 3;
    std::vector<std::string> cases;
    for (int i = 1; i < argc; ++i) {
        if (!std::strcmp(argv[i], "--spp") && i + 1 < argc) spp = std::atoi(argv[++i]);
        else if (!std::strcmp(argv[i], "--runs") && i + 1 < argc) runs = std::atoi(argv[++i]);
        else if (!std::strcmp(argv[i], "--case") && i + 1 < argc) cases.push_back(argv[++i]);
        else {
            std::fprintf(stderr, "usage: bench_render [--spp N] [--runs R] [--case NAME]...\n");
            return 2;
        }
    }
    if (cases.empty())
        cases = {"furnace_diffuse_0p5", "const_textured_sphere", "uv_quad_quadrants", "env_diffuse_color",
                 "env_gold_ggx_0p05",   "env_gold_ggx_0p3",      "env_gold_ggx_0p7",  "env_gold_smooth",
                 "env_mirror",          "env_glass_ggx_0p3",     "env_glass_smooth",  "env_direct_view",
                 "area_diffuse_ground", "area_gold_ggx_0p3_ground", "diffuse3"};
    const std::string ref_dir = std::string(CL_SHARED_DIR) + "/reference";
    const std::string scene_dir = std::string(CL_SOURCE_DIR) + "/tests/reference";
    std::printf("median of %d runs, %d spp, 256x256 unless noted; load average at start: %s\n", runs, spp,
                load_average().c_str());
    std::printf("%-26s %3s %8s %8s %10s %10s %10s %10s %8s %8s %12s %12s %9s %18s\n", "scene", "thr", "wall s", "cpu s",
                "Msamp/s", "Mrays/s", "Msamp/cpu", "Mrays/cpu", "vsEmbree", "vsMinPT", "t@ref spp", "Mitsuba s",
                "ours/Mts", "image hash");
    std::vector<std::string> packet_lines, anchor_lines;
    bool all_same = true;
    for (const std::string& name : cases) {
        // "diffuse3": the furnace scene cut to 3 segments, the minimal path tracer's workload.
        bool diffuse3 = name == "diffuse3";
        std::string file = diffuse3 ? "furnace_diffuse_0p5" : name;
        SourceManager sm;
        Diagnostics diag(sm);
        auto scene = render::load_scene(scene_dir + "/" + file + ".json", render::load_material_with_frontend, sm, diag);
        if (!scene) {
            diag.print(stderr);
            return 1;
        }
        if (diffuse3) scene->integrator.max_depth = 3;
        render::ReferenceCase ref;
        std::string err;
        bool have_ref = render::load_reference_case(ref_dir, file, ref, err);
        render::World world(*scene, eval::CompileOptions{});
        size_t first_hash = 0;
        double packet_cpu = 0;
        const bench::IncoherentRays incoherent = bench::record_incoherent_rays(world);
        for (int threads : {1, 2}) {
            // The anchors on this scene and thread count, just before our render.
            bench::AnchorRate embree =
                median_anchor(runs, [&] { return bench::raw_embree_rate(world, incoherent, threads); });
            bench::AnchorRate minimal =
                median_anchor(runs, [&] { return bench::minimal_path_rate(world, threads, kAnchorSpp); });
            Measure m = median_run(world, spp, threads, runs);
            // Idle-machine rates: per CPU-second times the threads that would run.
            double sps = m.samples / m.wall, rps = m.rays / m.wall;
            double sps_cpu = m.samples / m.cpu * threads, rps_cpu = m.rays / m.cpu * threads;
            double t_ref = have_ref && !diffuse3 ? m.samples / sps_cpu * double(ref.spp) / spp : 0;
            double t_mts = have_ref && !diffuse3 ? ref.reference_seconds : 0.0;
            if (threads == 1) first_hash = m.hash;
            packet_cpu = m.cpu;
            bool same = m.hash == first_hash;
            all_same = all_same && same;
            // A scene with no geometry has no Embree anchor: no ratio to print.
            const std::string vs_embree =
                embree.per_cpu_second > 0 ? fmt::format("{:8.3f}", rps_cpu / embree.per_cpu_second) : "     n/a";
            std::printf("%-26s %3d %8.2f %8.2f %10.3f %10.3f %10.3f %10.3f %s %8.3f %12.1f %12.1f %9.2f %016zx%s\n",
                        name.c_str(), threads, m.wall, m.cpu, sps * 1e-6, rps * 1e-6, sps_cpu * 1e-6, rps_cpu * 1e-6,
                        vs_embree.c_str(),
                        sps_cpu / minimal.per_cpu_second, t_ref, t_mts,
                        t_mts > 0 ? t_ref / t_mts : 0.0, m.hash, same ? "" : " DIFFERS");
            std::fflush(stdout);
            anchor_lines.push_back(fmt::format("{:<26} {:>3} {:>12.3f} {:>12.3f} {:>10.3f} {:>10.3f}", name, threads,
                                               embree.per_cpu_second * 1e-6, minimal.per_cpu_second * 1e-6,
                                               rps_cpu / kIssueEmbreeRaysPerSec, sps_cpu / kIssueMinimalPathsPerSec));
        }
        Measure r = median_run(world, spp, 2, runs, true);
        bool same = r.hash == first_hash;
        all_same = all_same && same;
        packet_lines.push_back(fmt::format("{:<26} {:>10.2f} {:>10.2f} {:>8.2f} {:>10}", name, r.cpu, packet_cpu,
                                           r.cpu / packet_cpu, same ? "yes" : "NO"));
    }
    std::printf("\nray by ray (2 threads) against pixel blocks as packets, same binary and run:\n");
    std::printf("%-26s %10s %10s %8s %10s\n", "scene", "rbr cpu s", "pkt cpu s", "speed-up", "same image");
    for (const std::string& line : packet_lines) std::printf("%s\n", line.c_str());
    std::printf("\nanchors measured on each scene in the same run (per CPU-second x threads; 0: no geometry), and our\n"
                "ratio to the issue's fixed figures (26 M rays/s raw Embree, 9 M paths/s minimal tracer, 2 threads):\n");
    std::printf("%-26s %3s %12s %12s %10s %10s\n", "scene", "thr", "Embree Mray", "minPT Mpath", "vs26M", "vs9M");
    for (const std::string& line : anchor_lines) std::printf("%s\n", line.c_str());
    std::printf("load average at end: %s\n", load_average().c_str());
    std::printf("images bit-identical for 1 and 2 threads and ray by ray: %s\n", all_same ? "yes" : "NO");
    std::printf("M*/cpu = per CPU-second x threads (the rate on an otherwise idle machine);\n"
                "vsEmbree = (Mrays/cpu) / raw Embree incoherent single rays (same scene, threads and run);\n"
                "vsMinPT = (Msamp/cpu) / minimal diffuse 3-segment path tracer (same scene, threads and run;\n"
                "a like-for-like workload only for diffuse3);\n"
                "t@ref spp = idle-machine time extrapolated to the case's spp, to compare with Mitsuba's;\n"
                "ours/Mts = t@ref spp / Mitsuba s (below 1: faster than Mitsuba; Mitsuba ran on 2 threads, so the\n"
                "2-thread row is the comparison).\n");
    return all_same ? 0 : 1;
}
