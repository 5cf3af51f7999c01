// Parse + lower time per corpus shader (preprocess, parse, lower into a Material).
//
//   bench_parse [runs=15] [folder-filter]
//
// For every .osl under ../shared/corpus it times `runs` full loads and prints, per
// corpus folder: shaders, the median and p95 over all (shader, run) times in µs, the
// median per-shader time, and throughput in MB/s, counted two ways: the shader file's
// own bytes, and all bytes read (shader plus the headers it includes).
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "frontend/frontend.h"

namespace fs = std::filesystem;
using namespace cl;

namespace {

double percentile(std::vector<double> v, double p) {
    if (v.empty()) return 0;
    std::sort(v.begin(), v.end());
    size_t i = static_cast<size_t>(p * (v.size() - 1) + 0.5);
    return v[std::min(i, v.size() - 1)];
}

struct FolderStats {
    std::vector<double> all_us;        // every run of every shader
    std::vector<double> median_us;     // per shader
    double own_bytes = 0, read_bytes = 0, total_median_us = 0;
    int shaders = 0, failed = 0;
};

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
        std::vector<double> times;
        size_t read_bytes = 0;
        bool ok = true;
        for (int r = 0; r < runs + 1; ++r) {  // run 0 warms the file cache and is not counted
            SourceManager sm;
            Diagnostics diag(sm);
            auto t0 = std::chrono::steady_clock::now();
            auto m = load_shader_file(f, sm, diag);
            double us = std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count();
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
        st.own_bytes += static_cast<double>(fs::file_size(f));
        st.read_bytes += static_cast<double>(read_bytes);
    }

    std::printf("bench_parse: preprocess+parse+lower per corpus shader, %d runs each (median over runs)\n", runs);
    std::printf("%-10s %7s %6s %12s %12s %14s %12s %12s\n", "folder", "shaders", "failed", "median us", "p95 us",
                "shader-med us", "MB/s (own)", "MB/s (read)");
    for (const auto& [name, st] : folders) {
        double secs = st.total_median_us * 1e-6;
        double own = secs > 0 ? st.own_bytes / secs / 1e6 : 0;
        double read = secs > 0 ? st.read_bytes / secs / 1e6 : 0;
        std::printf("%-10s %7d %6d %12.1f %12.1f %14.1f %12.2f %12.2f\n", name.c_str(), st.shaders, st.failed,
                    percentile(st.all_us, 0.5), percentile(st.all_us, 0.95), percentile(st.median_us, 0.5), own, read);
    }
    return 0;
}
