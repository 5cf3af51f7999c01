#include <catch2/catch.hpp>

#include <atomic>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <unistd.h>

#include "pipeline/batch.h"
#include "pipeline/content_hash.h"

using namespace cl;
using namespace cl::pipeline;
namespace fs = std::filesystem;

namespace {

fs::path fresh_dir(const std::string& name) {
    fs::path d = fs::temp_directory_path() / ("closure_lod_test_" + name + "_" + std::to_string(::getpid()));
    fs::remove_all(d);
    fs::create_directories(d);
    return d;
}

void write(const fs::path& p, const std::string& text) {
    fs::create_directories(p.parent_path());
    std::ofstream(p) << text;
}

std::string slurp(const fs::path& p) {
    std::ifstream in(p);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

// A processing function that fails on files containing "BAD" and counts its calls.
struct Counter {
    std::atomic<int> calls{0};
    ProcessFn fn() {
        return [this](const BatchItem& item) {
            ++calls;
            MaterialOutcome o;
            std::string text = slurp(item.path);
            o.ok = text.find("BAD") == std::string::npos;
            if (!o.ok) o.error = item.path + ":1:1: error: bad material";
            o.report = {{"lobes", static_cast<int>(text.size() % 7)}};
            return o;
        };
    }
};

}  // namespace

TEST_CASE("shard text parses and partitions the list", "[batch]") {
    Shard s;
    std::string err;
    REQUIRE(parse_shard("1/3", s, err));
    CHECK(s.index == 1);
    CHECK(s.count == 3);
    CHECK_FALSE(parse_shard("3/3", s, err));
    CHECK_FALSE(parse_shard("a/b", s, err));
    CHECK_FALSE(parse_shard("2", s, err));
    std::vector<BatchItem> all(10);
    for (size_t i = 0; i < all.size(); ++i) all[i].index = i;
    size_t total = 0;
    for (size_t k = 0; k < 3; ++k) total += select_shard(all, {k, 3}).size();
    CHECK(total == 10);
    CHECK(select_shard(all, {0, 3}).size() == 4);
}

TEST_CASE("batch reports failures, is incremental and deterministic", "[batch]") {
    fs::path in = fresh_dir("batch_in");
    for (int i = 0; i < 6; ++i) write(in / "sub" / (std::string("m") + std::to_string(i) + ".osl"), std::string("shader m") + std::to_string(i) + "() {}\n");
    write(in / "bad.osl", "BAD\n");
    SourceManager sm;
    Diagnostics diag(sm);
    auto items = collect_batch_inputs(in.string(), sm, diag);
    REQUIRE_FALSE(diag.has_errors());
    REQUIRE(items.size() == 7);
    CHECK(items[0].rel_name == "bad");
    CHECK(items[1].rel_name == "sub/m0");

    fs::path out1 = fresh_dir("batch_out1"), out2 = fresh_dir("batch_out2");
    Counter c;
    BatchOptions opt{out1.string(), 1, "fp1", true};
    BatchSummary s1 = run_batch(items, opt, c.fn());
    CHECK(s1.failed == 1);
    CHECK(s1.processed == 7);
    CHECK(c.calls == 7);
    CHECK(fs::exists(out1 / "sub" / "m3.json"));
    auto bad = nlohmann::json::parse(slurp(out1 / "bad.json"));
    CHECK(bad["status"] == "failed");
    CHECK(bad["error"].get<std::string>().find(":1:1: error: bad material") != std::string::npos);

    // Same inputs on two threads: the same bytes.
    Counter c2;
    run_batch(items, {out2.string(), 2, "fp1", true}, c2.fn());
    CHECK(slurp(out1 / "summary.json") == slurp(out2 / "summary.json"));
    CHECK(slurp(out1 / "sub" / "m2.json") == slurp(out2 / "sub" / "m2.json"));

    // Second run: only the failed material runs again.
    BatchSummary s2 = run_batch(items, opt, c.fn());
    CHECK(s2.skipped == 6);
    CHECK(c.calls == 8);
    // A changed input is processed again; so is everything under a new fingerprint.
    write(in / "sub" / "m4.osl", "shader m4() { /* edited */ }\n");
    BatchSummary s3 = run_batch(items, opt, c.fn());
    CHECK(s3.skipped == 5);
    opt.fingerprint = "fp2";
    BatchSummary s4 = run_batch(items, opt, c.fn());
    CHECK(s4.skipped == 0);
    fs::remove_all(in);
    fs::remove_all(out1);
    fs::remove_all(out2);
}

TEST_CASE("manifest errors carry file and line", "[batch]") {
    fs::path d = fresh_dir("manifest");
    write(d / "a.osl", "x");
    write(d / "list.txt", "# materials\na.osl\n\n  missing.osl\n");
    SourceManager sm;
    Diagnostics diag(sm);
    auto items = collect_batch_inputs((d / "list.txt").string(), sm, diag);
    CHECK(items.size() == 1);
    REQUIRE(diag.error_count() == 1);
    CHECK(diag.where(diag.all()[0].loc) == (d / "list.txt").string() + ":4:3");
    CHECK(hex64(hash_bytes("abc")).size() == 16);
    CHECK(hash_bytes("abc") != hash_bytes("abd"));
    fs::remove_all(d);
}

TEST_CASE("batch makes a deleted or overwritten output again", "[batch]") {
    fs::path in = fresh_dir("batch_out_in"), out = fresh_dir("batch_out_out");
    for (int i = 0; i < 3; ++i) write(in / (std::string("m") + std::to_string(i) + ".osl"), std::string("shader m") + std::to_string(i) + "() {}\n");
    SourceManager sm;
    Diagnostics diag(sm);
    auto items = collect_batch_inputs(in.string(), sm, diag);
    REQUIRE(items.size() == 3);
    std::atomic<int> calls{0};
    // Writes OUT/<name>.tex, as a bake writes its textures.
    ProcessFn fn = [&](const BatchItem& item) {
        ++calls;
        MaterialOutcome o;
        fs::path tex = out / (item.rel_name + ".tex");
        write(tex, "texels of " + item.rel_name);
        o.ok = true;
        o.outputs = {tex.string()};
        return o;
    };
    BatchOptions opt{out.string(), 2, "fp", true};
    CHECK(run_batch(items, opt, fn).processed == 3);
    auto report = nlohmann::json::parse(slurp(out / "m1.json"));
    REQUIRE(report["outputs"].size() == 1);
    CHECK(report["outputs"][0]["path"] == (out / "m1.tex").string());
    CHECK(report["outputs"][0]["hash"] != "missing");
    CHECK(run_batch(items, opt, fn).skipped == 3);
    CHECK(calls == 3);
    fs::remove(out / "m0.tex");
    write(out / "m2.tex", "changed by hand");
    BatchSummary s = run_batch(items, opt, fn);
    CHECK(s.processed == 2);
    CHECK(s.skipped == 1);
    CHECK(calls == 5);
    CHECK(slurp(out / "m2.tex") == "texels of m2");
    fs::remove_all(in);
    fs::remove_all(out);
}
