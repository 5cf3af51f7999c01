#pragma once
// Helpers for the front-end tests: lower a source string or an expression and look at
// the diagnostics (first error's line, column and message).
#include <catch2/catch.hpp>

#include <memory>
#include <string>

#include "algebra/material.h"
#include "core/diagnostics.h"
#include "core/source_manager.h"
#include "frontend/frontend.h"

namespace cl::fetest {

struct Lowered {
    std::unique_ptr<SourceManager> sm = std::make_unique<SourceManager>();
    std::unique_ptr<Diagnostics> diag = std::make_unique<Diagnostics>(*sm);
    std::unique_ptr<Material> m;

    const Diagnostic* first_error() const {
        for (const Diagnostic& d : diag->all())
            if (d.severity == Severity::Error) return &d;
        return nullptr;
    }
    // "line:col: message" of the first error, or "" when there is none.
    std::string error() const {
        const Diagnostic* d = first_error();
        if (!d) return "";
        return std::to_string(d->loc.line) + ":" + std::to_string(d->loc.col) + ": " + d->message;
    }
    std::string file_of_error() const {
        const Diagnostic* d = first_error();
        return d ? sm->name(d->loc.file) : "";
    }
};

// Lowering failed, and its first error is `expected` ("line:col: message").
inline void check_error(const Lowered& r, const std::string& expected) {
    INFO(r.diag->format_all());
    CHECK_FALSE(r.m);
    CHECK(r.error() == expected);
}

inline Lowered lower_source(const std::string& text, const FrontendOptions& opt = {}) {
    Lowered r;
    r.m = load_shader_source("test.osl", text, *r.sm, *r.diag, opt);
    return r;
}

inline Lowered lower_expr(const std::string& text) {
    Lowered r;
    r.m = load_expression(text, *r.sm, *r.diag);
    return r;
}

}  // namespace cl::fetest
