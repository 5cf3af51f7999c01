#pragma once
// Checks shared by the pipeline tests.
#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "core/diagnostics.h"
#include "rewrite/lod_chain.h"

namespace cl::test {

// Reads a baked EXR back and checks that every texel is finite.
inline bool exr_finite(const std::string& path) {
    auto in = OIIO::ImageInput::open(path);
    if (!in) return false;
    const OIIO::ImageSpec& spec = in->spec();
    std::vector<float> px(size_t(spec.width) * spec.height * spec.nchannels);
    bool ok = in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, px.data());
    return ok && std::all_of(px.begin(), px.end(), [](float x) { return std::isfinite(x); });
}

// The shipped LOD chain's rule sets, loaded once per instance.
struct LodRules {
    SourceManager sm;
    Diagnostics diag{sm};
    rw::LodRuleSets rules;
    bool loaded = rw::load_lod_rule_sets(rw::default_lod_targets(), sm, diag, rules);
};

}  // namespace cl::test
