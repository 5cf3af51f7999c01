#pragma once
#include <filesystem>
#include <functional>
#include <string>
#include <string_view>

namespace cl {

// Writes `content` to `path` through a temporary file in the same folder, then
// renames it into place, so a failure never leaves a half-written output.
// Returns an empty string on success, else the error message.
std::string write_file_atomic(const std::filesystem::path& path, std::string_view content);

// For writers that need a file name (OIIO): `write(tmp_path)` writes the temporary
// file and returns an error message or "". On success it is renamed to `path`; on
// failure it is removed.
std::string write_atomic_with(const std::filesystem::path& path,
                              const std::function<std::string(const std::string& tmp_path)>& write);

}  // namespace cl
