#include "pipeline/content_hash.h"

#include <xxhash.h>

#include <fmt/format.h>

#include <fstream>
#include <sstream>

namespace cl::pipeline {

uint64_t hash_bytes(std::string_view bytes, uint64_t seed) { return XXH3_64bits_withSeed(bytes.data(), bytes.size(), seed); }

std::optional<uint64_t> hash_file(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) return std::nullopt;
    std::ostringstream ss;
    ss << in.rdbuf();
    return hash_bytes(ss.str());
}

std::string hex64(uint64_t h) { return fmt::format("{:016x}", h); }

HashBuilder& HashBuilder::add(std::string_view part) {
    // Length-prefix each part so that ("ab","c") and ("a","bc") differ.
    uint64_t len = part.size();
    h_ = XXH3_64bits_withSeed(&len, sizeof len, h_);
    h_ = XXH3_64bits_withSeed(part.data(), part.size(), h_);
    return *this;
}

}  // namespace cl::pipeline
