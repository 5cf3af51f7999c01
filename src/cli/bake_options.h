#pragma once
// The baking options shared by `closure-lod bake` and `closure-lod simplify --bake`:
// one set of flags, one translation to bake::BakeOptions, one way to run and report.
#include <nlohmann/json.hpp>

#include <functional>
#include <string>
#include <vector>

#include "algebra/material.h"
#include "bake/baker.h"
#include "cli/command.h"
#include "core/source_manager.h"

namespace cl::cli {

struct BakeCliArgs {
    std::string out_dir, mesh, ocio, compression = "zip", format = "auto", name;
    int res = 0, screen = 0, spp = 1, max_res = 8192, threads = 0, padding = 4;
    double density = 0;
    bool planar = false, mipmap = false, list = false;
    std::vector<std::string> roots, only;
    bool given() const { return !out_dir.empty(); }
};

// Adds --bake DIR (required when `bake_required`) and the options that go with it.
void add_bake_options(CLI::App& app, BakeCliArgs& a, bool bake_required);

// Bakes m in place (bake::bake_material) with the options of `a`; `file` is the
// shader file (texture roots default to its folder and "."), empty for -e. Prints
// the bake summary (textures, resolution, time, folded constants) to stderr, and
// errors as "file:line:col: error: ...". Returns an exit code (command.h).
int bake_for_cli(Material& m, const SourceManager& sm, const std::string& file, const BakeCliArgs& a,
                 const char* command);

// The translation bake_for_cli() does, on its own (for a caller that bakes later, as
// `simplify --max-error` does after measuring): checks the options and fills `o`,
// printing what is wrong. --list is not looked at. Returns an exit code.
int make_bake_options(const Material& m, const SourceManager& sm, const std::string& file, const BakeCliArgs& a,
                      const char* command, bake::BakeOptions& o);

// The deterministic facts of a bake for a JSON report (no timings): resolution and
// its reason, the textures written and the arguments folded to constants.
nlohmann::ordered_json bake_summary_json(const bake::BakeSummary& b);

// Runs one bake step and turns its failure into the CLI's exit code, printing it: a
// BakeError about the material or the options is bad input (2), one about I/O and a
// texture that fails while baking are failures (1). kExitOk when the step succeeds.
int run_bake_step(const std::function<void()>& step);

}  // namespace cl::cli
