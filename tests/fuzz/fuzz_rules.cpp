// Fuzzes the rule-file parser, compiler and checker with arbitrary bytes.
#include <cstdint>

#include "fuzz_input.h"
#include "rewrite/rule_set.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    cl::SourceManager sm;
    cl::Diagnostics diag(sm);
    auto rs = cl::rw::load_rule_set(fuzz_input_file(data, size, ".rules"), sm, diag);
    (void)rs;
    return 0;
}
