// bench_rewrite: microseconds per material for the table-driven rewriter, single
// thread, over the corpus (shaders/ and ../shared/corpus). Prints, per target:
//   rewrite (hot)        rewrite_in_place on a fresh copy (the copy is not timed)
//   copy+rewrite (hot)   rw::rewrite(), which copies the input arena first
//   parse+rewrite+emit   load_shader_file + rewrite + emit_osl, cold file cache aside
// as the median and p95 over materials of each material's median over repetitions,
// and the ratio to the 1 ms per material of Kettner 2017 (2.6 GHz Core i7).
// Usage: bench_rewrite [--reps N] [--limit M] [DIR...]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include <sys/wait.h>
#include <unistd.h>

#include "emit/emit_osl.h"
#include "frontend/frontend.h"
#include "rewrite/rewriter.h"
#include "rewrite/rule_set.h"

namespace {

using Clock = std::chrono::steady_clock;

double us_since(Clock::time_point t0) {
    return std::chrono::duration<double, std::micro>(Clock::now() - t0).count();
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

struct Input {
    std::string path;
    std::unique_ptr<cl::Material> material;
};

}  // namespace

int main(int argc, char** argv) {
    int reps = 201;
    size_t limit = 0;
    std::vector<std::string> dirs;
    for (int i = 1; i < argc; ++i) {
        if (!std::strcmp(argv[i], "--reps") && i + 1 < argc) reps = std::max(1, std::atoi(argv[++i]));
        else if (!std::strcmp(argv[i], "--limit") && i + 1 < argc) limit = size_t(std::atol(argv[++i]));
        else dirs.push_back(argv[i]);
    }
    if (dirs.empty()) dirs = {CL_SHADERS_DIR, std::string(CL_SHARED_DIR) + "/corpus"};

    std::vector<std::string> files;
    for (const std::string& d : dirs) {
        std::error_code ec;
        if (!std::filesystem::is_directory(d, ec)) continue;
        for (auto& e : std::filesystem::recursive_directory_iterator(d, ec))
            if (e.is_regular_file() && e.path().extension() == ".osl") files.push_back(e.path().string());
    }
    std::sort(files.begin(), files.end());
    if (limit && files.size() > limit) files.resize(limit);

    std::vector<Input> inputs;
    size_t failed = 0;
    size_t crashed = 0;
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
            ++failed;
            continue;
        }
        inputs.push_back({f, std::move(m)});
    }
    std::printf("bench_rewrite: %zu materials (%zu files, %zu without a closure or not parsed, %zu crash the front-end), "
                "%d reps, 1 thread\n",
                inputs.size(), files.size(), failed, crashed, reps);
    if (inputs.empty()) return 1;

    for (const char* name : {"diffuse", "glossy_diffuse", "metallic_roughness"}) {
        cl::SourceManager sm;
        cl::Diagnostics diag(sm);
        auto rs = cl::rw::load_rule_set(cl::rw::rules_path_for_target(name), sm, diag);
        if (!rs) {
            diag.print(stderr);
            return 1;
        }
        std::vector<double> hot, hot_copy, full;
        size_t terms = 0;
        for (const Input& in : inputs) {
            terms += in.material->size();
            std::vector<double> t_hot, t_copy;
            cl::rw::RewriteOptions opt;
            for (int r = 0; r < reps; ++r) {
                cl::Material m = *in.material;  // untimed: rewrite_in_place needs a fresh input
                auto t0 = Clock::now();
                cl::rw::rewrite_in_place(m, *rs, opt);
                t_hot.push_back(us_since(t0));
            }
            for (int r = 0; r < reps; ++r) {
                auto t0 = Clock::now();
                cl::rw::RewriteResult res = cl::rw::rewrite(*in.material, *rs, opt);
                t_copy.push_back(us_since(t0));
                if (res.form.state < 0) return 1;
            }
            hot.push_back(percentile(t_hot, 0.5));
            hot_copy.push_back(percentile(t_copy, 0.5));
            std::vector<double> t_full;
            for (int r = 0; r < 5; ++r) {
                cl::SourceManager sm2;
                cl::Diagnostics d2(sm2);
                auto t0 = Clock::now();
                auto m = cl::load_shader_file(in.path, sm2, d2);
                cl::rw::RewriteResult res = cl::rw::rewrite(*m, *rs, opt);
                std::string osl = cl::emit_osl(res.material);
                t_full.push_back(us_since(t0));
                if (osl.empty()) return 1;
            }
            full.push_back(percentile(t_full, 0.5));
        }
        double med = percentile(hot, 0.5);
        std::printf("\n%s (%zu rules, mean %.0f terms per input arena)\n", name, rs->rules.size(),
                    double(terms) / double(inputs.size()));
        std::printf("  rewrite (hot)         median %8.2f us   p95 %8.2f us   paper 1 ms / median = %.0fx\n", med,
                    percentile(hot, 0.95), 1000.0 / med);
        std::printf("  copy+rewrite (hot)    median %8.2f us   p95 %8.2f us   paper 1 ms / median = %.0fx\n",
                    percentile(hot_copy, 0.5), percentile(hot_copy, 0.95), 1000.0 / percentile(hot_copy, 0.5));
        std::printf("  parse+rewrite+emit    median %8.2f us   p95 %8.2f us   paper 1 ms / median = %.1fx\n",
                    percentile(full, 0.5), percentile(full, 0.95), 1000.0 / percentile(full, 0.5));
        auto worst = std::max_element(hot.begin(), hot.end()) - hot.begin();
        std::printf("  slowest rewrite: %.2f us  %s\n", hot[size_t(worst)], inputs[size_t(worst)].path.c_str());
    }
    return 0;
}
