// Parse + lower time per corpus shader (preprocess, parse, lower into a Material).
//
//   bench_parse [runs=15] [folder-filter]
//
// For every .osl under ../shared/corpus it times `runs` full loads and prints, per
// corpus folder: shaders, the median and p95 over all (shader, run) times in µs, the
// median per-shader time, and throughput in MB/s, counted two ways: the shader file's
// own bytes, and all bytes read (shader plus the headers it includes). Wall-clock and
// thread CPU time are both measured; MB/s use the wall-clock medians.
//
// Then the long-sum extremes of issue 2 (shaders/extremes/sum_10000_*.osl and 10,000
// `Ci +=` statements written out), whose lowering must be linear: time and lobes.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "frontend/frontend.h"

namespace fs = std::filesystem;
using namespace cl;

namespace {

double cpu_us() {
    timespec ts;
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
    return ts.tv_sec * 1e6 + ts.tv_nsec * 1e-3;
}

double percentile(std::vector<double> v, double p) {
    if (v.empty()) return 0;
    std::sort(v.begin(), v.end());
    size_t i = static_cast<size_t>(p * (v.size() - 1) + 0.5);
    return v[std::min(i, v.size() - 1)];
}

struct FolderStats {
    std::vector<double> all_us;        // every run of every shader
    std::vector<double> median_us;     // per shader
    std::vector<double> all_cpu_us;    // thread CPU time of every run
    double own_bytes = 0, read_bytes = 0, total_median_us = 0;
    int shaders = 0, failed = 0;
};

// Times one load (median of runs) and prints it with the lobes of the result.
void time_load(const char* label, const std::function<std::unique_ptr<Material>(SourceManager&, Diagnostics&)>& load,
               int runs) {
    std::vector<double> wall, cpu;
    size_t lobes = 0;
    for (int r = 0; r < runs; ++r) {
        SourceManager sm;
        Diagnostics diag(sm);
        double c0 = cpu_us();
        auto t0 = std::chrono::steady_clock::now();
        auto m = load(sm, diag);
        wall.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
        cpu.push_back((cpu_us() - c0) * 1e-3);
        if (!m) {
            std::printf("%-34s failed: %s\n", label, diag.format_all().c_str());
            return;
        }
        lobes = m->summands(m->root).size();
    }
    std::printf("%-34s %10.1f %10.1f %8zu\n", label, percentile(wall, 0.5), percentile(cpu, 0.5), lobes);
}

void bench_long_sums(int runs) {
    std::printf("\nlong sums (issue 2), median of %d runs\n%-34s %10s %10s %8s\n", runs, "input", "wall ms", "cpu ms",
                "lobes");
    const std::string extremes = std::string(CL_SHADERS_DIR) + "/extremes/";
    for (const char* name : {"sum_10000_terms.osl", "sum_10000_loop.osl"}) {
        std::string path = extremes + name;
        time_load(name, [&](SourceManager& sm, Diagnostics& d) { return load_shader_file(path, sm, d); }, runs);
    }
    std::string statements = "surface s(color Cs = color(0.5)) {\n    Ci = 0;\n";
    for (int i = 0; i < 10000; ++i)
        statements += "    Ci += 1e-4 * oren_nayar_diffuse_bsdf(N, Cs, " + std::to_string(i + 1) + "e-4);\n";
    statements += "}\n";
    time_load("10,000 `Ci +=` statements",
              [&](SourceManager& sm, Diagnostics& d) { return load_shader_source("ci_plus_10000.osl", statements, sm, d); },
              runs);
}

}  // namespace

int main(int argc, char** argv) {
    int runs = argc > 1 ? std::max(1, std::atoi(argv[1])) : 15;
    std::string filter = argc > 2 ? argv[2] : "";
    const std::string corpus = std::string(CL_SHARED_DIR) + "/corpus";
    std::vector<std::string> files;
    for (const auto& e : fs::recursive_directory_iterator(corpus))
        if (e.is_regular_file() && e.path().extension() == ".osl") files.push_back(e.path().string());
    std::sort(files.begin(), files.end());

    std::map<std::string, FolderStats> folders;
    for (const std::string& f : files) {
        std::string rel = fs::relative(f, corpus).generic_string();
        if (!filter.empty() && rel.find(filter) == std::string::npos) continue;
        std::string folder = rel.substr(0, rel.find('/'));
        FolderStats& st = folders[folder];
        std::vector<double> times, cpu_times;
        size_t read_bytes = 0;
        bool ok = true;
        for (int r = 0; r < runs + 1; ++r) {  // run 0 warms the file cache and is not counted
            SourceManager sm;
            Diagnostics diag(sm);
            double c0 = cpu_us();
            auto t0 = std::chrono::steady_clock::now();
            auto m = load_shader_file(f, sm, diag);
            double us = std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count();
            double cpu = cpu_us() - c0;
            if (!m) {
                ok = false;
                break;
            }
            if (r == 0) {
                for (uint32_t id = 1; id <= sm.file_count(); ++id)
                    if (sm.name(id).find('<') == std::string::npos) read_bytes += sm.text(id).size();
                continue;
            }
            times.push_back(us);
            cpu_times.push_back(cpu);
        }
        if (!ok) {
            ++st.failed;
            std::printf("  (failed to load: %s)\n", rel.c_str());
            continue;
        }
        ++st.shaders;
        double med = percentile(times, 0.5);
        st.median_us.push_back(med);
        st.total_median_us += med;
        st.all_us.insert(st.all_us.end(), times.begin(), times.end());
        st.all_cpu_us.insert(st.all_cpu_us.end(), cpu_times.begin(), cpu_times.end());
        st.own_bytes += static_cast<double>(fs::file_size(f));
        st.read_bytes += static_cast<double>(read_bytes);
    }

    std::printf("bench_parse: preprocess+parse+lower per corpus shader, %d runs each (median over runs)\n", runs);
    std::printf("%-10s %7s %6s %12s %12s %14s %12s %12s %12s %12s\n", "folder", "shaders", "failed", "median us",
                "p95 us", "shader-med us", "MB/s (own)", "MB/s (read)", "cpu med us", "cpu p95 us");
    for (const auto& [name, st] : folders) {
        double secs = st.total_median_us * 1e-6;
        double own = secs > 0 ? st.own_bytes / secs / 1e6 : 0;
        double read = secs > 0 ? st.read_bytes / secs / 1e6 : 0;
        std::printf("%-10s %7d %6d %12.1f %12.1f %14.1f %12.2f %12.2f %12.1f %12.1f\n", name.c_str(), st.shaders,
                    st.failed, percentile(st.all_us, 0.5), percentile(st.all_us, 0.95), percentile(st.median_us, 0.5),
                    own, read, percentile(st.all_cpu_us, 0.5), percentile(st.all_cpu_us, 0.95));
    }
    if (filter.empty() || filter == "extremes") bench_long_sums(std::max(1, runs / 5));
    return 0;
}
