// The per-process caches of the front-end (lexed headers, parsed leading headers, the
// prelude) give the same materials as a cold load, and never hide an error.
#include <catch2/catch.hpp>
#include <string>

#include "dag_compare.h"
#include "diag_checks.h"
#include "frontend/frontend.h"
#include "pp_test_util.h"

using namespace cl;

namespace {

struct Load {
    SourceManager sm;
    Diagnostics diag{sm};
    std::unique_ptr<Material> m;
    Load(const std::string& path, const FrontendOptions& opt = {}) : m(load_shader_file(path, sm, diag, opt)) {}
};

bool same_root(const Material& a, const Material& b) {
    test::DagClasses classes;
    std::vector<int> ca = classes.classify(a), cb = classes.classify(b);
    return ca[a.root] == cb[b.root];
}

// A header big enough to be cached: a struct and many small functions.
std::string big_header() {
    std::string h = "#pragma once\nstruct Lobe { closure color c; float w; };\n";
    for (int i = 0; i < 60; ++i)
        h += "float f" + std::to_string(i) + "(float x) { return x * " + std::to_string(i) + ".0 + HEADER_BIAS; }\n";
    return h;
}

}  // namespace

TEST_CASE("a cached header gives the same material as the first load", "[cache]") {
    const std::string mx = std::string(CL_SHARED_DIR) + "/corpus/materialx/osl/standard_surface_plastic.osl";
    Load first(mx), second(mx), third(mx);
    REQUIRE(first.m);
    REQUIRE(second.m);
    REQUIRE(third.m);
    CHECK(same_root(*first.m, *second.m));
    CHECK(same_root(*first.m, *third.m));
    CHECK(check_invariants(*second.m).empty());
}

TEST_CASE("a header whose tokens change with a macro is parsed again", "[cache]") {
    test::ScratchDir dir;
    dir.write("lib.h", big_header());
    std::string shader = dir.write("s.osl",
                                   "#include \"lib.h\"\nshader s() {\n    Lobe l = Lobe(diffuse(N), f3(1.0));\n"
                                   "    Ci = l.w * l.c;\n}\n");
    FrontendOptions zero, one;
    zero.defines = {{"HEADER_BIAS", "0.0"}};
    one.defines = {{"HEADER_BIAS", "1.0"}};
    Load a(shader, zero), b(shader, one), a2(shader, zero);
    INFO(a.diag.format_all() << b.diag.format_all());
    REQUIRE(a.m);
    REQUIRE(b.m);
    REQUIRE(a2.m);
    CHECK(same_root(*a.m, *a2.m));
    CHECK_FALSE(same_root(*a.m, *b.m));  // weight 3 vs 4
    auto [w, base] = b.m->split_scale(b.m->root);
    float v[3];
    REQUIRE(w != kNoTerm);
    REQUIRE(b.m->const_value(w, v));
    CHECK(v[0] == 4.0f);
}

TEST_CASE("an error in a header is reported on every load, cached or not", "[cache]") {
    test::ScratchDir dir;
    dir.write("bad.h", big_header() + "float broken(float x) { return x +; }\n");
    std::string shader = dir.write("s.osl", "#include \"bad.h\"\nshader s() { Ci = f1(1.0) * diffuse(N); }\n");
    FrontendOptions opt;
    opt.defines = {{"HEADER_BIAS", "0.0"}};
    for (int i = 0; i < 2; ++i) {
        Load l(shader, opt);
        CHECK_FALSE(l.m);
        test::check_reported(l.diag, {"bad.h:63:35: error: expected an expression, found ';'"}, 1);
    }
}
