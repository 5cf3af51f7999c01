#include "pipeline/batch.h"

#include <tbb/global_control.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>

#include "core/atomic_file.h"
#include "core/progress.h"
#include "pipeline/content_hash.h"

namespace cl::pipeline {

namespace fs = std::filesystem;

namespace {

fs::path report_path(const BatchOptions& opt, const BatchItem& item) {
    return fs::path(opt.out_dir) / (item.rel_name + ".json");
}

// True when the previous report says this exact input was processed successfully.
bool up_to_date(const BatchOptions& opt, const BatchItem& item, nlohmann::json& previous) {
    std::ifstream in(report_path(opt, item));
    if (!in) return false;
    try {
        previous = nlohmann::json::parse(in);
    } catch (const nlohmann::json::exception&) {
        return false;
    }
    if (previous.value("status", "") != "ok" || previous.value("fingerprint", "") != opt.fingerprint) return false;
    if (previous.value("input", "") != item.path) return false;
    const auto& deps = previous.find("deps");
    if (deps == previous.end() || !deps->is_array() || deps->empty()) return false;
    // The outputs too: a deleted or overwritten output is made again.
    for (const char* list : {"deps", "outputs"}) {
        const auto& files = previous.find(list);
        if (files == previous.end()) continue;
        if (!files->is_array()) return false;
        for (const auto& d : *files) {
            if (!d.is_object()) return false;
            auto h = hash_file(d.value("path", ""));
            if (!h || hex64(*h) != d.value("hash", "")) return false;
        }
    }
    return true;
}

// [{path, hash}] of the files, in the order given ("missing" for a file not there).
nlohmann::json hashed_files(const std::vector<std::string>& paths) {
    nlohmann::json files = nlohmann::json::array();
    for (const std::string& p : paths) {
        auto h = hash_file(p);
        files.push_back({{"path", p}, {"hash", h ? hex64(*h) : std::string("missing")}});
    }
    return files;
}

}  // namespace

BatchSummary run_batch(const std::vector<BatchItem>& items, const BatchOptions& opt, const ProcessFn& process) {
    auto t0 = std::chrono::steady_clock::now();
    struct Slot {
        nlohmann::json report;
        bool skipped = false, ok = false;
        double seconds = 0;
    };
    std::vector<Slot> slots(items.size());
    Progress progress("batch", items.size());
    auto work = [&](size_t i) {
        const BatchItem& item = items[i];
        Slot& s = slots[i];
        nlohmann::json previous;
        if (opt.incremental && up_to_date(opt, item, previous)) {
            s.report = std::move(previous);
            s.skipped = s.ok = true;
            progress.advance();
            return;
        }
        MaterialOutcome out;
        auto start = std::chrono::steady_clock::now();
        try {
            out = process(item);
        } catch (const std::exception& e) {
            out.ok = false;
            out.error = std::string("internal error: ") + e.what();
        }
        s.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        nlohmann::json r = out.report.is_object() ? out.report : nlohmann::json::object();
        r["input"] = item.path;
        r["name"] = item.rel_name;
        r["status"] = out.ok ? "ok" : "failed";
        if (!out.ok) r["error"] = out.error;
        r["fingerprint"] = opt.fingerprint;
        std::vector<std::string> dep_paths = out.deps;
        if (std::find(dep_paths.begin(), dep_paths.end(), item.path) == dep_paths.end())
            dep_paths.insert(dep_paths.begin(), item.path);
        r["deps"] = hashed_files(dep_paths);
        if (out.ok) r["outputs"] = hashed_files(out.outputs);
        std::string err = write_file_atomic(report_path(opt, item), r.dump(1) + "\n");
        if (!err.empty() && out.ok) {
            r["status"] = "failed";
            r["error"] = err;
            out.ok = false;
        }
        s.ok = out.ok;
        s.report = std::move(r);
        progress.advance();
    };
    {
        int jobs = std::max(1, opt.jobs);
        tbb::task_arena arena(jobs);
        arena.execute([&] {
            tbb::parallel_for(tbb::blocked_range<size_t>(0, items.size(), 1), [&](const tbb::blocked_range<size_t>& r) {
                for (size_t i = r.begin(); i != r.end(); ++i) work(i);
            });
        });
    }
    progress.finish();

    BatchSummary sum;
    sum.total = items.size();
    nlohmann::json mats = nlohmann::json::array();
    nlohmann::json timings = nlohmann::json::array();
    for (size_t i = 0; i < items.size(); ++i) {
        const Slot& s = slots[i];
        if (s.skipped) ++sum.skipped;
        else ++sum.processed;
        if (!s.ok) ++sum.failed;
        nlohmann::json m = {{"name", items[i].rel_name}, {"input", items[i].path}, {"status", s.ok ? "ok" : "failed"}};
        if (!s.ok) m["error"] = s.report.value("error", "");
        mats.push_back(m);
        timings.push_back({{"name", items[i].rel_name}, {"seconds", s.seconds}, {"skipped", s.skipped}});
    }
    sum.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    sum.json = {{"total", sum.total}, {"ok", sum.total - sum.failed}, {"failed", sum.failed}, {"fingerprint", opt.fingerprint},
                {"materials", mats}};
    write_file_atomic(fs::path(opt.out_dir) / "summary.json", sum.json.dump(1) + "\n");
    nlohmann::json tj = {{"seconds", sum.seconds}, {"processed", sum.processed}, {"skipped", sum.skipped},
                         {"jobs", opt.jobs}, {"materials", timings}};
    write_file_atomic(fs::path(opt.out_dir) / "timings.json", tj.dump(1) + "\n");
    return sum;
}

}  // namespace cl::pipeline
