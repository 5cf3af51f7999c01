// rulegen RULES NAME OUT.cpp: compiles a rule file's programs to C++ (compiled_rules.h).
// Run by the build for every rule file of rules/; exits 2 with the checker's messages
// if the file does not load.
#include <fmt/format.h>

#include <cstdio>

#include "core/atomic_file.h"
#include "rewrite/compiled_rules.h"

int main(int argc, char** argv) {
    if (argc != 4) {
        fmt::print(stderr, "usage: rulegen RULES NAME OUT.cpp\n");
        return 2;
    }
    cl::SourceManager sm;
    cl::Diagnostics diag(sm);
    auto rs = cl::rw::load_rule_set(argv[1], sm, diag);
    diag.print(stderr);
    if (!rs) return 2;
    if (rs->pcode.empty()) {
        fmt::print(stderr, "{}: error: the rule set has no programs to compile\n", argv[1]);
        return 2;
    }
    if (std::string err = cl::write_file_atomic(argv[3], cl::rw::programs_as_cpp(*rs, argv[2])); !err.empty()) {
        fmt::print(stderr, "rulegen: {}\n", err);
        return 2;
    }
    return 0;
}
