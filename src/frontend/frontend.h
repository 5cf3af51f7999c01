#pragma once
#include <memory>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "algebra/material.h"
#include "core/diagnostics.h"
#include "core/source_manager.h"

// The front-end's public entry points: OSL source (a file, a bare closure expression, or
// a shader group) in, one canonical Material out.
namespace cl {

struct FrontendOptions {
    // -I folders, searched in order after the including file's folder. When empty, the
    // rule of default_include_dirs() applies.
    std::vector<std::string> include_dirs;
    int osl_version_major = 1, osl_version_minor = 14;
    std::vector<std::pair<std::string, std::string>> defines;  // -D NAME=VALUE
    // true: uses of a parameter become its default value (so constants fold); false:
    // they stay Param terms (free, uniform), except closure inputs, which are always free.
    bool bind_params = true;
    // Parameter name -> OSL expression text, lowered in the parameter scope (it may use
    // the globals and earlier parameters) instead of the default.
    std::vector<std::pair<std::string, std::string>> param_overrides;
};

// Include folders for a shader when none are given on the command line (the corpus
// layout, see ../shared/corpus/README.md):
//   .../materialx/osl/X.osl  ->  .../materialx/include, then .../osl/include
//   .../cycles/shaders/X.osl ->  .../cycles/include, then .../osl/include
//   anything else            ->  the `include` folder of the nearest ancestor of the
//                                shader's folder that has one (e.g. osl/render-x/ ->
//                                osl/include), or none.
// Only folders that exist are returned.
std::vector<std::string> default_include_dirs(const std::string& shader_path);

// Preprocesses, parses and lowers the first shader declaration of a file. Returns
// nullptr and reports every error in diag (file:line:col) on failure; warnings and
// notes may be reported on success too.
std::unique_ptr<Material> load_shader_file(const std::string& path, SourceManager& sm, Diagnostics& diag,
                                           const FrontendOptions& opt = {});

// The same for shader source held in memory, registered under `name` (tests, fuzzing).
std::unique_ptr<Material> load_shader_source(const std::string& name, std::string text, SourceManager& sm,
                                             Diagnostics& diag, const FrontendOptions& opt = {});

// A bare closure expression (`0.5*diffuse(N) + 0.5*microfacet("ggx", N, 0.2, 1.5, 0)`),
// registered as "<expr>", in a scope holding the globals P N Ng I u v dPdu dPdv.
std::unique_ptr<Material> load_expression(std::string_view closure_expr, SourceManager& sm, Diagnostics& diag,
                                          const FrontendOptions& opt = {});

// A shader group: "scene.xml#N" takes the N-th (0-based) <ShaderGroup> of a testrender
// scene file (default 0), a plain file holds the serialised group. The layers are
// lowered in order into one Material, each connection substituting the upstream
// layer's output value for the downstream parameter; shaders are resolved from the
// group file's folder.
std::unique_ptr<Material> load_shader_group(const std::string& file_with_optional_hash_index, SourceManager& sm,
                                            Diagnostics& diag, const FrontendOptions& opt = {});

}  // namespace cl
