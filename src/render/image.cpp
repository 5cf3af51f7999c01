#include "render/image.h"

#include <OpenColorIO/OpenColorIO.h>
#include <OpenImageIO/imageio.h>

#include <cmath>
#include <cstdlib>

#include "core/atomic_file.h"

namespace OCIO = OCIO_NAMESPACE;

namespace cl::render {

bool read_image(const std::string& path, ImageRgb& img, std::string& error) {
    auto in = OIIO::ImageInput::open(path);
    if (!in) {
        error = "cannot open image: " + OIIO::geterror();
        return false;
    }
    const OIIO::ImageSpec& spec = in->spec();
    int nc = spec.nchannels;
    std::vector<float> all(size_t(spec.width) * size_t(spec.height) * size_t(nc));
    if (!in->read_image(0, 0, 0, nc, OIIO::TypeDesc::FLOAT, all.data())) {
        error = "cannot read image: " + in->geterror();
        return false;
    }
    int ch[3] = {0, std::min(1, nc - 1), std::min(2, nc - 1)};
    for (int c = 0; c < nc; ++c) {
        const std::string& n = spec.channelnames[size_t(c)];
        if (n == "R") ch[0] = c;
        if (n == "G") ch[1] = c;
        if (n == "B") ch[2] = c;
    }
    img = ImageRgb(spec.width, spec.height);
    for (size_t p = 0; p < size_t(spec.width) * size_t(spec.height); ++p)
        for (int c = 0; c < 3; ++c) img.data[3 * p + size_t(c)] = all[p * size_t(nc) + size_t(ch[c])];
    return true;
}

static std::string write_with_oiio(const std::string& path, const OIIO::ImageSpec& spec, const void* pixels,
                                   OIIO::TypeDesc type) {
    return write_atomic_with(path, [&](const std::string& tmp) -> std::string {
        // The temporary name has no image extension: pick the writer from the target.
        auto out = OIIO::ImageOutput::create(path);
        if (!out) return "cannot create an image writer for " + path + ": " + OIIO::geterror();
        if (!out->open(tmp, spec)) return "cannot write " + path + ": " + out->geterror();
        if (!out->write_image(type, pixels)) return "cannot write " + path + ": " + out->geterror();
        if (!out->close()) return "cannot write " + path + ": " + out->geterror();
        return "";
    });
}

std::string write_exr(const std::string& path, const ImageRgb& img) {
    OIIO::ImageSpec spec(img.width, img.height, 3, OIIO::TypeDesc::FLOAT);
    spec.channelnames = {"R", "G", "B"};
    spec.attribute("compression", "zip");
    return write_with_oiio(path, spec, img.data.data(), OIIO::TypeDesc::FLOAT);
}

std::string write_png_raw(const std::string& path, const ImageRgb& img) {
    std::vector<uint8_t> bytes(img.data.size());
    for (size_t i = 0; i < bytes.size(); ++i) {
        float v = img.data[i];
        bytes[i] = uint8_t(std::lround(std::isfinite(v) ? clamp01(v) * 255.0f : 0.0f));
    }
    OIIO::ImageSpec spec(img.width, img.height, 3, OIIO::TypeDesc::UINT8);
    return write_with_oiio(path, spec, bytes.data(), OIIO::TypeDesc::UINT8);
}

std::string write_png_preview(const std::string& path, const ImageRgb& img) {
    ImageRgb display = img;
    try {
        OCIO::ConstProcessorRcPtr proc;
        const char* env = std::getenv("OCIO");
        if (env && *env) {
            OCIO::ConstConfigRcPtr config = OCIO::GetCurrentConfig();
            auto t = OCIO::DisplayViewTransform::Create();
            t->setSrc(OCIO::ROLE_SCENE_LINEAR);
            t->setDisplay(config->getDefaultDisplay());
            t->setView(config->getDefaultView(config->getDefaultDisplay()));
            proc = config->getProcessor(t);
        } else {
            // The sRGB encoding (IEC 61966-2-1) as an OCIO transform on a raw config.
            auto t = OCIO::ExponentWithLinearTransform::Create();
            const double gamma[4] = {2.4, 2.4, 2.4, 1.0}, offset[4] = {0.055, 0.055, 0.055, 0.0};
            t->setGamma(gamma);
            t->setOffset(offset);
            t->setDirection(OCIO::TRANSFORM_DIR_INVERSE);
            proc = OCIO::Config::CreateRaw()->getProcessor(t);
        }
        auto cpu = proc->getDefaultCPUProcessor();
        for (float& v : display.data) v = std::isfinite(v) ? clamp01(v) : 0.0f;
        OCIO::PackedImageDesc desc(display.data.data(), display.width, display.height, 3);
        cpu->apply(desc);
    } catch (const OCIO::Exception& e) {
        return std::string("OCIO display transform failed: ") + e.what();
    }
    return write_png_raw(path, display);
}

}  // namespace cl::render
