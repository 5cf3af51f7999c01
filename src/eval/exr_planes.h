#pragma once
// Decoding level 0 of an OpenEXR file straight into one float plane per channel.
// OpenEXR writes each channel through its own frame-buffer slice, inside its
// threaded decode, so no interleaved copy is made and no separate pass splits it
// (texture.cpp's resident planes; an EXR input is most of a bake's decode).
#include <string>
#include <vector>

namespace cl::eval {

// Reads the named channels of `path` (half or float, no subsampling, a data window
// of exactly width x height at the origin) into planes: channel c at
// planes + c * width * height, row 0 first. Returns false, having written nothing
// that matters, for anything it does not handle (not an EXR file, deep data, other
// channel types, an error): the caller then reads the file through OIIO.
bool read_exr_planes(const std::string& path, const std::vector<std::string>& channels, int width, int height,
                     float* planes);

}  // namespace cl::eval
