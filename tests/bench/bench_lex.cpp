// Lexer and preprocessor throughput on a 50 MB input (issue 2: "a 50 MB file").
// Inputs: a corpus MaterialX shader repeated to 50 MB (real text: comments, #include,
// #if, macros) and a dense synthetic line (tokens every 2.9 bytes, the worst case).
// Prints medians over 5 runs (wall and process CPU time) and MB/s; the anchor is the
// issue's budget of one second for 50 MB (ratio < 1 is faster than the budget).
// Each run includes registering the text (a 50 MB copy) and freeing the tokens.
//
//   bench_lex [runs]
#include <algorithm>
#include <chrono>
#include <ctime>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "core/diagnostics.h"
#include "core/source_manager.h"
#include "frontend/lexer.h"
#include "frontend/preprocessor.h"

using namespace cl;

namespace {

constexpr size_t kTarget = 50'000'000;
const std::string kCorpus = std::string(CL_SHARED_DIR) + "/corpus";

std::string repeat_to_size(const std::string& unit) {
    std::string big;
    big.reserve(kTarget + unit.size());
    while (big.size() < kTarget) big += unit;
    return big;
}

template <class F>
void measure(const char* what, const std::string& input_name, size_t bytes, int runs, F&& f) {
    // Wall time and process CPU time: on a loaded machine the CPU time is the figure
    // that does not depend on the other processes.
    std::vector<double> wall, cpu;
    size_t tokens = 0;
    for (int i = 0; i < runs; ++i) {
        auto t0 = std::chrono::steady_clock::now();
        std::clock_t c0 = std::clock();
        tokens = f();
        cpu.push_back(static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC);
        wall.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    }
    std::sort(wall.begin(), wall.end());
    std::sort(cpu.begin(), cpu.end());
    double median = wall[wall.size() / 2], cpu_median = cpu[cpu.size() / 2];
    std::printf("%-10s %-33s %5.1f MB %9zu tok  wall median %.3f s (min %.3f)  cpu median %.3f s  "
                "%6.1f MB/s cpu  ratio to 1 s budget %.2f\n",
                what, input_name.c_str(), static_cast<double>(bytes) / 1e6, tokens, median, wall.front(),
                cpu_median, static_cast<double>(bytes) / 1e6 / cpu_median, cpu_median / 1.0);
}

}  // namespace

int main(int argc, char** argv) {
    int runs = argc > 1 ? std::max(1, std::atoi(argv[1])) : 5;
    std::string shader = kCorpus + "/materialx/osl/standard_surface_default.osl";
    std::ifstream in(shader, std::ios::binary);
    if (!in) {
        std::fprintf(stderr, "error: cannot read %s\n", shader.c_str());
        return 1;
    }
    std::stringstream ss;
    ss << in.rdbuf();
    std::string real = repeat_to_size(ss.str());
    std::string dense = repeat_to_size("color c = mix(a, b, 0.25) * texture(\"t.tx\", u, v); // n\n");

    for (const auto& [name, text] : {std::pair<std::string, const std::string*>{"standard_surface_default.osl x N", &real},
                                     {"dense synthetic line x N", &dense}}) {
        measure("lex", name, text->size(), runs, [&] {
            SourceManager sm;
            Diagnostics diag(sm);
            uint32_t id = sm.add("bench.osl", *text);
            return lex(id, sm, diag).size();
        });
    }
    measure("preprocess", "standard_surface_default.osl x N", real.size(), runs, [&] {
        SourceManager sm;
        Diagnostics diag(sm);
        // Registered under the corpus folder so the includes resolve as in the corpus.
        uint32_t id = sm.add(kCorpus + "/materialx/osl/bench.osl", real);
        PreprocessOptions opt;
        opt.include_dirs = {kCorpus + "/materialx/include", kCorpus + "/osl/include"};
        TokenList toks = preprocess(id, sm, diag, opt);
        if (diag.has_errors()) diag.print();
        return toks.size();
    });
    return 0;
}
