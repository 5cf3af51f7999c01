#pragma once
// Colour management with OpenColorIO: input textures are converted from their
// declared colour space to the scene-linear working space (linear Rec. 709).
//
// The config is, in order: the file given with --ocio (ColorConfig::load(path)),
// the file named by $OCIO, or a built-in config. OCIO 2.1 has no
// Config::CreateFromBuiltinConfig, so the built-in config is made in code: a
// scene-linear Rec. 709 space plus sRGB ("srgb_texture": the piecewise sRGB curve as
// an ExponentWithLinearTransform, gamma 2.4, offset 0.055), gamma 2.2 and raw
// (data) spaces, with the aliases OpenImageIO reports in "oiio:ColorSpace"
// ("sRGB", "Linear", "GammaCorrected2.2", "Raw", ...).
#include <memory>
#include <string>

namespace cl::eval {

// Converts pixels in place. Thread-safe (an OCIO CPU processor is).
class ColorTransform {
public:
    virtual ~ColorTransform() = default;
    // rgb: npix pixels of `stride` floats each; the first three are converted.
    virtual void apply(float* rgb, size_t npix, int stride) const = 0;
};

class ColorConfig {
public:
    // path empty: $OCIO when set, else the built-in config. Throws std::runtime_error
    // with the file name when a config cannot be read.
    static std::shared_ptr<const ColorConfig> load(const std::string& path = {});
    // The process-wide config (load() of "" on first use, or what set_process() gave).
    static std::shared_ptr<const ColorConfig> process();
    static void set_process(std::shared_ptr<const ColorConfig> c);

    virtual ~ColorConfig() = default;
    // "built-in", or the config file.
    virtual std::string description() const = 0;
    // The name of the scene-linear working space (the "scene_linear" role).
    virtual std::string linear_name() const = 0;
    // The conversion from `space` to scene-linear; nullptr when none is needed (the
    // space is the linear one, a data/raw space, or empty: undeclared means linear).
    // Throws std::runtime_error for a space the config does not know.
    virtual std::shared_ptr<const ColorTransform> to_linear(const std::string& space) const = 0;
};

}  // namespace cl::eval
