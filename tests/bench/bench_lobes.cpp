// Issue 7's figures on the real-world corpus:
//  - the parse and simplify success rate per corpus folder (osl, materialx, cycles,
//    appleseed), with every failure and its first error;
//  - for 5 named MaterialX materials, the lobe count as written (closure calls the
//    shader evaluates), after canonicalisation, and after each target.
//
//   bench_lobes
#include <cstdio>
#include <string>

#include "../corpus/corpus_sweep.h"

using namespace cl;

int main() {
    std::vector<corpus::Outcome> all;
    for (const auto& f : corpus::corpus_shaders()) all.push_back(corpus::sweep_one(f));

    std::printf("bench_lobes: parse and simplify (to %zu targets) per corpus folder\n", corpus::targets().size());
    std::printf("%-10s %7s %7s %7s %10s %10s\n", "folder", "shaders", "parsed", "simpl.", "parse %", "simplify %");
    for (const auto& [folder, r] : corpus::rates(all)) {
        double n = r.shaders ? static_cast<double>(r.shaders) : 1.0;
        std::printf("%-10s %7zu %7zu %7zu %9.1f%% %9.1f%%\n", folder.c_str(), r.shaders, r.parsed, r.simplified,
                    100.0 * r.parsed / n, 100.0 * r.simplified / n);
    }
    for (const corpus::Outcome& o : all) {
        if (o.simplified()) continue;
        std::string why = o.parsed ? o.failed.begin()->first + ": " + o.failed.begin()->second
                                   : o.errors.substr(0, o.errors.find('\n'));
        std::printf("  failed: %s: %s\n", o.rel.c_str(), why.c_str());
    }

    std::printf("\nlobes per material: as written (closure calls evaluated), canonical, after each target\n");
    std::printf("%-48s %8s %9s", "material", "written", "canonical");
    for (const std::string& t : corpus::targets()) std::printf(" %18s", t.c_str());
    std::printf("\n");
    for (const corpus::NamedMaterial& nm : corpus::named_materials()) {
        corpus::Outcome o = corpus::sweep_one(corpus::corpus_dir() / nm.rel);
        if (!o.parsed) {
            std::printf("%-48s does not load: %s\n", nm.label, o.errors.c_str());
            continue;
        }
        std::printf("%-48s %8zu %9zu", nm.label, o.lobes_written, o.lobes_canonical);
        for (const std::string& t : corpus::targets()) {
            auto it = o.lobes_after.find(t);
            if (it == o.lobes_after.end()) std::printf(" %18s", "failed");
            else std::printf(" %18zu", it->second);
        }
        std::printf("   (%s)\n", nm.rel);
    }
    return 0;
}
