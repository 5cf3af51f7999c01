#include "eval/color.h"

#include <OpenColorIO/OpenColorIO.h>

#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <mutex>
#include <stdexcept>
#include <unordered_map>
#include <vector>

namespace cl::eval {

namespace OCIO = OCIO_NAMESPACE;

namespace {

class OcioTransform final : public ColorTransform {
public:
    explicit OcioTransform(OCIO::ConstCPUProcessorRcPtr cpu) : cpu_(std::move(cpu)) {}
    void apply(float* rgb, size_t npix, int stride) const override {
        if (npix == 0) return;
        OCIO::PackedImageDesc desc(rgb, static_cast<long>(npix), 1, 3, OCIO::BIT_DEPTH_F32,
                                   sizeof(float), static_cast<ptrdiff_t>(stride * sizeof(float)),
                                   static_cast<ptrdiff_t>(npix * stride * sizeof(float)));
        cpu_->apply(desc);
    }

private:
    OCIO::ConstCPUProcessorRcPtr cpu_;
};

// The built-in config (see color.h for why it is made in code).
OCIO::ConstConfigRcPtr make_builtin_config() {
    OCIO::ConfigRcPtr cfg = OCIO::Config::Create();
    cfg->setName("closure-lod built-in");
    auto add = [&](const char* name, std::initializer_list<const char*> aliases, OCIO::ConstTransformRcPtr to_ref,
                   bool data) {
        OCIO::ColorSpaceRcPtr cs = OCIO::ColorSpace::Create();
        cs->setName(name);
        for (const char* a : aliases) cs->addAlias(a);
        cs->setIsData(data);
        if (to_ref) cs->setTransform(to_ref, OCIO::COLORSPACE_DIR_TO_REFERENCE);
        cfg->addColorSpace(cs);
    };
    add("lin_rec709", {"linear", "Linear", "scene_linear_rec709", "lin_srgb", "Rec709 linear", "linear_rec709"},
        nullptr, false);
    // The sRGB curve: linear segment below 0.04045, else ((x + 0.055) / 1.055)^2.4.
    OCIO::ExponentWithLinearTransformRcPtr srgb = OCIO::ExponentWithLinearTransform::Create();
    srgb->setGamma({2.4, 2.4, 2.4, 1.0});
    srgb->setOffset({0.055, 0.055, 0.055, 0.0});
    add("srgb_texture", {"sRGB", "srgb", "sRGB - Texture", "srgb_rec709", "sRGB Encoded Rec.709 (sRGB)"}, srgb,
        false);
    OCIO::ExponentTransformRcPtr g22 = OCIO::ExponentTransform::Create();
    g22->setValue({2.2, 2.2, 2.2, 1.0});
    add("gamma22_rec709", {"GammaCorrected2.2", "Gamma2.2", "gamma2.2", "g22_rec709"}, g22, false);
    add("raw", {"Raw", "Utility - Raw", "non-color"}, nullptr, true);
    // OCIO requires a display; the sRGB display shows linear data through the sRGB curve.
    cfg->addDisplayView("sRGB", "Standard", "srgb_texture", "");
    cfg->setRole(OCIO::ROLE_SCENE_LINEAR, "lin_rec709");
    cfg->setRole(OCIO::ROLE_DEFAULT, "lin_rec709");
    cfg->setRole(OCIO::ROLE_DATA, "raw");
    cfg->setRole(OCIO::ROLE_REFERENCE, "lin_rec709");
    cfg->validate();
    return cfg;
}

class OcioConfig final : public ColorConfig {
public:
    OcioConfig(OCIO::ConstConfigRcPtr cfg, std::string desc) : cfg_(std::move(cfg)), desc_(std::move(desc)) {
        OCIO::ConstColorSpaceRcPtr lin = cfg_->getColorSpace(OCIO::ROLE_SCENE_LINEAR);
        if (!lin) throw std::runtime_error(desc_ + ": the OCIO config has no scene_linear role");
        linear_ = lin->getName();
    }
    std::string description() const override { return desc_; }
    std::string linear_name() const override { return linear_; }

    std::shared_ptr<const ColorTransform> to_linear(const std::string& space) const override {
        if (space.empty()) return nullptr;
        std::lock_guard<std::mutex> lock(mu_);
        auto it = cache_.find(space);
        if (it != cache_.end()) return it->second;
        OCIO::ConstColorSpaceRcPtr cs = cfg_->getColorSpace(space.c_str());
        if (!cs)
            throw std::runtime_error("colour space '" + space + "' is not known to the OCIO config (" + desc_ + ")");
        std::shared_ptr<const ColorTransform> t;
        if (!cs->isData() && std::string(cs->getName()) != linear_) {
            OCIO::ConstProcessorRcPtr p = cfg_->getProcessor(cs->getName(), linear_.c_str());
            if (!p->isNoOp()) t = std::make_shared<OcioTransform>(p->getDefaultCPUProcessor());
        }
        cache_.emplace(space, t);
        return t;
    }

private:
    OCIO::ConstConfigRcPtr cfg_;
    std::string desc_, linear_;
    mutable std::mutex mu_;
    mutable std::unordered_map<std::string, std::shared_ptr<const ColorTransform>> cache_;
};

std::mutex g_process_mu;
std::shared_ptr<const ColorConfig> g_process;

}  // namespace

std::shared_ptr<const ColorConfig> ColorConfig::load(const std::string& path) {
    std::string file = path;
    if (file.empty())
        if (const char* env = std::getenv("OCIO"); env && *env) file = env;
    try {
        if (file.empty()) return std::make_shared<OcioConfig>(make_builtin_config(), "built-in");
        return std::make_shared<OcioConfig>(OCIO::Config::CreateFromFile(file.c_str()), file);
    } catch (const OCIO::Exception& e) {
        throw std::runtime_error((file.empty() ? std::string("built-in OCIO config") : file) + ": " + e.what());
    }
}

std::shared_ptr<const ColorConfig> ColorConfig::process() {
    std::lock_guard<std::mutex> lock(g_process_mu);
    if (!g_process) g_process = load();
    return g_process;
}

void ColorConfig::set_process(std::shared_ptr<const ColorConfig> c) {
    std::lock_guard<std::mutex> lock(g_process_mu);
    g_process = std::move(c);
}

}  // namespace cl::eval
