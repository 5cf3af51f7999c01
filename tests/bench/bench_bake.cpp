// bench_bake: closure-lod's baker against oiiotool and the I/O floor (issue 4).
//
// The graph: two float EXR inputs (2048^2 RGB, zip, generated here), scaled, added
// and clamped, written as half EXR: clamp(0.7 * A + 0.5 * B, 0, 1).
//   closure-lod  bake() end to end: decode the inputs, evaluate, encode (fresh cache)
//   oiiotool     the same chain: a.exr --mulc 0.7 b.exr --mulc 0.5 --add --clamp -d half
//   I/O floor    OIIO alone: read both inputs, write the half output, nothing else
// once with zip output and once uncompressed; then the compute-only throughput (no
// file I/O, inputs resident, interleaved half output as the baker hands to the
// encoder) for that graph, the fused-loop ceiling for it (the same chain as one hand
// loop over the resident planes), the memory-streaming ceiling (the same planes and
// output, the arithmetic in registers: what memory bandwidth allows), the ratios,
// and 4 octaves of perlin noise mixing two colours. Figures are medians over the runs.
//
// The load average is printed before and after (the machine may be shared).
//
// Usage: bench_bake [runs=5] [threads=2] [size=2048] [all|compute|e2e]
//   compute: only the compute-only figures (quick, for work on the evaluator)
//   e2e: only the end-to-end table (for work on the baker's I/O)
#include <OpenImageIO/imageio.h>
#include <Imath/half.h>
#include <fmt/format.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <ctime>
#include <sys/resource.h>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "bake/baker.h"
#include "bake/half_rows.h"
#include "bake/half_simd.h"
#include "eval/evaluator.h"
#include "eval/texture.h"

namespace fs = std::filesystem;
using namespace cl;
using Clock = std::chrono::steady_clock;

namespace {

struct Timing {
    double wall = 0, cpu = 0;  // medians, seconds
};

double cpu_seconds();

Timing median_seconds(int runs, const std::function<void()>& f) {
    std::vector<double> t, c;
    for (int i = 0; i < runs; ++i) {
        auto a = Clock::now();
        double c0 = cpu_seconds();
        f();
        t.push_back(std::chrono::duration<double>(Clock::now() - a).count());
        c.push_back(cpu_seconds() - c0);
    }
    std::sort(t.begin(), t.end());
    std::sort(c.begin(), c.end());
    return {t[t.size() / 2], c[c.size() / 2]};
}

void write_input(const std::string& path, int size, uint32_t seed) {
    std::vector<float> px(size_t(size) * size * 3);
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> noise(-0.05f, 0.05f);
    for (int y = 0; y < size; ++y)
        for (int x = 0; x < size; ++x)
            for (int c = 0; c < 3; ++c)
                px[(size_t(y) * size + x) * 3 + c] =
                    0.5f + 0.4f * std::sin(0.01f * float(x * (c + 1)) + 0.02f * float(y) + float(seed)) + noise(rng);
    auto out = OIIO::ImageOutput::create(path);
    OIIO::ImageSpec spec(size, size, 3, OIIO::TypeDesc::FLOAT);
    spec.attribute("compression", "zip");
    if (!out || !out->open(path, spec) || !out->write_image(OIIO::TypeDesc::FLOAT, px.data()) || !out->close()) {
        fmt::print(stderr, "bench_bake: cannot write {}\n", path);
        std::exit(1);
    }
}

// The I/O floor: decode both inputs, write the output (prepared beforehand, already
// half: the floor does not even convert), nothing else. The input buffers are
// allocated without zeroing, as closure-lod's resident planes are, so that both
// sides pay the same for memory.
void io_floor(const std::string& a, const std::string& b, const std::string& out, int size, const char* comp,
              const std::vector<Imath::half>& result) {
    const size_t n = size_t(size) * size * 3;
    std::unique_ptr<float[]> pa(new float[n]), pb(new float[n]);
    for (auto [path, buf] : {std::pair{&a, pa.get()}, std::pair{&b, pb.get()}}) {
        auto in = OIIO::ImageInput::open(*path);
        in->read_image(0, 0, 0, 3, OIIO::TypeDesc::FLOAT, buf);
    }
    auto o = OIIO::ImageOutput::create(out);
    OIIO::ImageSpec spec(size, size, 3, OIIO::TypeDesc::HALF);
    spec.attribute("compression", comp);
    o->open(out, spec);
    o->write_image(OIIO::TypeDesc::HALF, result.data());
    o->close();
}

// The expected output, computed directly (also checks closure-lod's file).
std::vector<Imath::half> expected(const std::string& a, const std::string& b, int size) {
    std::vector<float> pa(size_t(size) * size * 3), pb(pa.size());
    OIIO::ImageInput::open(a)->read_image(0, 0, 0, 3, OIIO::TypeDesc::FLOAT, pa.data());
    OIIO::ImageInput::open(b)->read_image(0, 0, 0, 3, OIIO::TypeDesc::FLOAT, pb.data());
    std::vector<Imath::half> h(pa.size());
    for (size_t i = 0; i < pa.size(); ++i) h[i] = Imath::half(std::clamp(0.7f * pa[i] + 0.5f * pb[i], 0.0f, 1.0f));
    return h;
}

std::string load_average() {
    std::ifstream f("/proc/loadavg");
    std::string a, b, c;
    f >> a >> b >> c;
    return a.empty() ? "n/a" : a + " " + b + " " + c;
}

// Process CPU seconds (all threads): on a shared machine, wall time also counts
// other people's work, CPU time does not.
double cpu_seconds() {
    double t = 0;
    for (int who : {RUSAGE_SELF, RUSAGE_CHILDREN}) {
        rusage r{};
        getrusage(who, &r);
        t += double(r.ru_utime.tv_sec + r.ru_stime.tv_sec) + 1e-6 * double(r.ru_utime.tv_usec + r.ru_stime.tv_usec);
    }
    return t;
}

struct Graph {
    Material m;
    TermId root = kNoTerm;
};

Graph simple_graph(const std::string& a, const std::string& b) {
    Graph g;
    Material& m = g.m;
    TermId u = m.global(GlobalId::u), v = m.global(GlobalId::v);
    TermId ta = m.call(Fn::Texture, Type::Color, {m.const_string(a), u, v});
    TermId tb = m.call(Fn::Texture, Type::Color, {m.const_string(b), u, v});
    TermId s = m.apply(Fn::Add, {m.apply(Fn::Mul, {ta, m.const_float(0.7f)}), m.apply(Fn::Mul, {tb, m.const_float(0.5f)})});
    g.root = m.apply(Fn::Clamp, {s, m.const_float(0.0f), m.const_float(1.0f)});
    return g;
}

Graph perlin_graph() {
    Graph g;
    Material& m = g.m;
    TermId u = m.global(GlobalId::u), v = m.global(GlobalId::v);
    TermId sum = m.const_float(0.0f);
    for (int o = 0; o < 4; ++o) {
        float f = 4.0f * float(1 << o), amp = 1.0f / float(1 << o);
        TermId n = m.call(Fn::Noise, Type::Float, {m.const_string("perlin"), m.apply(Fn::Mul, {u, m.const_float(f)}),
                                                   m.apply(Fn::Mul, {v, m.const_float(f)})});
        sum = m.apply(Fn::Add, {sum, m.apply(Fn::Mul, {n, m.const_float(amp)})});
    }
    TermId t = m.apply(Fn::Clamp, {m.apply(Fn::Add, {m.apply(Fn::Mul, {sum, m.const_float(0.5f)}), m.const_float(0.5f)}),
                                   m.const_float(0.0f), m.const_float(1.0f)});
    g.root = m.call(Fn::Mix, Type::Color, {m.const_color(0.8f, 0.3f, 0.1f), m.const_color(0.1f, 0.4f, 0.9f), t});
    return g;
}

double thread_cpu_seconds() {
    timespec ts{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return double(ts.tv_sec) + 1e-9 * double(ts.tv_nsec);
}

// CPU seconds the workers spent inside compute_only's row loop: the process CPU time
// also counts TBB's idle spinning, which on a short job is a large share.
std::atomic<double> g_work_cpu{0};

// Evaluates root over the size^2 texel grid into an interleaved half RGB buffer, rows
// in parallel: what the baker does between decode and encode.
void compute_only(const eval::Program& p, int size, std::vector<uint16_t>& out) {
    struct Row {
        eval::Evaluator ev;
        std::vector<float> u, v, r, g, b;
    };
    tbb::enumerable_thread_specific<Row> rows;
    out.resize(size_t(size) * size * 3);
    tbb::parallel_for(tbb::blocked_range<int>(0, size, 4), [&](const tbb::blocked_range<int>& rr) {
        const double c0 = thread_cpu_seconds();
        Row& w = rows.local();
        w.u.resize(size), w.v.resize(size), w.r.resize(size), w.g.resize(size), w.b.resize(size);
        for (int x = 0; x < size; ++x) w.u[x] = eval::texel_center(x, size);
        for (int y = rr.begin(); y < rr.end(); ++y) {
            std::fill(w.v.begin(), w.v.end(), eval::texel_center(y, size));
            eval::Inputs in;
            in.n = size_t(size), in.u = w.u.data(), in.v = w.v.data();
            float* o[1][3] = {{w.r.data(), w.g.data(), w.b.data()}};
            w.ev.run(p, in, std::span<float* const[3]>(o, 1));
            const float* planes[3] = {w.r.data(), w.g.data(), w.b.data()};
            bake::planes_to_half(planes, 3, size_t(size), out.data() + size_t(y) * size * 3);
        }
        g_work_cpu.fetch_add(thread_cpu_seconds() - c0);
    });
}

// The fused-loop ceiling for the texture graph: the same rows, the resident input
// planes read directly, the whole chain written by hand in one loop per chunk of
// kChunk texels, the same half conversion. No interpreter, no checks.
void ceiling(const eval::TextureCache::Planes& a, const eval::TextureCache::Planes& b, int size,
             std::vector<uint16_t>& out) {
    constexpr int kChunk = 512;
    out.resize(size_t(size) * size * 3);
    tbb::parallel_for(tbb::blocked_range<int>(0, size, 4), [&](const tbb::blocked_range<int>& rr) {
        const double c0 = thread_cpu_seconds();
        alignas(64) float tmp[3][kChunk];
        for (int y = rr.begin(); y < rr.end(); ++y) {
            for (int x0 = 0; x0 < size; x0 += kChunk) {
                const int n = std::min(kChunk, size - x0);
                const size_t off = size_t(y) * size_t(size) + size_t(x0);
                for (int c = 0; c < 3; ++c) {
                    const float* __restrict pa = a.plane[c] + off;
                    const float* __restrict pb = b.plane[c] + off;
                    float* __restrict t = tmp[c];
                    for (int i = 0; i < n; ++i) t[i] = std::min(std::max(0.7f * pa[i] + 0.5f * pb[i], 0.0f), 1.0f);
                }
                const float* planes[3] = {tmp[0], tmp[1], tmp[2]};
                bake::planes_to_half(planes, 3, size_t(n), out.data() + off * 3);
            }
        }
        g_work_cpu.fetch_add(thread_cpu_seconds() - c0);
    });
}

// The memory-streaming ceiling for the texture graph: the same resident planes and
// the same interleaved half output, and nothing but the arithmetic, eight texels per
// step in registers (no temporaries, no texel addressing, no checks). Multiply and
// add stay separate (no FMA) so that its bits are the evaluator's and can be
// compared. On a machine whose memory bandwidth binds, no evaluator can beat it.
[[gnu::target("avx2,f16c")]] inline __m256 streaming_channel(const float* pa, const float* pb) {
    const __m256 s = _mm256_add_ps(_mm256_mul_ps(_mm256_loadu_ps(pa), _mm256_set1_ps(0.7f)),
                                   _mm256_mul_ps(_mm256_loadu_ps(pb), _mm256_set1_ps(0.5f)));
    return _mm256_min_ps(_mm256_max_ps(s, _mm256_setzero_ps()), _mm256_set1_ps(1.0f));
}

[[gnu::target("avx2,f16c")]] void streaming_rows(const eval::TextureCache::Planes& a,
                                                 const eval::TextureCache::Planes& b, int size, int y0, int y1,
                                                 uint16_t* out) {
    for (int y = y0; y < y1; ++y) {
        const size_t row = size_t(y) * size_t(size);
        int x = 0;
        for (; x + 8 <= size; x += 8) {
            const size_t i = row + size_t(x);
            bake::simd::store_rgb8(streaming_channel(a.plane[0] + i, b.plane[0] + i),
                                   streaming_channel(a.plane[1] + i, b.plane[1] + i),
                                   streaming_channel(a.plane[2] + i, b.plane[2] + i), out + i * 3);
        }
        for (; x < size; ++x)  // a row that is not a multiple of 8 texels
            for (int c = 0; c < 3; ++c) {
                const size_t i = row + size_t(x);
                out[i * 3 + size_t(c)] =
                    bake::float_to_half_clamped(std::min(std::max(0.7f * a.plane[c][i] + 0.5f * b.plane[c][i], 0.0f), 1.0f));
            }
    }
}

void streaming(const eval::TextureCache::Planes& a, const eval::TextureCache::Planes& b, int size,
               std::vector<uint16_t>& out) {
    out.resize(size_t(size) * size * 3);
    tbb::parallel_for(tbb::blocked_range<int>(0, size, 4), [&](const tbb::blocked_range<int>& rr) {
        const double c0 = thread_cpu_seconds();
        streaming_rows(a, b, size, rr.begin(), rr.end(), out.data());
        g_work_cpu.fetch_add(thread_cpu_seconds() - c0);
    });
}

}  // namespace

int main(int argc, char** argv) {
    const int runs = argc > 1 ? std::max(1, std::atoi(argv[1])) : 5;
    const int threads = argc > 2 ? std::max(1, std::atoi(argv[2])) : 2;
    const int size = argc > 3 ? std::max(16, std::atoi(argv[3])) : 2048;
    const std::string mode = argc > 4 ? argv[4] : "all";
    const bool compute_only_mode = mode == "compute", e2e_only_mode = mode == "e2e";
    tbb::global_control gc(tbb::global_control::max_allowed_parallelism, size_t(threads));
    OIIO::attribute("threads", threads);
    OIIO::attribute("exr_threads", threads);

    fs::path dir = fs::temp_directory_path() / ("cl_bench_bake_" + std::to_string(::getpid()));
    fs::create_directories(dir);
    const std::string a = (dir / "a.exr").string(), b = (dir / "b.exr").string();
    write_input(a, size, 1);
    write_input(b, size, 2);
    const double mpix = double(size) * size / 1e6;
    fmt::print("bench_bake: inputs 2 x {0}x{0} float RGB EXR (zip), output half RGB, {1} threads, median of {2} runs\n",
               size, threads, runs);
    fmt::print("graph: clamp(0.7 * texture(a.exr, u, v) + 0.5 * texture(b.exr, u, v), 0, 1)\n");
    fmt::print("load average (1, 5, 15 min) at start: {}\n\n", load_average());
    const std::vector<Imath::half> result = expected(a, b, size);
    fmt::print("Mpx/s by wall clock; in brackets by CPU time x threads (the machine is shared: wall time\n"
               "also counts other processes, CPU time does not).\n");
    fmt::print("{:<6} {:>20} {:>20} {:>20} {:>16} {:>16}\n", "output", "I/O floor", "closure-lod", "oiiotool",
               "cl/floor", "oiiotool/cl");
    auto fig = [&](Timing t) { return fmt::format("{:7.1f} [{:7.1f}]", mpix / t.wall, mpix * threads / t.cpu); };
    auto ratio = [&](Timing x, Timing y) { return fmt::format("{:5.2f} [{:5.2f}]", x.wall / y.wall, x.cpu / y.cpu); };

    const bool have_oiiotool = std::system("oiiotool --version > /dev/null 2>&1") == 0;
    for (const char* comp : {"zip", "none"}) {
        if (compute_only_mode) break;
        const std::string out_floor = (dir / fmt::format("floor_{}.exr", comp)).string();
        Timing t_floor = median_seconds(runs, [&] { io_floor(a, b, out_floor, size, comp, result); });
        std::string cl_out;
        Timing t_cl = median_seconds(runs, [&] {
            Graph g = simple_graph(a, b);
            eval::TextureCache cache;  // fresh: the decode is part of every run
            bake::BakeOptions o;
            o.out_dir = dir.string();
            o.material_name = std::string("cl_") + comp;
            o.resolution = size;
            o.progress = false;
            o.format = bake::PixelFormat::Half;
            bake::compression_from_name(comp, o.compression);
            o.compile.textures = &cache;
            o.compile.texture_roots = {dir.string()};
            bake::BakeTarget t;
            t.term = g.root, t.name = "out";
            cl_out = bake::bake(g.m, {t}, o).summary.textures.at(0).path;
        });
        // The bake must be the same image as the direct computation.
        {
            std::vector<Imath::half> got(result.size());
            OIIO::ImageInput::open(cl_out)->read_image(0, 0, 0, 3, OIIO::TypeDesc::HALF, got.data());
            size_t diff = 0;
            for (size_t i = 0; i < got.size(); ++i) diff += got[i].bits() != result[i].bits();
            if (diff) fmt::print(stderr, "bench_bake: closure-lod output differs from the reference in {} values\n", diff);
        }
        Timing t_oiio;
        if (have_oiiotool) {
            std::string cmd = fmt::format(
                "oiiotool --threads {} {} --mulc 0.7 {} --mulc 0.5 --add --clamp:min=0:max=1 -d half "
                "--compression {} -o {} > /dev/null 2>&1",
                threads, a, b, comp, (dir / fmt::format("oiio_{}.exr", comp)).string());
            t_oiio = median_seconds(runs, [&] {
                if (std::system(cmd.c_str()) != 0) fmt::print(stderr, "oiiotool failed: {}\n", cmd);
            });
        }
        fmt::print("{:<6} {:>20} {:>20} {:>20} {:>16} {:>16}\n", comp, fig(t_floor), fig(t_cl),
                   have_oiiotool ? fig(t_oiio) : "n/a", ratio(t_cl, t_floor), have_oiiotool ? ratio(t_oiio, t_cl) : "n/a");
    }
    fmt::print("  goal: cl/floor <= 1.2 (about 2x oiiotool with zip, 3x uncompressed)\n\n");

    if (e2e_only_mode) {
        fmt::print("load average at end: {}\n", load_average());
        fs::remove_all(dir);
        return 0;
    }
    // Compute only: inputs resident (a warm-up run loads them), no file output. In
    // braces: by the workers' own CPU time x threads (median of runs), the figure an
    // idle machine would show by wall clock.
    fmt::print("\ncompute only: wall [process CPU] {{worker CPU}}\n");
    std::vector<double> work;
    auto work_fig = [&](const Timing&) {
        std::sort(work.begin(), work.end());
        double w = work.empty() ? 0 : work[work.size() / 2];
        work.clear();
        return fmt::format("{:7.1f}", w > 0 ? mpix * threads / w : 0.0);
    };
    auto timed = [&](const std::function<void()>& f) {
        return [&work, f] {
            g_work_cpu = 0;
            f();
            work.push_back(g_work_cpu.load());
        };
    };
    std::vector<uint16_t> buf, ceil_buf;
    {
        Graph g = simple_graph(a, b);
        eval::TextureCache cache;
        eval::CompileOptions co;
        co.textures = &cache;
        co.texture_roots = {dir.string()};
        std::vector<TermId> roots = {g.root};
        eval::Program p = eval::Program::compile(g.m, roots, co);
        compute_only(p, size, buf);
        Timing t = median_seconds(runs, timed([&] { compute_only(p, size, buf); }));
        const std::string w_cl = work_fig(t);
        const size_t direct = cache.direct_lanes(), filtered = cache.filtered_lanes();
        const eval::TextureCache::Planes pa = cache.level0(cache.open(a), nullptr), pb = cache.level0(cache.open(b), nullptr);
        ceiling(pa, pb, size, ceil_buf);
        Timing tc = median_seconds(runs, timed([&] { ceiling(pa, pb, size, ceil_buf); }));
        const std::string w_ceil = work_fig(tc);
        if (ceil_buf != buf) fmt::print(stderr, "bench_bake: the evaluator's compute-only output differs from the ceiling loop\n");
        std::string stream_line = "n/a (no AVX2/F16C)";
        double r_wall = 0, r_cpu = 0;
        if (bake::have_f16c() && __builtin_cpu_supports("avx2")) {
            std::vector<uint16_t> stream_buf;
            streaming(pa, pb, size, stream_buf);
            Timing ts = median_seconds(runs, timed([&] { streaming(pa, pb, size, stream_buf); }));
            const std::string w_stream = work_fig(ts);
            if (stream_buf != buf)
                fmt::print(stderr, "bench_bake: the evaluator's compute-only output differs from the streaming loop\n");
            stream_line = fmt::format("{} {{{}}}", fig(ts), w_stream);
            r_wall = ts.wall / t.wall, r_cpu = std::stod(w_cl) / std::max(1e-9, std::stod(w_stream));
        }
        const double bytes = double(size) * size * (2 * 3 * 4 + 3 * 2);  // per pass: 6 float planes in, half RGB out
        fmt::print("compute only, texture graph:                      {} {{{}}}  Mpx/s  (direct texel lanes {:.0f}%)\n",
                   fig(t), w_cl, 100.0 * double(direct) / double(std::max<size_t>(1, direct + filtered)));
        fmt::print("fused-loop ceiling, texture graph (hand loop):    {} {{{}}}  Mpx/s\n", fig(tc), w_ceil);
        fmt::print("memory-streaming ceiling (registers only):        {}  Mpx/s  ({:.0f} bytes/texel)\n", stream_line,
                   bytes / (double(size) * size));
        fmt::print("  evaluator / hand loop:  {:.2f} by wall, {:.2f} by worker CPU\n", tc.wall / t.wall,
                   std::stod(w_cl) / std::max(1e-9, std::stod(w_ceil)));
        fmt::print("  evaluator / streaming:  {:.2f} by wall, {:.2f} by worker CPU\n", r_wall, r_cpu);
        // The goal is absolute (600 Mpx/s, half of a 1.2 Gpx/s fused-loop
        // ceiling); where memory bandwidth caps even the streaming loop below that,
        // the ratio to the measured ceiling is the figure that can be compared.
        fmt::print("  goal (issue): >= 600 Mpx/s; evaluator {:.1f} Mpx/s by worker CPU = {:.2f} of it\n",
                   std::stod(w_cl), std::stod(w_cl) / 600.0);
        fmt::print("  goal (measured ceiling): evaluator / streaming {:.2f} by worker CPU, against the issue's\n"
                   "    >= 0.5 of the ceiling (streaming is memory-bound here: no evaluator can pass it)\n",
                   r_cpu);
    }
    {
        Graph g = perlin_graph();
        std::vector<TermId> roots = {g.root};
        eval::Program p = eval::Program::compile(g.m, roots);
        Timing t = median_seconds(runs, timed([&] { compute_only(p, size, buf); }));
        fmt::print("compute only, 4-octave perlin mixing two colours: {} {{{}}}  Mpx/s\n", fig(t), work_fig(t));
    }
    fmt::print("load average at end: {}\n", load_average());
    fs::remove_all(dir);
    return 0;
}
