#include "eval/exr_planes.h"

#include <OpenEXR/IlmThreadPool.h>
#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfInputFile.h>
#include <OpenEXR/ImfTestFile.h>
#include <OpenEXR/ImfThreading.h>

#include <cstddef>
#include <exception>

namespace cl::eval {

bool read_exr_planes(const std::string& path, const std::vector<std::string>& channels, int width, int height,
                     float* planes) {
    bool tiled = false, deep = false, multipart = false;
    if (!Imf::isOpenExrFile(path.c_str(), tiled, deep, multipart) || deep) return false;
    try {
        Imf::InputFile file(path.c_str(), Imf::globalThreadCount());
        const Imf::Header& h = file.header();
        const Imath::Box2i dw = h.dataWindow();
        if (dw.min.x != 0 || dw.min.y != 0 || dw.max.x != width - 1 || dw.max.y != height - 1) return false;
        const size_t npix = size_t(width) * size_t(height);
        Imf::FrameBuffer fb;
        for (size_t c = 0; c < channels.size(); ++c) {
            const Imf::Channel* ch = h.channels().findChannel(channels[c]);
            if (!ch || ch->xSampling != 1 || ch->ySampling != 1 || (ch->type != Imf::HALF && ch->type != Imf::FLOAT))
                return false;
            fb.insert(channels[c], Imf::Slice(Imf::FLOAT, reinterpret_cast<char*>(planes + c * npix), sizeof(float),
                                              sizeof(float) * size_t(width)));
        }
        file.setFrameBuffer(fb);
        file.readPixels(0, height - 1);
        return true;
    } catch (const std::exception&) {
        return false;  // OIIO reads it, or reports the error
    }
}

}  // namespace cl::eval
