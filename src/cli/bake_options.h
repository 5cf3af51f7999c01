#pragma once
// The baking options shared by `closure-lod bake` and `closure-lod simplify --bake`:
// one set of flags, one translation to bake::BakeOptions, one way to run and report.
#include <string>
#include <vector>

#include "algebra/material.h"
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

}  // namespace cl::cli
