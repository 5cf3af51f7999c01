// bench_rewrite: microseconds per material for the table-driven rewriter, single
// thread, per corpus and per target. Prints, for each:
//   rewrite alone (hot)   rewrite_in_place on a fresh copy of the parsed input (the copy
//                         is not timed; every repetition rewrites from scratch), by the
//                         wall clock (no system call in or just before the timed region),
//                         and in a second loop by the thread's CPU time (which includes
//                         its clock's own system call, a few tenths of a microsecond)
//   copy+rewrite (hot)    rw::rewrite(), which copies the input arena first
//   parse+rewrite+emit    load_shader_file + rewrite + emit_osl
// as the median and p95 over materials of each material's median over repetitions, and
// the ratio to the 1 ms per material of Kettner 2017 (2.6 GHz Core i7). The goal of
// issue 3 is a rewrite-alone median of at most 2 us (>= 500x the paper).
// Ends with the process CPU time and the load average, since the wall-clock medians
// of a shared machine are pessimistic. The rewrite-alone median is also printed in
// cycles of the core clock measured around each target's loops (core_clock.h),
// comparable across days.
//
// Usage: bench_rewrite [--reps N] [--full-reps N] [--limit M] [--no-full] [--target NAME] [--dump FILE]
//                      [--dump-canonical FILE] [--times FILE] [--programs both|compiled|interpreted]
//                      [CORPUS...]
// --programs: the shipped rule sets run their programs compiled to C++ (compiled_rules.h);
// "both" (default) also times the interpreter on the same programs, alternating with the
// compiled run in the same loop, and prints the ratio; the other two run one alone.
// --target runs that target only (default: all three), e.g. under callgrind.
// --dump writes every rewritten material (target, normal form, emitted OSL) to FILE, so
// that two builds can be compared for identical output over the whole corpus.
// --dump-canonical writes every rewritten material as canonical text instead
// (canonical_dump.h): terms by structure, strings by value, constants exactly, so that
// two builds whose arenas order the terms differently can be compared for the same
// material.
// --times writes one line per material and target: target, rewrite-alone median in us,
// path (e.g. to pick the materials around the median for a callgrind run).
// A CORPUS is a directory (every .osl below it) or a manifest file (one path a line,
// relative to the manifest's folder). Default: shaders/manifest.txt and ../shared/corpus.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include <sys/resource.h>
#include <time.h>
#include <sys/wait.h>
#include <unistd.h>

#include "canonical_dump.h"
#include "core_clock.h"
#include "emit/emit_osl.h"
#include "frontend/frontend.h"
#include "rewrite/rewriter.h"
#include "rewrite/rule_set.h"

namespace {

using Clock = std::chrono::steady_clock;
constexpr double kPaperUs = 1000.0;  // Kettner 2017: 1-2 ms per material; the anchor is 1 ms
constexpr double kPaperGhz = 2.6;    // the paper's 2.6 GHz Core i7: 1 ms is 2.6 M cycles
double g_core_ghz = 0;               // this run's core clock (core_clock.h), 0 if unknown
const char* const kTargets[] = {"diffuse", "glossy_diffuse", "metallic_roughness"};

double us_since(Clock::time_point t0) { return std::chrono::duration<double, std::micro>(Clock::now() - t0).count(); }

// This thread's CPU time in microseconds: unlike the wall clock, it does not count the
// time other processes of a loaded machine take the core away.
double thread_cpu_us() {
    timespec t{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
    return double(t.tv_sec) * 1e6 + double(t.tv_nsec) * 1e-3;
}

double percentile(std::vector<double> v, double p) {
    if (v.empty()) return 0;
    std::sort(v.begin(), v.end());
    size_t i = std::min(v.size() - 1, size_t(p * double(v.size() - 1) + 0.5));
    return v[i];
}

// Whether the front-end loads `path` without crashing, tried in a child process so that
// a front-end crash on one corpus file skips that file instead of ending the bench.
bool loads_safely(const std::string& path) {
    pid_t pid = fork();
    if (pid < 0) return true;
    if (pid == 0) {
        cl::SourceManager sm;
        cl::Diagnostics diag(sm);
        auto m = cl::load_shader_file(path, sm, diag);
        _exit(m ? 0 : 1);
    }
    int status = 0;
    waitpid(pid, &status, 0);
    return !WIFSIGNALED(status);
}

// The .osl files of a corpus: a manifest's entries or a directory's files, sorted.
std::vector<std::string> corpus_files(const std::string& corpus) {
    std::vector<std::string> files;
    std::error_code ec;
    if (std::filesystem::is_directory(corpus, ec)) {
        for (auto& e : std::filesystem::recursive_directory_iterator(corpus, ec))
            if (e.is_regular_file() && e.path().extension() == ".osl") files.push_back(e.path().string());
    } else {
        std::ifstream in(corpus);
        std::filesystem::path base = std::filesystem::path(corpus).parent_path();
        for (std::string line; std::getline(in, line);) {
            while (!line.empty() && (line.back() == '\r' || line.back() == ' ')) line.pop_back();
            if (!line.empty() && line[0] != '#') files.push_back((base / line).lexically_normal().string());
        }
    }
    std::sort(files.begin(), files.end());
    return files;
}

struct Input {
    std::string path;
    std::unique_ptr<cl::Material> material;
};

struct Settings {
    int reps = 201;
    int full_reps = 5;
    size_t limit = 0;
    bool full = true;
    std::string dump;   // file for the rewritten materials, empty for none
    std::string canonical;  // file for the canonical dump, empty for none
    std::string times;  // file for the per-material medians, empty for none
    std::string target; // the only target to run, empty for all
    // Which programs run (compiled_rules.h): "both" times the shipped rule sets'
    // compiled programs and, alternating with them in the same loop as the anchor, the
    // interpreter on the same programs; "compiled" or "interpreted" runs one alone (for
    // callgrind, which would otherwise count both).
    std::string programs = "both";
};

std::vector<Input> load_corpus(const std::string& corpus, const Settings& set) {
    std::vector<std::string> files = corpus_files(corpus);
    if (set.limit && files.size() > set.limit) files.resize(set.limit);
    std::vector<Input> inputs;
    size_t failed = 0, crashed = 0;
    for (const std::string& f : files) {
        if (!loads_safely(f)) {
            std::fprintf(stderr, "bench_rewrite: skipped %s: the front-end crashes on it\n", f.c_str());
            ++crashed;
            continue;
        }
        cl::SourceManager sm;
        cl::Diagnostics diag(sm);
        auto m = cl::load_shader_file(f, sm, diag);
        if (!m || m->root == cl::kNoTerm) {
            // Named, with the front-end's first diagnostic, so a file that stops parsing
            // is seen, not only counted.
            std::string why = m ? "it sets no closure" : diag.format_all();
            if (const size_t eol = why.find('\n'); eol != std::string::npos) why.resize(eol);
            std::fprintf(stderr, "bench_rewrite: skipped %s: %s\n", f.c_str(), why.empty() ? "not loaded" : why.c_str());
            ++failed;
            continue;
        }
        inputs.push_back({f, std::move(m)});
    }
    std::printf("\ncorpus %s: %zu materials (%zu files, %zu without a closure or not parsed, %zu crash the front-end)\n",
                corpus.c_str(), inputs.size(), files.size(), failed, crashed);
    return inputs;
}

void print_row(const char* what, const std::vector<double>& per_material) {
    double med = percentile(per_material, 0.5);
    std::printf("    %-22s median %8.2f us   p95 %8.2f us   paper 1 ms / median = %.1fx\n", what, med,
                percentile(per_material, 0.95), kPaperUs / med);
}

// Runs every target over one corpus; returns false if a rewrite or emit failed.
bool bench_corpus(const std::string& corpus, const std::vector<Input>& inputs, const Settings& set, FILE* dump,
                  FILE* canonical, FILE* times) {
    for (const char* name : kTargets) {
        if (!set.target.empty() && set.target != name) continue;
        cl::SourceManager sm;
        cl::Diagnostics diag(sm);
        auto rs = cl::rw::load_rule_set(cl::rw::rules_path_for_target(name), sm, diag);
        if (!rs) {
            diag.print(stderr);
            return false;
        }
        const bool compiled = !rs->compiled.empty();
        if (set.programs == "interpreted") rs->compiled.clear();
        const bool anchor = set.programs == "both" && compiled;
        cl::rw::RuleSet interpreted = *rs;  // the same programs, without their compiled code
        interpreted.compiled.clear();
        // The clock around this target's loops, as the mean of before and after: it
        // drifts within a run as other guests take the host.
        const double ghz_before = g_core_ghz > 0 ? cl::bench::core_ghz() : 0;
        std::vector<double> hot, hot_interp, hot_cpu, hot_copy, full;
        size_t terms = 0;
        cl::rw::RewriteOptions opt;
        std::vector<double> t_hot(size_t(set.reps)), t_interp(size_t(set.reps)), t_cpu(size_t(set.reps)), t_copy(size_t(set.reps)), t_full(size_t(set.full_reps));
        for (const Input& in : inputs) {
            terms += in.material->size();
            // The wall clock and the CPU clock in separate loops: the CPU clock is a system
            // call, and one just before the wall-timed rewrite would charge it the
            // kernel's return-stack refill and the cache lines the call evicts.
            for (int r = 0; r < set.reps; ++r) {
                cl::Material m = *in.material;  // untimed: every repetition rewrites a fresh input
                auto t0 = Clock::now();
                cl::rw::rewrite_in_place(m, *rs, opt);
                t_hot[size_t(r)] = us_since(t0);
                if (!anchor) continue;
                // The anchor alternates with the measured run, so both see the same machine.
                cl::Material mi = *in.material;
                t0 = Clock::now();
                cl::rw::rewrite_in_place(mi, interpreted, opt);
                t_interp[size_t(r)] = us_since(t0);
            }
            for (int r = 0; r < set.reps; ++r) {
                cl::Material m = *in.material;
                double c0 = thread_cpu_us();
                cl::rw::rewrite_in_place(m, *rs, opt);
                t_cpu[size_t(r)] = thread_cpu_us() - c0;
            }
            for (int r = 0; r < set.reps; ++r) {
                auto t0 = Clock::now();
                cl::rw::RewriteResult res = cl::rw::rewrite(*in.material, *rs, opt);
                t_copy[size_t(r)] = us_since(t0);
                if (res.form.state < 0) return false;
            }
            if (dump) {
                cl::rw::RewriteResult res = cl::rw::rewrite(*in.material, *rs, opt);
                std::fprintf(dump, "=== %s -> %s (%s)\n%s", in.path.c_str(), name, res.form.name.c_str(),
                             cl::emit_osl(res.material).c_str());
            }
            if (canonical) {
                cl::rw::RewriteResult res = cl::rw::rewrite(*in.material, *rs, opt);
                std::fprintf(canonical, "=== %s -> %s (%s)\n%s", in.path.c_str(), name, res.form.name.c_str(),
                             cl::bench::canonical_dump(res.material).c_str());
            }
            hot.push_back(percentile(t_hot, 0.5));
            if (anchor) hot_interp.push_back(percentile(t_interp, 0.5));
            if (times) std::fprintf(times, "%s\t%.3f\t%s\n", name, hot.back(), in.path.c_str());
            hot_cpu.push_back(percentile(t_cpu, 0.5));
            hot_copy.push_back(percentile(t_copy, 0.5));
            if (!set.full) continue;
            for (int r = 0; r < set.full_reps; ++r) {
                cl::SourceManager sm2;
                cl::Diagnostics d2(sm2);
                auto t0 = Clock::now();
                auto m = cl::load_shader_file(in.path, sm2, d2);
                cl::rw::RewriteResult res = cl::rw::rewrite(*m, *rs, opt);
                std::string osl = cl::emit_osl(res.material);
                t_full[size_t(r)] = us_since(t0);
                if (osl.empty()) return false;
            }
            full.push_back(percentile(t_full, 0.5));
        }
        std::printf("  %s on %s (%zu rules, %zu materials, mean %.0f terms per input arena; programs %s)\n", name,
                    corpus.c_str(), rs->rules.size(), inputs.size(), double(terms) / double(inputs.size()),
                    rs->compiled.empty() ? (compiled ? "interpreted (--programs)" : "interpreted (no compiled code matches)")
                                         : "compiled in");
        print_row("rewrite alone (hot)", hot);
        if (anchor) {
            print_row("  same, interpreted", hot_interp);
            std::printf("    %-22s interpreted median / compiled median = %.3f (same loop, alternating)\n", "  anchor ratio",
                        percentile(hot_interp, 0.5) / percentile(hot, 0.5));
        }
        if (g_core_ghz > 0) {
            // The same median in cycles of this run's clock, against the paper's 1 ms in
            // cycles of its 2.6 GHz: the machine-independent form of the 500x goal
            // (2 us at 2.6 GHz = 5,200 cycles).
            const double ghz_after = cl::bench::core_ghz(), ghz = 0.5 * (ghz_before + ghz_after);
            double cycles = percentile(hot, 0.5) * 1e-6 * ghz * 1e9;
            std::printf("    %-22s median %8.0f cycles at %.2f GHz (%.2f before, %.2f after)   paper 2.6 M cycles / "
                        "median = %.1fx\n", "  same, in cycles", cycles, ghz, ghz_before, ghz_after,
                        kPaperUs * 1e-6 * kPaperGhz * 1e9 / cycles);
        }
        print_row("  same, thread CPU time", hot_cpu);
        print_row("copy+rewrite (hot)", hot_copy);
        if (set.full) print_row("parse+rewrite+emit", full);
        auto worst = std::max_element(hot.begin(), hot.end()) - hot.begin();
        std::printf("    slowest rewrite: %.2f us  %s\n", hot[size_t(worst)], inputs[size_t(worst)].path.c_str());
    }
    return true;
}

void print_load(const char* when) {
    double load[3] = {0, 0, 0};
    if (getloadavg(load, 3) == 3) std::printf("load average %s: %.2f %.2f %.2f\n", when, load[0], load[1], load[2]);
}

}  // namespace

int main(int argc, char** argv) {
    Settings set;
    std::vector<std::string> corpora;
    for (int i = 1; i < argc; ++i) {
        if (!std::strcmp(argv[i], "--reps") && i + 1 < argc) set.reps = std::max(1, std::atoi(argv[++i]));
        else if (!std::strcmp(argv[i], "--full-reps") && i + 1 < argc) set.full_reps = std::max(1, std::atoi(argv[++i]));
        else if (!std::strcmp(argv[i], "--limit") && i + 1 < argc) set.limit = size_t(std::atol(argv[++i]));
        else if (!std::strcmp(argv[i], "--no-full")) set.full = false;
        else if (!std::strcmp(argv[i], "--dump") && i + 1 < argc) set.dump = argv[++i];
        else if (!std::strcmp(argv[i], "--dump-canonical") && i + 1 < argc) set.canonical = argv[++i];
        else if (!std::strcmp(argv[i], "--times") && i + 1 < argc) set.times = argv[++i];
        else if (!std::strcmp(argv[i], "--target") && i + 1 < argc) set.target = argv[++i];
        else if (!std::strcmp(argv[i], "--programs") && i + 1 < argc) set.programs = argv[++i];
        else if (argv[i][0] == '-') {
            std::fprintf(stderr, "usage: bench_rewrite [--reps N] [--full-reps N] [--limit M] [--no-full] [--target NAME] "
                                 "[--programs both|compiled|interpreted] [--dump FILE] [--dump-canonical FILE] [--times FILE] [CORPUS...]\n");
            return 2;
        } else {
            corpora.push_back(argv[i]);
        }
    }
    if (!set.target.empty() && std::find(std::begin(kTargets), std::end(kTargets), set.target) == std::end(kTargets)) {
        std::fprintf(stderr, "bench_rewrite: unknown target '%s' (diffuse, glossy_diffuse, metallic_roughness)\n",
                     set.target.c_str());
        return 2;
    }
    if (set.programs != "both" && set.programs != "compiled" && set.programs != "interpreted") {
        std::fprintf(stderr, "bench_rewrite: --programs is both, compiled or interpreted, not '%s'\n", set.programs.c_str());
        return 2;
    }
    if (corpora.empty()) corpora = {std::string(CL_SHADERS_DIR) + "/manifest.txt", std::string(CL_SHARED_DIR) + "/corpus"};

    std::printf("bench_rewrite: %d reps (rewrite), %d reps (parse+rewrite+emit), 1 thread; anchor: the paper's %.0f us\n",
                set.reps, set.full_reps, kPaperUs);
    print_load("at start");
    g_core_ghz = cl::bench::core_ghz();
    std::printf("core clock at start: %.2f GHz (dependent adds, best of 7; each target's cycle figure uses the "
                "mean of its own before and after)\n", g_core_ghz);
    std::unique_ptr<FILE, int (*)(FILE*)> dump(nullptr, &std::fclose);
    if (!set.dump.empty() && !(dump = {std::fopen(set.dump.c_str(), "w"), &std::fclose})) {
        std::fprintf(stderr, "bench_rewrite: cannot write %s\n", set.dump.c_str());
        return 2;
    }
    std::unique_ptr<FILE, int (*)(FILE*)> canonical(nullptr, &std::fclose);
    if (!set.canonical.empty() && !(canonical = {std::fopen(set.canonical.c_str(), "w"), &std::fclose})) {
        std::fprintf(stderr, "bench_rewrite: cannot write %s\n", set.canonical.c_str());
        return 2;
    }
    std::unique_ptr<FILE, int (*)(FILE*)> times(nullptr, &std::fclose);
    if (!set.times.empty() && !(times = {std::fopen(set.times.c_str(), "w"), &std::fclose})) {
        std::fprintf(stderr, "bench_rewrite: cannot write %s\n", set.times.c_str());
        return 2;
    }
    auto wall0 = Clock::now();
    for (const std::string& corpus : corpora) {
        std::vector<Input> inputs = load_corpus(corpus, set);
        if (inputs.empty()) {
            std::fprintf(stderr, "bench_rewrite: no materials in %s\n", corpus.c_str());
            return 1;
        }
        if (!bench_corpus(corpus, inputs, set, dump.get(), canonical.get(), times.get())) {
            std::fprintf(stderr, "bench_rewrite: a rewrite or emit failed on %s\n", corpus.c_str());
            return 1;
        }
    }
    rusage ru{};
    getrusage(RUSAGE_SELF, &ru);
    double user = double(ru.ru_utime.tv_sec) + double(ru.ru_utime.tv_usec) * 1e-6;
    double sys = double(ru.ru_stime.tv_sec) + double(ru.ru_stime.tv_usec) * 1e-6;
    std::printf("\nprocess CPU time: user %.2f s, sys %.2f s; wall %.2f s\n", user, sys, us_since(wall0) * 1e-6);
    print_load("at end");
    std::printf("core clock at end: %.2f GHz\n", cl::bench::core_ghz());
    return 0;
}
