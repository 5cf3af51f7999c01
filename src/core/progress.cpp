#include "core/progress.h"

#include <unistd.h>

#include <cstdlib>

namespace cl {

bool Progress::enabled() {
    return ::isatty(STDERR_FILENO) && std::getenv("CLOSURE_LOD_NO_PROGRESS") == nullptr;
}

Progress::Progress(std::string label, size_t total)
    : label_(std::move(label)), total_(total ? total : 1), active_(enabled()) {
    start_ = last_draw_ = std::chrono::steady_clock::now();
}

Progress::~Progress() { finish(); }

void Progress::advance(size_t n) {
    size_t d = done_.fetch_add(n) + n;
    if (!active_) return;
    auto now = std::chrono::steady_clock::now();
    std::lock_guard<std::mutex> lock(mu_);
    if (now - last_draw_ < std::chrono::milliseconds(100) && d < total_) return;
    last_draw_ = now;
    draw(d);
}

void Progress::draw(size_t done) {
    if (done > total_) done = total_;
    const int width = 30;
    int filled = static_cast<int>(width * done / total_);
    double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    std::string bar(filled, '#');
    bar.resize(width, '.');
    std::fprintf(stderr, "\r%s [%s] %zu/%zu %.1fs", label_.c_str(), bar.c_str(), done, total_, secs);
    std::fflush(stderr);
}

void Progress::finish() {
    if (!active_ || finished_) return;
    std::lock_guard<std::mutex> lock(mu_);
    finished_ = true;
    draw(done_.load());
    std::fputc('\n', stderr);
}

}  // namespace cl
