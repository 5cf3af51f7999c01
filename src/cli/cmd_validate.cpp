// closure-lod validate ORIGINAL SIMPLIFIED --scene S.json [--max-error E] [--spp N] [-o DIFF.png]
#include <cmath>
#include <filesystem>

#include "cli/command.h"
#include "render/material_loader.h"
#include "render/validation.h"

namespace cl::cli {
namespace {

struct ValidateArgs {
    std::string original, simplified, scene, diff_png, save_prefix;
    double max_error = -1;
    int spp = 0, width = 0, height = 0, threads = 0;
};

// A material argument: an existing file is an OSL shader, anything else an expression.
std::unique_ptr<Material> load_arg(const std::string& arg, SourceManager& sm, Diagnostics& diag) {
    render::MaterialSpec spec;
    std::error_code ec;
    if (std::filesystem::is_regular_file(arg, ec))
        spec.shader_path = arg;
    else
        spec.expression = arg;
    return render::load_material_with_frontend(spec, sm, diag);
}

int run_validate(const ValidateArgs& a) {
    SourceManager sm;
    Diagnostics diag(sm);
    auto scene = render::load_scene(a.scene, render::load_material_with_frontend, sm, diag);
    auto original = scene ? load_arg(a.original, sm, diag) : nullptr;
    auto simplified = original ? load_arg(a.simplified, sm, diag) : nullptr;
    diag.print(stderr);
    if (!scene || !original || !simplified) return kExitBadInput;
    if (scene->objects.empty()) {
        std::fprintf(stderr, "%s: error: the scene has no object to put the materials on\n", a.scene.c_str());
        return kExitBadInput;
    }
    render::RenderOptions opt;
    opt.spp = a.spp;
    opt.width = a.width;
    opt.height = a.height;
    opt.threads = a.threads;
    render::ValidationResult r;
    try {
        r = render::validate_materials(*scene, std::move(original), std::move(simplified), opt);
    } catch (const std::exception& e) {
        std::fprintf(stderr, "closure-lod: error: %s\n", e.what());
        return kExitBadInput;
    }
    const metrics::BiasNoise& e = r.error;
    std::printf("scene        %s (%dx%d, %llu samples in %.1f s)\n", a.scene.c_str(), r.original.width,
                r.original.height, (unsigned long long)r.samples, r.seconds);
    std::printf("relMSE       %.6g   (noise %.3g + %.3g, bias %.6g +- %.2g)\n", e.of_means.relmse, e.relmse_noise_ref,
                e.relmse_noise_test, e.relmse_bias, e.relmse_bias_se);
    std::printf("RMSE         %.6g   (noise %.3g, bias %.6g)\n", e.of_means.rmse, std::sqrt(e.mse_noise), e.rmse_bias());
    std::printf("max error    %.6g   at pixel (%d, %d)\n", e.of_means.max_abs, e.of_means.max_x, e.of_means.max_y);
    std::printf("verdict      %s\n", e.significant ? "the images differ beyond Monte Carlo noise (bias)"
                                                   : "the difference is within Monte Carlo noise");
    std::string err;
    if (!a.diff_png.empty() && !(err = render::write_png_raw(a.diff_png, r.error_map)).empty()) {
        std::fprintf(stderr, "closure-lod: error: %s\n", err.c_str());
        return kExitFailure;
    }
    if (!a.save_prefix.empty()) {
        for (auto [suffix, img] : {std::pair{"_original.exr", &r.original}, std::pair{"_simplified.exr", &r.simplified}})
            if (!(err = render::write_exr(a.save_prefix + suffix, *img)).empty()) {
                std::fprintf(stderr, "closure-lod: error: %s\n", err.c_str());
                return kExitFailure;
            }
    }
    if (a.max_error >= 0 && e.exceeds(a.max_error)) {
        std::printf("FAIL         bias relMSE %.6g (+- %.2g) exceeds --max-error %.6g\n", e.relmse_bias,
                    e.relmse_bias_se, a.max_error);
        return kExitFailure;
    }
    return kExitOk;
}

Registration reg{Command{
    "validate", "Render a material and its simplification in a scene and report the error",
    [](CLI::App& app) -> std::function<int()> {
        auto a = std::make_shared<ValidateArgs>();
        app.add_option("original", a->original, "Original material: an .osl file or a closure expression")->required();
        app.add_option("simplified", a->simplified, "Simplified material: an .osl file or a closure expression")->required();
        app.add_option("--scene", a->scene, "Scene file (JSON); its first object gets the materials")->required();
        app.add_option("--max-error", a->max_error, "Fail (exit 1) when the bias part of relMSE is significantly above this")
            ->check(CLI::NonNegativeNumber);
        app.add_option("--spp", a->spp, "Samples per pixel per image (default: the scene's)")->check(CLI::Range(2, 1 << 24));
        app.add_option("--width", a->width, "Film width")->check(CLI::Range(1, 65536));
        app.add_option("--height", a->height, "Film height")->check(CLI::Range(1, 65536));
        app.add_option("--threads", a->threads, "Threads (default: all cores)")->check(CLI::Range(1, 1024));
        app.add_option("-o,--output", a->diff_png, "False-colour relative error image (PNG)");
        app.add_option("--save", a->save_prefix, "Also write PREFIX_original.exr and PREFIX_simplified.exr");
        return [a] { return run_validate(*a); };
    }}};

}  // namespace
}  // namespace cl::cli
