#pragma once
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

namespace cl::pipeline {

// Stable 64-bit content hashes (XXH3), printed as 16 hex digits. Stable across runs,
// machines and builds, so they can be stored in reports and compared later.
uint64_t hash_bytes(std::string_view bytes, uint64_t seed = 0);
std::optional<uint64_t> hash_file(const std::string& path);
std::string hex64(uint64_t h);

// Accumulates several parts (file contents, option strings) into one hash.
class HashBuilder {
public:
    HashBuilder& add(std::string_view part);
    uint64_t value() const { return h_; }

private:
    uint64_t h_ = 0x636c6f737572656cull;  // "closurel"
};

}  // namespace cl::pipeline
