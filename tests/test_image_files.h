#pragma once
// Test inputs written as image files: one helper instead of an OIIO writer per test.
#include <catch2/catch.hpp>

#include <OpenImageIO/imageio.h>

#include <string>

namespace cl::test {

// Writes a w x h image of nc float channels (`px`, rows from the top, channels
// interleaved) to `path` as float, in the format its extension names; fails the test if
// OIIO cannot write it.
inline void write_float_image(const std::string& path, int w, int h, int nc, const float* px) {
    auto out = OIIO::ImageOutput::create(path);
    REQUIRE(out);
    REQUIRE(out->open(path, OIIO::ImageSpec(w, h, nc, OIIO::TypeDesc::FLOAT)));
    REQUIRE(out->write_image(OIIO::TypeDesc::FLOAT, px));
    REQUIRE(out->close());
}

}  // namespace cl::test
