#include <fmt/format.h>

#include <algorithm>
#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "algebra/material.h"
#include "emit/emit_json.h"
#include "emit/emit_osl.h"
#include "emit/emit_tree.h"
#include "emit/expr_printer.h"

using namespace cl;

namespace {

// A catalog closure with the given positional arguments and its keyword defaults.
TermId make_closure(Material& m, const char* name, std::vector<TermId> args,
                    std::vector<std::pair<const char*, TermId>> keywords = {}) {
    int id = m.closure_id(name);
    REQUIRE(id >= 0);
    const ClosureDecl& d = m.closure_decl(static_cast<uint32_t>(id));
    REQUIRE(args.size() == d.params.size());
    for (const ClosureParam& k : d.keywords) {
        TermId v = k.type == Type::String ? m.const_string(k.str_default)
                   : k.type == Type::Int  ? m.const_int(static_cast<int>(k.num_default))
                                          : m.const_float(static_cast<float>(k.num_default));
        for (auto& [kn, kv] : keywords)
            if (k.name == kn) v = kv;
        args.push_back(v);
    }
    return m.closure(static_cast<uint32_t>(id), args);
}

std::string expr(const Material& m, TermId id) {
    emit::ExprPrinter p(m, [](TermId) -> const std::string* { return nullptr; });
    return p.print(id);
}

struct Globals {
    TermId u, v, P, N;
    explicit Globals(Material& m)
        : u(m.global(GlobalId::u)), v(m.global(GlobalId::v)), P(m.global(GlobalId::P)),
          N(m.global(GlobalId::N)) {}
};

}  // namespace

TEST_CASE("emit: constants print exactly and as the right literal kind", "[emit]") {
    Material m;
    CHECK(expr(m, m.const_float(1.0f)) == "1.0");
    CHECK(expr(m, m.const_float(0.1f)) == "0.1");
    CHECK(expr(m, m.const_float(1e-7f)) == "1e-07");
    CHECK(expr(m, m.const_float(3.4028235e38f)) == "3.4028235e+38");
    CHECK(expr(m, m.const_float(-2.5f)) == "-2.5");
    CHECK(expr(m, m.const_int(7)) == "7");
    CHECK(expr(m, m.const_int(-2147483647 - 1)) == "(-2147483647 - 1)");
    CHECK(expr(m, m.const_color(0.5f, 0.5f, 0.5f)) == "color(0.5)");
    CHECK(expr(m, m.const_triple(Type::Vector, 1, 0, 0.25f)) == "vector(1.0, 0.0, 0.25)");
    CHECK(expr(m, m.const_string("a\"b\\c\n\x01")) == "\"a\\\"b\\\\c\\n\\001\"");
    // Every float prints back to the same float.
    for (float f : {0.3f, 1.0f / 3.0f, 1e-30f, 123456.789f, 0.7f})
        CHECK(std::stof(emit::osl_float(f)) == f);
}

TEST_CASE("emit: operators print with minimal parentheses", "[emit]") {
    Material m;
    Globals g(m);
    auto call = [&](Fn fn, std::initializer_list<TermId> a) { return m.call(fn, Type::Float, a); };
    TermId uv = call(Fn::Add, {g.u, g.v});
    CHECK(expr(m, call(Fn::Mul, {uv, g.u})) == "(u + v) * u");
    CHECK(expr(m, call(Fn::Mul, {g.u, uv})) == "u * (u + v)");
    CHECK(expr(m, call(Fn::Sub, {g.u, call(Fn::Sub, {g.v, g.u})})) == "u - (v - u)");
    CHECK(expr(m, call(Fn::Sub, {call(Fn::Sub, {g.u, g.v}), g.u})) == "u - v - u");
    CHECK(expr(m, call(Fn::Add, {call(Fn::Mul, {g.u, g.v}), call(Fn::Div, {g.v, g.u})})) ==
          "u * v + v / u");
    CHECK(expr(m, call(Fn::Div, {g.u, call(Fn::Mul, {g.u, g.v})})) == "u / (u * v)");
    CHECK(expr(m, call(Fn::Neg, {uv})) == "-(u + v)");
    // (built raw: the builder folds -(-u) to u)
    TermId neg_u = m.intern(Op::Call, Type::Float, static_cast<int32_t>(Fn::Neg), nullptr, std::span<const TermId>(&g.u, 1));
    CHECK(expr(m, m.intern(Op::Call, Type::Float, static_cast<int32_t>(Fn::Neg), nullptr,
                           std::span<const TermId>(&neg_u, 1))) == "-(-u)");
    CHECK(expr(m, call(Fn::Mul, {g.u, m.const_float(-2.5f)})) == "u * -2.5");
    TermId lt = m.call(Fn::Lt, Type::Int, {g.u, g.v});
    TermId sel = call(Fn::Select, {lt, g.u, g.v});
    CHECK(expr(m, sel) == "u < v ? u : v");
    CHECK(expr(m, call(Fn::Add, {sel, g.u})) == "(u < v ? u : v) + u");
    TermId nested = call(Fn::Select, {lt, g.u, sel});
    CHECK(expr(m, nested) == "u < v ? u : u < v ? u : v");
    TermId or_ = m.call(Fn::Or, Type::Int, {lt, m.call(Fn::Gt, Type::Int, {g.u, g.v})});
    CHECK(expr(m, m.call(Fn::And, Type::Int, {or_, lt})) == "(u < v || u > v) && u < v");
    CHECK(expr(m, m.call(Fn::Not, Type::Int, {lt})) == "!(u < v)");
    TermId pn = m.call(Fn::Add, Type::Point, {g.P, g.N});
    CHECK(expr(m, m.call(Fn::Comp, Type::Float, {pn, m.const_int(1)})) == "(P + N)[1]");
    CHECK(expr(m, m.call(Fn::Comp, Type::Float, {g.P, m.const_int(2)})) == "P[2]");
    CHECK(expr(m, m.call(Fn::MakeTriple, Type::Color, {g.u, g.v, m.const_float(0.5f)})) ==
          "color(u, v, 0.5)");
    CHECK(expr(m, m.call(Fn::Cast, Type::Color, {g.u})) == "color(u)");
    CHECK(expr(m, m.call(Fn::Clamp, Type::Float, {uv, m.const_float(0), m.const_float(1)})) ==
          "clamp(u + v, 0.0, 1.0)");
    TermId bits = m.call(Fn::BitXor, Type::Int, {m.call(Fn::Cast, Type::Int, {g.u}),
                                                 m.call(Fn::Cast, Type::Int, {g.v})});
    CHECK(expr(m, m.call(Fn::BitAnd, Type::Int, {bits, m.const_int(1)})) ==
          "(int(u) ^ int(v)) & 1");
}

TEST_CASE("emit: closures, weights, sums, layers and keywords", "[emit]") {
    Material m;
    Globals g(m);
    TermId d = make_closure(m, "diffuse", {g.N});
    CHECK(expr(m, d) == "diffuse(N)");
    CHECK(expr(m, m.scale(m.const_float(0.5f), d)) == "0.5 * diffuse(N)");
    CHECK(expr(m, m.scale(m.const_color(1, 0.5f, 0.25f), d)) ==
          "color(1.0, 0.5, 0.25) * diffuse(N)");
    CHECK(expr(m, m.scale(m.const_float(-1), d)) == "(-1.0) * diffuse(N)");
    TermId uv = m.call(Fn::Add, Type::Float, {g.u, g.v});
    CHECK(expr(m, m.scale(uv, d)) == "color(u + v) * diffuse(N)");
    CHECK(expr(m, m.null_closure()) == "0");

    TermId v0 = m.const_triple(Type::Vector, 0, 0, 0);
    TermId one = m.const_color(1, 1, 1);
    TermId f = m.const_float(0.2f);
    TermId ggx = m.const_string("ggx");
    TermId plain = make_closure(m, "dielectric_bsdf", {g.N, v0, one, one, f, f, m.const_float(1.5f), ggx});
    CHECK(expr(m, plain) == "dielectric_bsdf(N, vector(0.0), color(1.0), color(1.0), 0.2, 0.2, 1.5, \"ggx\")");
    TermId film = make_closure(m, "dielectric_bsdf", {g.N, v0, one, one, f, f, m.const_float(1.5f), ggx},
                               {{"thinfilm_thickness", m.const_float(0.3f)}, {"label", m.const_string("coat")}});
    CHECK(expr(m, film) ==
          "dielectric_bsdf(N, vector(0.0), color(1.0), color(1.0), 0.2, 0.2, 1.5, \"ggx\", "
          "\"thinfilm_thickness\", 0.3, \"label\", \"coat\")");

    TermId on = make_closure(m, "oren_nayar_diffuse_bsdf", {g.N, one, m.const_float(0.5f)});
    TermId lay = m.layer(film, on);
    CHECK(expr(m, lay).rfind("layer(dielectric_bsdf(", 0) == 0);
    TermId s = m.add(m.scale(m.const_float(0.5f), d), m.scale(m.const_float(0.25f), lay));
    std::string text = expr(m, s);
    // Canonical order is the material's; both summands are there, joined by " + ".
    CHECK(text.find("0.5 * diffuse(N)") != std::string::npos);
    CHECK(text.find("0.25 * layer(") != std::string::npos);
    CHECK(text.find(") + ") != std::string::npos);
}

TEST_CASE("emit: OSL source with parameters, shared locals and outputs", "[emit]") {
    Material m;
    Globals g(m);
    m.name = "wood";
    m.kind = "shader";
    ShaderParam kd;
    kd.name = "Kd";
    kd.type = Type::Float;
    kd.default_value = m.const_float(0.8f);
    kd.metadata = {{"help", "diffuse weight"}, {"min", "0"}};
    m.params.push_back(kd);
    TermId tex = m.call(Fn::Texture, Type::Color, {m.const_string("wood.tx"), g.u, g.v});
    TermId shade = m.call(Fn::Mul, Type::Color, {tex, m.const_color(0.5f, 0.5f, 0.5f)});
    TermId c = m.add(m.scale(shade, make_closure(m, "diffuse", {g.N})),
                     m.scale(tex, make_closure(m, "oren_nayar_diffuse_bsdf", {g.N, shade, m.const_float(0.5f)})));
    ShaderParam out;
    out.name = "bsdf";
    out.type = Type::Closure;
    out.is_output = true;
    out.default_value = m.null_closure();
    m.params.push_back(out);
    m.outputs.push_back({"bsdf", c});
    m.root = c;
    std::string src = emit_osl(m);
    INFO(src);
    CHECK(src.rfind(
              "shader wood(\n"
              "    float Kd = 0.8 [[ string help = \"diffuse weight\", int min = 0 ]],\n"
              "    output closure color bsdf = 0)\n{\n",
              0) == 0);
    std::string t_tex = "t0", t_shade = "t1";  // numbered in id order
    size_t decl_tex = src.find("    color " + t_tex + " = texture(\"wood.tx\", u, v);\n");
    size_t decl_shade = src.find("    color " + t_shade + " = " + t_tex + " * color(0.5);\n");
    CHECK(decl_tex != std::string::npos);
    CHECK(decl_shade != std::string::npos);
    CHECK(decl_tex < decl_shade);  // id order
    CHECK(src.find("bsdf = ") != std::string::npos);
    CHECK(src.find(t_shade + " * diffuse(N)") != std::string::npos);
    CHECK(src.find(t_tex + " * oren_nayar_diffuse_bsdf(N, " + t_shade + ", 0.5)") != std::string::npos);
    CHECK(src.substr(src.size() - 4) == ";\n}\n");
}

TEST_CASE("emit: a bare expression prints as a surface setting Ci", "[emit]") {
    Material m;
    Globals g(m);
    m.kind = "expr";
    TermId c = m.scale(m.const_float(0.5f), make_closure(m, "diffuse", {g.N}));
    m.outputs.push_back({"Ci", c});
    m.root = c;
    CHECK(emit_osl(m) == "surface expr()\n{\n    Ci = 0.5 * diffuse(N);\n}\n");
}

TEST_CASE("emit: opaque closures get a prototype", "[emit]") {
    Material m;
    Globals g(m);
    ClosureDecl d;
    d.name = "thinlayer";
    d.flags = kOpaque;
    d.section = "shader";
    ClosureParam pn, pt;
    pn.name = "N";
    pn.type = Type::Normal;
    pt.name = "thickness";
    pt.type = Type::Float;
    d.params = {pn, pt};
    uint32_t id = m.add_opaque_closure(d);
    TermId args[] = {g.N, m.const_float(0.1f)};
    TermId c = m.closure(id, args);
    m.kind = "surface";
    m.name = "glass";
    m.outputs.push_back({"Ci", c});
    m.root = c;
    CHECK(emit_osl(m) ==
          "closure color thinlayer(normal N, float thickness) [[ int builtin = 1 ]];\n\n"
          "surface glass()\n{\n    Ci = thinlayer(N, 0.1);\n}\n");
}

TEST_CASE("emit: deep expressions print without recursion", "[emit]") {
    Material m;
    Globals g(m);
    TermId x = g.u;
    for (int i = 0; i < 50000; ++i) x = m.call(Fn::Add, Type::Float, {x, g.v});
    std::string s = expr(m, x);
    CHECK(s.size() == 1 + 50000 * 4);  // "u" then " + v" each
    CHECK(s.find('(') == std::string::npos);
    TermId y = g.u;
    for (int i = 0; i < 50000; ++i) y = m.call(Fn::Sub, Type::Float, {g.v, y});
    std::string r = expr(m, y);
    CHECK(r.substr(0, 10) == "v - (v - (");
}

TEST_CASE("emit: JSON lists the reachable terms, renumbered", "[emit]") {
    SourceManager sm;
    uint32_t file = sm.add("m.osl", "surface m() {}\n");
    Material m;
    m.name = "m";
    m.kind = "surface";
    m.source_path = "m.osl";
    (void)m.const_float(42.0f);  // dead: not listed
    TermId n = m.global(GlobalId::N, {file, 1, 5});
    TermId d = make_closure(m, "diffuse", {n});
    TermId c = m.scale(m.const_float(0.5f), d);
    m.outputs.push_back({"Ci", c});
    m.root = c;
    nlohmann::json j = nlohmann::json::parse(emit_json(m, &sm));
    CHECK(j["name"] == "m");
    CHECK(j["kind"] == "surface");
    const auto& terms = j["terms"];
    REQUIRE(terms.size() == 5);  // N, "", diffuse, color(0.5), scale
    for (size_t i = 0; i < terms.size(); ++i) CHECK(terms[i]["id"] == i);
    // Numbered by a depth-first walk from the root, children first in argument order:
    // the scale's weight, then the diffuse's N and label, the diffuse, the scale.
    CHECK(terms[0]["type"] == "color");
    CHECK(terms[1]["op"] == "global");
    CHECK(terms[1]["value"] == "N");
    CHECK(terms[1]["type"] == "normal");
    CHECK(terms[1]["loc"]["file"] == "m.osl");
    CHECK(terms[1]["loc"]["line"] == 1);
    CHECK(terms[1]["loc"]["col"] == 5);
    CHECK(terms[4]["op"] == "scale");
    CHECK(j["root"] == 4);
    auto closure = std::find_if(terms.begin(), terms.end(), [](const nlohmann::json& t) { return t["op"] == "closure"; });
    REQUIRE(closure != terms.end());
    CHECK((*closure)["closure"] == "diffuse");
    CHECK((*closure)["args"] == nlohmann::json::array({"N", "label"}));
    CHECK((*closure)["kids"][0] == 1);
    const auto& root = terms[j["root"].get<size_t>()];
    CHECK(root["op"] == "scale");
    CHECK(j["outputs"][0]["name"] == "Ci");
    CHECK(j["outputs"][0]["value"] == j["root"]);
    auto weight = std::find_if(terms.begin(), terms.end(), [](const nlohmann::json& t) { return t["type"] == "color"; });
    REQUIRE(weight != terms.end());
    CHECK((*weight)["value"] == nlohmann::json::array({0.5, 0.5, 0.5}));
    // Without a SourceManager the file is its id.
    nlohmann::json k = nlohmann::json::parse(emit_json(m));
    CHECK(k["terms"][1]["loc"]["file"] == file);
    // Stable: the same material prints the same text.
    CHECK(emit_json(m, &sm) == emit_json(m, &sm));
}

TEST_CASE("emit: JSON floats keep their short spelling", "[emit]") {
    Material m;
    TermId c = m.const_float(0.1f);
    m.outputs.push_back({"x", c});
    std::string s = emit_json(m);
    CHECK(s.find("\"value\": 0.1,\n") != std::string::npos);
}

TEST_CASE("emit: tree view", "[emit]") {
    Material m;
    Globals g(m);
    m.name = "coated";
    m.kind = "surface";
    TermId tex = m.call(Fn::Texture, Type::Color, {m.const_string("wood.tx"), g.u, g.v});
    TermId one = m.const_color(1, 1, 1);
    TermId v0 = m.const_triple(Type::Vector, 0, 0, 0);
    TermId coat = make_closure(m, "dielectric_bsdf",
                               {g.N, v0, one, one, m.const_float(0.1f), m.const_float(0.1f),
                                m.const_float(1.5f), m.const_string("ggx")});
    TermId base = make_closure(m, "oren_nayar_diffuse_bsdf", {g.N, tex, m.const_float(0)});
    TermId c = m.add(m.layer(coat, base), m.scale(tex, make_closure(m, "diffuse", {g.N})));
    m.outputs.push_back({"Ci", c});
    m.root = c;
    std::string t = emit_tree(m);
    INFO(t);
    std::string tex_name = fmt::format("%{}", tex);
    CHECK(t.rfind("surface coated: Ci\nsum\n", 0) == 0);
    CHECK(t.find("\n  layer\n    top:  dielectric_bsdf(N: N, U: vector(0.0), reflection_tint: color(1.0), "
                 "transmission_tint: color(1.0), roughness_x: 0.1, roughness_y: 0.1, ior: 1.5, "
                 "distribution: \"ggx\")\n") != std::string::npos);
    CHECK(t.find("\n    base: oren_nayar_diffuse_bsdf(N: N, albedo: " + tex_name + ", roughness: 0.0)\n") !=
          std::string::npos);
    CHECK(t.find("\n  " + tex_name + " * diffuse(N: N)\n") != std::string::npos);
    CHECK(t.find("where\n  " + tex_name + " = texture(\"wood.tx\", u, v)\n") != std::string::npos);
}

TEST_CASE("emit: tree of a material without a closure", "[emit]") {
    Material m;
    m.kind = "shader";
    m.name = "pattern";
    CHECK(emit_tree(m) == "shader pattern\n(no closure)\n");
}
