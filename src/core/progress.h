#pragma once
#include <atomic>
#include <chrono>
#include <cstdio>
#include <mutex>
#include <string>

namespace cl {

// A progress bar on stderr for long work (bakes, renders, batches). It draws only
// when stderr is a terminal, so piped and CI output stays quiet. Thread-safe.
class Progress {
public:
    Progress(std::string label, size_t total);
    ~Progress();
    void advance(size_t n = 1);
    void finish();
    static bool enabled();  // stderr is a tty and CLOSURE_LOD_NO_PROGRESS is unset

private:
    void draw(size_t done);
    std::string label_;
    size_t total_;
    std::atomic<size_t> done_{0};
    std::mutex mu_;
    bool active_;
    bool finished_ = false;
    std::chrono::steady_clock::time_point start_, last_draw_;
};

}  // namespace cl
