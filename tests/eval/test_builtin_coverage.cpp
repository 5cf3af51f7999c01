// Walks the front-end's list of built-ins (algebra/builtins.h: every function and
// operator the front-end accepts) and compiles an OSL use of each with the evaluator:
// a built-in added to the list without an evaluator case, or without an entry here,
// fails this test. The table of src/eval/README.md lists the same names.
#include <catch2/catch.hpp>


#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <string>

#include "../test_image_files.h"
#include "algebra/builtins.h"
#include "eval/texture.h"
#include "eval_test_util.h"
#include "frontend/frontend.h"

using namespace cl;
using namespace cl::eval;
namespace fs = std::filesystem;

namespace {

// An OSL expression using the built-in, of type float ("f") or colour ("c"). The
// arguments vary (u, v, P) so that the front-end cannot fold the call away.
struct Use {
    char out;
    std::string expr;
};

const std::map<std::string, Use>& uses() {
    static const std::map<std::string, Use> m = {
        {"__neg", {'f', "-u"}},
        {"__add", {'f', "u + v"}},
        {"__sub", {'f', "u - v"}},
        {"__mul", {'f', "u * v"}},
        {"__div", {'f', "u / v"}},
        {"__mod", {'f', "float(int(u * 9) % 4)"}},
        {"__eq", {'f', "float(u == v)"}},
        {"__ne", {'f', "float(u != v)"}},
        {"__lt", {'f', "float(u < v)"}},
        {"__le", {'f', "float(u <= v)"}},
        {"__gt", {'f', "float(u > v)"}},
        {"__ge", {'f', "float(u >= v)"}},
        {"__and", {'f', "float(u > 0.5 && v > 0.5)"}},
        {"__or", {'f', "float(u > 0.5 || v > 0.5)"}},
        {"__not", {'f', "float(!(u > 0.5))"}},
        {"__select", {'f', "u > 0.5 ? u : v * 2"}},
        {"__triple", {'c', "color(u, v, 0.5)"}},
        {"__cast", {'f', "float(int(u * 4))"}},
        {"__comp", {'f', "P[1]"}},
        {"__matrix", {'c', "color(transform(matrix(2, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, u, 0, 0, 1), P))"}},
        {"__bitand", {'f', "float(int(u * 8) & 3)"}},
        {"__bitor", {'f', "float(int(u * 8) | 3)"}},
        {"__bitxor", {'f', "float(int(u * 8) ^ int(v * 8))"}},
        {"__shl", {'f', "float(int(u * 8) << 2)"}},
        {"__shr", {'f', "float(int(u * 8) >> 1)"}},
        {"__bitnot", {'f', "float(~int(u * 8))"}},
        {"sin", {'f', "sin(u)"}},
        {"cos", {'f', "cos(u)"}},
        {"tan", {'f', "tan(u)"}},
        {"asin", {'f', "asin(u)"}},
        {"acos", {'f', "acos(u)"}},
        {"atan", {'f', "atan(u)"}},
        {"atan2", {'f', "atan2(u, v)"}},
        {"sinh", {'f', "sinh(u)"}},
        {"cosh", {'f', "cosh(u)"}},
        {"tanh", {'f', "tanh(u)"}},
        {"exp", {'f', "exp(u)"}},
        {"exp2", {'f', "exp2(u)"}},
        {"expm1", {'f', "expm1(u)"}},
        {"log", {'f', "log(u) + log(v, 2)"}},
        {"log2", {'f', "log2(u)"}},
        {"log10", {'f', "log10(u)"}},
        {"pow", {'f', "pow(u, v)"}},
        {"sqrt", {'f', "sqrt(u)"}},
        {"inversesqrt", {'f', "inversesqrt(u)"}},
        {"cbrt", {'f', "cbrt(u)"}},
        {"abs", {'f', "abs(u - v)"}},
        {"fabs", {'f', "fabs(u - v)"}},
        {"sign", {'f', "sign(u - v)"}},
        {"floor", {'f', "floor(u * 4)"}},
        {"ceil", {'f', "ceil(u * 4)"}},
        {"round", {'f', "round(u * 4)"}},
        {"trunc", {'f', "trunc(u * 4)"}},
        {"fmod", {'f', "fmod(u, v)"}},
        {"min", {'f', "min(u, v)"}},
        {"max", {'f', "max(u, v)"}},
        {"clamp", {'f', "clamp(u, v, 0.8)"}},
        {"mix", {'f', "mix(u, v, P[0])"}},
        {"step", {'f', "step(u, v)"}},
        {"smoothstep", {'f', "smoothstep(u, 0.9, v)"}},
        {"linearstep", {'f', "linearstep(u, 0.9, v)"}},
        {"smooth_linearstep", {'f', "smooth_linearstep(u, 0.9, v, 0.1)"}},
        {"radians", {'f', "radians(u)"}},
        {"degrees", {'f', "degrees(u)"}},
        {"hypot", {'f', "hypot(u, v) + hypot(u, v, P[0])"}},
        {"erf", {'f', "erf(u)"}},
        {"erfc", {'f', "erfc(u)"}},
        {"isnan", {'f', "float(isnan(u))"}},
        {"isinf", {'f', "float(isinf(u))"}},
        {"isfinite", {'f', "float(isfinite(u))"}},
        {"dot", {'f', "dot(P, N)"}},
        {"cross", {'c', "color(cross(P, N))"}},
        {"length", {'f', "length(P)"}},
        {"distance", {'f', "distance(P, N)"}},
        {"normalize", {'c', "color(normalize(P))"}},
        {"faceforward", {'c', "color(faceforward(N, I))"}},
        {"reflect", {'c', "color(reflect(I, N))"}},
        {"refract", {'c', "color(refract(I, N, 1.3))"}},
        {"rotate", {'c', "color(rotate(P, u, point(0, 0, 0), point(0, 0, 1)))"}},
        {"luminance", {'f', "luminance(color(u, v, 0.5))"}},
        {"transform", {'c', "color(transform(\"object\", P))"}},
        {"transformc", {'c', "transformc(\"hsv\", color(u, v, 0.5))"}},
        {"blackbody", {'c', "blackbody(1000 + 5000 * u)"}},
        {"wavelength_color", {'c', "wavelength_color(400 + 300 * u)"}},
        {"noise", {'f', "noise(P) + noise(\"gabor\", P, \"bandwidth\", 2.0)"}},
        {"snoise", {'f', "snoise(P) + snoise(\"simplex\", u, v)"}},
        {"pnoise", {'f', "pnoise(P, point(4, 4, 4)) + pnoise(\"gabor\", u, v, 2, 2)"}},
        {"psnoise", {'f', "psnoise(\"simplex\", P, point(2, 2, 2)) + psnoise(\"hash\", u, 4)"}},
        {"cellnoise", {'f', "cellnoise(P)"}},
        {"hashnoise", {'f', "hashnoise(P)"}},
        {"texture", {'c', "texture(\"@/grid.exr\", u, v, \"blur\", 0.1 * v)"}},
        {"texture3d", {'c', "texture3d(\"@/grid.exr\", P)"}},
        {"environment", {'c', "environment(\"@/grid.exr\", I)"}},
        {"Dx", {'f', "Dx(u)"}},
        {"Dy", {'f', "Dy(u)"}},
        {"area", {'f', "area(P) + u"}},
        {"filterwidth", {'f', "filterwidth(u) + u"}},
        {"calculatenormal", {'c', "color(calculatenormal(P))"}},
        {"backfacing", {'f', "float(backfacing())"}},
        {"raytype", {'f', "float(raytype(\"camera\")) * u"}},
        {"getattribute", {'f', "getattribute(\"object:id\", f) * u"}},
        {"surfacearea", {'f', "surfacearea() + u"}},
    };
    return m;
}

// Whether a Call of fn is among the terms that root depends on.
bool uses_fn(const Material& m, TermId root, Fn fn) {
    std::vector<TermId> stack{root};
    std::vector<uint8_t> seen(m.size(), 0);
    while (!stack.empty()) {
        TermId id = stack.back();
        stack.pop_back();
        if (seen[id]) continue;
        seen[id] = 1;
        const Term& t = m.term(id);
        if (t.op == Op::Call && t.fn() == fn) return true;
        if (t.op == Op::Param) {
            const ShaderParam& p = m.params.at(static_cast<size_t>(t.ival));
            if (p.default_value != kNoTerm) stack.push_back(p.default_value);
        }
        for (TermId k : m.kids(id)) stack.push_back(k);
    }
    return false;
}

std::string write_grid(const fs::path& dir) {
    const std::string path = (dir / "grid.exr").string();
    float px[4 * 4 * 3];
    for (int i = 0; i < 48; ++i) px[i] = float(i % 7) * 0.125f;
    cl::test::write_float_image(path, 4, 4, 3, px);
    return path;
}

}  // namespace

TEST_CASE("every built-in the front-end accepts compiles in the evaluator", "[eval][builtins][coverage]") {
    const fs::path dir = test::process_temp_dir("coverage");
    write_grid(dir);
    TextureCache cache;
    CompileOptions opt;
    opt.textures = &cache;
    opt.texture_roots = {dir.string()};
    // Not a value: an array literal is only ever a closure argument (the front-end
    // unrolls arrays everywhere else), and closure arguments of array type are never
    // baked or evaluated (bake/targets.h takes numeric arguments only).
    const std::set<Fn> not_values = {Fn::MakeArray};
    size_t compiled = 0;
    for (size_t f = 0; f < size_t(Fn::Count); ++f) {
        const BuiltinInfo& b = builtin_info(Fn(f));
        const std::string name(b.name);
        INFO("built-in " << name);
        if (not_values.count(Fn(f))) continue;
        auto it = uses().find(name);
        REQUIRE(it != uses().end());  // a new built-in needs a use here and a row in README.md
        std::string expr = it->second.expr;
        for (size_t at; (at = expr.find('@')) != std::string::npos;) expr.replace(at, 1, dir.string());
        const std::string src = "shader cover(output float f = 0, output color c = 0) {\n    " +
                                std::string(1, it->second.out) + " = " + expr + ";\n}\n";
        SourceManager sm;
        Diagnostics diag(sm);
        auto m = load_shader_source("cover.osl", src, sm, diag);
        INFO(src << diag.format_all());
        REQUIRE(m);
        const TermId root = m->outputs.at(it->second.out == 'f' ? 0 : 1).value;
        CHECK(uses_fn(*m, root, Fn(f)));
        std::vector<TermId> roots = {root};
        Program p = Program::compile(*m, roots, opt);
        // One point, so that the run is exercised too (texture lookups included).
        const float u = 0.3f, v = 0.6f;
        Inputs in;
        in.n = 1, in.u = &u, in.v = &v;
        test::Outputs out = test::run_roots(p, in);
        for (int c = 0; c < p.root_channels(0); ++c) CHECK(std::isfinite(out[0][size_t(c)][0]));
        ++compiled;
    }
    CHECK(compiled + not_values.size() == size_t(Fn::Count));
}

TEST_CASE("arrays: parameters, constant and varying indices, arraylength", "[eval][builtins][arrays]") {
    const char* src = R"(shader arr(float w[3] = {0.25, 0.5, 2.0}, color cs[2] = {color(1, 0, 0), color(0, 0, 1)},
                                    output float f = 0, output color c = 0) {
    int i = int(u * 3);
    f = w[1] + w[i] * arraylength(w);
    c = cs[int(v * 2)] + cs[0];
})";
    SourceManager sm;
    Diagnostics diag(sm);
    auto m = load_shader_source("arr.osl", src, sm, diag);
    INFO(diag.format_all());
    REQUIRE(m);
    std::vector<TermId> roots = {m->outputs[0].value, m->outputs[1].value};
    // u spans below 0 and past the end: the index clamps to the first and last element.
    const std::vector<float> us = {-0.5f, 0.1f, 0.4f, 0.7f, 0.99f, 1.7f}, vs = {0.2f, 0.7f, -1.0f, 0.5f, 0.49f, 3.0f};
    Inputs in;
    in.n = us.size(), in.u = us.data(), in.v = vs.data();
    test::Outputs out = test::run_roots(*m, roots, in);
    const float w[3] = {0.25f, 0.5f, 2.0f};
    for (size_t k = 0; k < us.size(); ++k) {
        const int i = std::clamp(int(us[k] * 3), 0, 2);
        CHECK(out[0][0][k] == 0.5f + w[i] * 3.0f);
        const int j = std::clamp(int(vs[k] * 2), 0, 1);
        CHECK(out[1][0][k] == 1.0f + (j == 0 ? 1.0f : 0.0f));
        CHECK(out[1][2][k] == (j == 1 ? 1.0f : 0.0f));
    }
    // arraylength of a non-array is a located error.
    auto bad = load_shader_source("bad.osl", "shader b(output float f = 0) { f = arraylength(u); }", sm, diag);
    CHECK_FALSE(bad);
    CHECK_THAT(diag.format_all(), Catch::Contains("bad.osl:1:36: error: arraylength() takes one array argument"));
}
