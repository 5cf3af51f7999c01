#pragma once
// The parsers take file paths (they resolve includes relative to them), so each input
// is written to one reused file in a private RAM folder.
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <string>

inline std::string fuzz_input_file(const uint8_t* data, size_t size, const char* ext) {
    static const std::string path = [&] {
        std::string dir = access("/dev/shm", W_OK) == 0 ? "/dev/shm" : "/tmp";
        return dir + "/closure_lod_fuzz_" + std::to_string(getpid()) + ext;
    }();
    std::FILE* f = std::fopen(path.c_str(), "wb");
    if (f) {
        std::fwrite(data, 1, size, f);
        std::fclose(f);
    }
    return path;
}
