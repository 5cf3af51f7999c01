// Fuzzes the preprocessor, lexer, parser and lowering with arbitrary bytes, as a
// shader file and as a -e closure expression. Any crash, hang or sanitizer report is
// a bug; diagnostics are the expected outcome for garbage.
#include <cstdint>
#include <string_view>

#include "frontend/frontend.h"
#include "fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    {
        cl::SourceManager sm;
        cl::Diagnostics diag(sm);
        cl::FrontendOptions opt;
        opt.include_dirs = {};  // no include folders: includes must fail cleanly
        auto m = cl::load_shader_file(fuzz_input_file(data, size, ".osl"), sm, diag, opt);
        if (m && !cl::check_invariants(*m).empty()) __builtin_trap();
    }
    {
        cl::SourceManager sm;
        cl::Diagnostics diag(sm);
        auto m = cl::load_expression(std::string_view(reinterpret_cast<const char*>(data), size), sm, diag);
        if (m && !cl::check_invariants(*m).empty()) __builtin_trap();
    }
    return 0;
}
