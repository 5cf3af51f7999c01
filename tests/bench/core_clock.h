#pragma once
// The core's effective clock in this run, from a chain of dependent integer adds (one
// cycle each on every x86-64 core of the last decade). This machine is a shared KVM
// guest whose clock and share of the core change from day to day (the same binary's
// rewrite median moved from 1.5 to 2.6 us between two sessions), so a wall-clock
// figure is compared across sessions, and with the paper's 2.6 GHz, in cycles.
#include <algorithm>
#include <chrono>
#include <cstdint>

namespace cl::bench {

// GHz: the fastest of `trials` runs of 16 M adds (the least preempted one); 0 where
// the chain is not available (not x86-64).
inline double core_ghz(int trials = 7) {
#if defined(__x86_64__)
    double best = 0;
    for (int t = 0; t < trials; ++t) {
        constexpr uint64_t kAdds = 16u << 20;
        uint64_t x = 0;
        auto t0 = std::chrono::steady_clock::now();
        for (uint64_t i = 0; i < kAdds; i += 8)
            asm volatile("add $1, %0\n\tadd $1, %0\n\tadd $1, %0\n\tadd $1, %0\n\t"
                         "add $1, %0\n\tadd $1, %0\n\tadd $1, %0\n\tadd $1, %0"
                         : "+r"(x));
        double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        if (x == kAdds && s > 0) best = std::max(best, double(kAdds) / s * 1e-9);
    }
    return best;
#else
    (void)trials;
    return 0;
#endif
}

}  // namespace cl::bench
