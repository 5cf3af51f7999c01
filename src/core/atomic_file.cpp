#include "core/atomic_file.h"

#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <system_error>

namespace cl {

namespace {
std::filesystem::path temp_name_for(const std::filesystem::path& path) {
    // The temporary keeps the extension so that OIIO picks the right writer.
    std::filesystem::path p = path;
    std::string stem = p.stem().string();
    p.replace_filename("." + stem + ".tmp" + std::to_string(::getpid()) + p.extension().string());
    return p;
}
}  // namespace

std::string write_atomic_with(const std::filesystem::path& path,
                              const std::function<std::string(const std::string&)>& write) {
    std::error_code ec;
    if (path.has_parent_path()) std::filesystem::create_directories(path.parent_path(), ec);
    std::filesystem::path tmp = temp_name_for(path);
    std::string err = write(tmp.string());
    if (!err.empty()) {
        std::filesystem::remove(tmp, ec);
        return err;
    }
    std::filesystem::rename(tmp, path, ec);
    if (ec) {
        std::filesystem::remove(tmp, ec);
        return "cannot rename into " + path.string() + ": " + ec.message();
    }
    return {};
}

std::string write_file_atomic(const std::filesystem::path& path, std::string_view content) {
    return write_atomic_with(path, [&](const std::string& tmp) -> std::string {
        std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
        if (!out) return "cannot open " + tmp + " for writing";
        out.write(content.data(), static_cast<std::streamsize>(content.size()));
        out.flush();
        if (!out) return "write failed for " + tmp;
        return {};
    });
}

}  // namespace cl
