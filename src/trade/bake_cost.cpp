#include "trade/bake_cost.h"

#include <algorithm>
#include <filesystem>
#include <system_error>

#include <unistd.h>

#include "bake/material_bake.h"

namespace cl::trade {

namespace fs = std::filesystem;

namespace {

// A fresh private folder (mkdtemp), removed when it goes out of scope.
class TempDir {
public:
    TempDir() {
        std::string tmpl = (fs::temp_directory_path() / "closure-lod-trade-XXXXXX").string();
        if (mkdtemp(tmpl.data())) path_ = tmpl;
    }
    ~TempDir() {
        std::error_code ec;
        if (!path_.empty()) fs::remove_all(path_, ec);
    }
    TempDir(const TempDir&) = delete;
    TempDir& operator=(const TempDir&) = delete;
    const std::string& path() const { return path_; }

private:
    std::string path_;
};

}  // namespace

BakeCost measure_bake_cost(const Material& level, const BakeCostOptions& opt) {
    BakeCost cost;
    if (level.root == kNoTerm) {
        cost.status = "constant";
        return cost;
    }
    Material m = level;  // the bake adds the texture terms to the arena it is given
    TempDir dir;
    if (dir.path().empty()) {
        cost.status = "error: cannot create a temporary folder";
        return cost;
    }
    bake::BakeOptions bo;
    bo.out_dir = dir.path();
    bo.material_name = opt.label.empty() ? "level" : opt.label;
    bo.source_label = opt.label;
    bo.mesh_path = opt.mesh_path;
    bo.planar = opt.mesh_path.empty();
    // The smallest power of two covering the object on screen; at least one texel.
    bo.screen_size = std::max(1, opt.screen_pixels);
    bo.threads = opt.threads;
    bo.progress = false;
    try {
        bake::BakeResult r = bake::bake_material(m, bo);
        cost.resolution = r.summary.resolution;
        for (const bake::BakedTexture& t : r.summary.textures) {
            size_t texels = size_t(t.width) * size_t(t.height) * size_t(t.channels);
            cost.texture_bytes += texels * (t.is_float ? 4 : 2) * std::max<size_t>(1, t.files.size());
            cost.textures += int(std::max<size_t>(1, t.files.size()));
        }
        if (cost.textures == 0) {
            cost.status = "constant";  // every target folded or stayed uniform
            cost.resolution = 0;
            return cost;
        }
        cost.seconds = r.summary.seconds;
        cost.status = "baked";
    } catch (const std::exception& e) {  // a BakeError, or an evaluator refusal with its location
        cost.status = std::string("error: ") + e.what();
    }
    return cost;
}

}  // namespace cl::trade
