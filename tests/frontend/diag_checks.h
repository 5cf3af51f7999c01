#pragma once
// Checks on reported diagnostics, shared by the front-end error and preprocessor tests.
#include <catch2/catch.hpp>

#include <cstdint>
#include <initializer_list>
#include <string>
#include <string_view>

#include "core/diagnostics.h"

namespace cl::test {

constexpr int kAnyErrorCount = -1;

// Each expected diagnostic ("file:line:col: severity: message", or a prefix of one) is
// among those reported, and there are exactly `errors` errors (unless kAnyErrorCount).
inline void check_reported(const Diagnostics& diag, std::initializer_list<std::string_view> expected,
                           int errors = kAnyErrorCount) {
    const std::string all = diag.format_all();
    INFO("reported:\n" << all);
    for (std::string_view e : expected) {
        INFO("expected: " << e);
        CHECK(all.find(e) != std::string::npos);
    }
    if (errors != kAnyErrorCount) CHECK(diag.error_count() == static_cast<size_t>(errors));
}

// The first error is at line:col (of whichever file) and its message contains `what`.
inline void check_first_error(const Diagnostics& diag, uint32_t line, uint32_t col, std::string_view what) {
    const Diagnostic* first = nullptr;
    for (const Diagnostic& d : diag.all())
        if (d.severity == Severity::Error) {
            first = &d;
            break;
        }
    INFO("reported:\n" << diag.format_all());
    REQUIRE(first);
    CHECK(first->loc.line == line);
    CHECK(first->loc.col == col);
    CHECK(first->message.find(what) != std::string::npos);
}

}  // namespace cl::test
