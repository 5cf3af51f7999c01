#include <algorithm>
#include <catch2/catch.hpp>
#include <filesystem>
#include <string>

#include "core/diagnostics.h"
#include "core/source_manager.h"
#include "frontend/shader_group.h"
#include "pp_test_util.h"

using namespace cl;
using cl::test::ScratchDir;

namespace {

struct Parsed {
    SourceManager sm;
    Diagnostics diag{sm};
    std::optional<ShaderGroup> g;
    explicit Parsed(std::string text) {
        uint32_t id = sm.add("group.txt", std::move(text));
        g = parse_shader_group(id, sm, diag);
    }
    bool has(const std::string& s) const {
        return diag.format_all().find(s) != std::string::npos;
    }
};

}  // namespace

TEST_CASE("group: the spec's example", "[group]") {
    Parsed p(
        "param string name \"rings.tx\" ;      # set pending `name'\n"
        "param float scale 3.5 ;\n"
        "shader \"texturemap\" \"tex1\" ;\n"
        "param string name \"grain.tx\" ;\n"
        "shader texturemap tex2 ;\n"
        "param color woodcolor 0.42 0.38 0.22 ;\n"
        "shader wood wood1 ;\n"
        "connect tex1.Cout wood1.rings ;\n"
        "connect tex2.Cout wood1.grain ;\n");
    INFO(p.diag.format_all());
    REQUIRE(p.g);
    const ShaderGroup& g = *p.g;
    REQUIRE(g.layers.size() == 3);
    CHECK(g.layers[0].shader == "texturemap");
    CHECK(g.layers[0].name == "tex1");
    REQUIRE(g.layers[0].params.size() == 2);
    CHECK(g.layers[0].params[0].type == "string");
    CHECK(g.layers[0].params[0].values == std::vector<std::string>{"rings.tx"});
    CHECK(g.layers[0].params[1].values == std::vector<std::string>{"3.5"});
    CHECK(g.layers[0].params[1].loc == SourceLoc{1, 2, 1});
    CHECK(g.layers[1].params.size() == 1);
    CHECK(g.layers[2].params[0].values == std::vector<std::string>{"0.42", "0.38", "0.22"});
    CHECK(g.layers[2].params[0].components() == 3);
    REQUIRE(g.connections.size() == 2);
    CHECK(g.connections[1].src_layer == "tex2");
    CHECK(g.connections[1].src_param == "Cout");
    CHECK(g.connections[1].dst_layer == "wood1");
    CHECK(g.connections[1].dst_param == "grain");
    CHECK(g.connections[1].src_index == 1);
    CHECK(g.connections[1].dst_index == 2);
    CHECK(g.connections[1].loc == SourceLoc{1, 9, 1});
    CHECK(g.root() == &g.layers[2]);
}

TEST_CASE("group: testrender shorthand, arrays, metadata and members", "[group]") {
    Parsed p(
        "float xalpha 0.1; float xalpha 0.2; int n -3; float[3] w 1 2 3 [[ int lockgeom = 0 ]];\n"
        "matrix m 1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1; color[] cs 1 0 0 0 1 0;\n"
        "shader a A; shader b B; connect A.c.x B.y[1]; shader emitter layer1");
    INFO(p.diag.format_all());
    REQUIRE(p.g);
    const auto& params = p.g->layers[0].params;
    REQUIRE(params.size() == 5);
    CHECK(params[0].values == std::vector<std::string>{"0.2"});  // the last value wins
    CHECK(params[1].values == std::vector<std::string>{"-3"});
    CHECK(params[2].array_length == 3);
    CHECK(params[2].metadata == "int lockgeom = 0");
    CHECK(params[3].values.size() == 16);
    CHECK(params[4].array_length == 0);
    CHECK(params[4].values.size() == 6);
    REQUIRE(p.g->connections.size() == 1);
    CHECK(p.g->connections[0].src_param == "c.x");
    CHECK(p.g->connections[0].dst_param == "y[1]");
    CHECK(p.g->layers.size() == 3);
}

TEST_CASE("group: errors name the place and what was expected", "[group]") {
    Parsed a("param float Kd;\nparam colour c 1;\nparam float x \"s\";\nparam string s 1;\n"
             "param color c 1 2 3 4;\nparam int i 1.5;\nshader m L\nshader m L;\n");
    CHECK_FALSE(a.g);
    CHECK(a.has("group.txt:1:15: error: expected a value for parameter 'Kd' in shader group, found ';'"));
    CHECK(a.has("group.txt:2:7: error: unknown parameter type 'colour'"));
    CHECK(a.has("group.txt:3:15: error: expected a number for float parameter 'x'"));
    CHECK(a.has("group.txt:4:16: error: expected a quoted string value for string parameter 's'"));
    CHECK(a.has("group.txt:5:21: error: too many values for color parameter 'c' (at most 3)"));
    CHECK(a.has("group.txt:6:13: error: '1.5' is not a valid integer value for parameter 'i'"));
    CHECK(a.has("group.txt:8:1: error: expected ';' in shader group, found 'shader'"));

    Parsed b("shader a A;\nconnect A.out B.in;\nshader b B;\nconnect B.out A.in;\n"
             "shader c A;\nparam float left 1;\nconnect A out;\n");
    CHECK(b.has("group.txt:2:15: error: connect: no layer named 'B' has been declared"));
    CHECK(b.has("group.txt:4:1: error: connect: the source layer 'B' must be declared before"));
    CHECK(b.has("group.txt:5:1: error: duplicate layer name 'A' in shader group"));
    CHECK(b.has("group.txt:1:1: note: the first layer 'A' is here"));
    CHECK(b.has("group.txt:7:11: error: expected '.' after the layer name"));
    CHECK(b.has("group.txt:6:1: error: parameter 'left' is not followed by a 'shader' statement"));

    Parsed c("param string s \"open\nshader m L; @");
    CHECK(c.has("group.txt:1:16: error: unterminated string in shader group"));
    CHECK(c.has("group.txt:2:13: error: unexpected character '@' in shader group"));
}

TEST_CASE("group: a <ShaderGroup> of a scene file, with locations in the XML", "[group]") {
    ScratchDir dir;
    std::string scene = dir.write("scene.xml",
                                  "<World>\n"
                                  "  <ShaderGroup>color Cs 0.35 0.35 0.35; shader matte layer1;</ShaderGroup>\n"
                                  "  <Sphere/>\n"
                                  "  <Nested><ShaderGroup name=\"main\" type=\"displacement\">\n"
                                  "     <!-- a comment splits the text -->\n"
                                  "     string f \"a&amp;b\"; shader disp layer1</ShaderGroup></Nested>\n"
                                  "</World>\n");
    SourceManager sm;
    Diagnostics diag(sm);
    std::optional<ShaderGroup> g0 = read_shader_group(scene, sm, diag);
    std::optional<ShaderGroup> g1 = read_shader_group(scene + "#1", sm, diag);
    INFO(diag.format_all());
    REQUIRE(g0);
    REQUIRE(g1);
    CHECK(g0->usage == "surface");
    CHECK(g0->loc.line == 2);
    CHECK(g0->loc.col == 3);
    REQUIRE(g0->layers.size() == 1);
    CHECK(g0->layers[0].params[0].loc.line == 2);
    CHECK(g0->layers[0].params[0].loc.col == 16);
    CHECK(sm.name(g0->layers[0].params[0].loc.file) == scene);
    CHECK(g0->folder == dir.path());
    CHECK(g1->name == "main");
    CHECK(g1->usage == "displacement");
    CHECK(g1->layers[0].shader == "disp");
    CHECK(g1->layers[0].params[0].values[0] == "a&b");
    CHECK(g1->layers[0].params[0].loc == SourceLoc{g1->loc.file, 6, 6});

    std::optional<ShaderGroup> g9 = read_shader_group(scene + "#9", sm, diag);
    CHECK_FALSE(g9);
    CHECK(diag.format_all().find("has 2 <ShaderGroup> elements; index #9 is out of range") !=
          std::string::npos);
    CHECK_FALSE(read_shader_group(scene + "#x", sm, diag));
    CHECK_FALSE(read_shader_group(dir.path("missing.xml"), sm, diag));
    CHECK(diag.format_all().find("cannot read shader group file") != std::string::npos);
}

TEST_CASE("group: malformed XML is located", "[group]") {
    ScratchDir dir;
    std::string scene = dir.write("bad.xml", "<World>\n  <ShaderGroup>shader m L;\n</World>\n");
    SourceManager sm;
    Diagnostics diag(sm);
    CHECK_FALSE(read_shader_group(scene, sm, diag));
    CHECK(diag.format_all().find(scene + ":3:") == 0);
    CHECK(diag.format_all().find("malformed XML") != std::string::npos);
}

TEST_CASE("group: a plain group file", "[group]") {
    ScratchDir dir;
    std::string path = dir.write("net/group.oslgroup", "param float Kd 0.8;\nshader matte m;\n");
    SourceManager sm;
    Diagnostics diag(sm);
    std::optional<ShaderGroup> g = read_shader_group(path, sm, diag);
    REQUIRE(g);
    CHECK(g->folder == dir.path("net"));
    CHECK(g->layers[0].params[0].loc == SourceLoc{g->loc.file, 1, 1});
    CHECK_FALSE(read_shader_group(path + "#1", sm, diag));
}

TEST_CASE("group: every ShaderGroup of the corpus scene files reads", "[group][corpus]") {
    std::string corpus = std::string(CL_SHARED_DIR) + "/corpus/osl";
    size_t files = 0, groups = 0, layers = 0, connections = 0;
    for (const auto& e : std::filesystem::recursive_directory_iterator(corpus)) {
        if (e.path().extension() != ".xml") continue;
        SourceManager sm;
        Diagnostics diag(sm);
        auto gs = read_scene_shader_groups(e.path().string(), sm, diag);
        INFO(e.path().string() << "\n" << diag.format_all());
        REQUIRE(gs);
        CHECK(diag.all().empty());
        ++files;
        for (const ShaderGroup& g : *gs) {
            CHECK_FALSE(g.layers.empty());
            // Most shaders live in <name>.osl; render-raytypes declares raytype_envmap in
            // raytype-envmap.osl, so the lowering has to look at the declarations.
            for (const GroupLayer& l : g.layers) {
                std::string alt = l.shader;
                std::replace(alt.begin(), alt.end(), '_', '-');
                CHECK((std::filesystem::exists(g.folder + "/" + l.shader + ".osl") ||
                       std::filesystem::exists(g.folder + "/" + alt + ".osl")));
            }
            layers += g.layers.size();
            connections += g.connections.size();
        }
        groups += gs->size();
    }
    CHECK(files == 27);  // the corpus README's count of scene files
    CHECK(groups == 154);
    CHECK(layers > groups);
    CHECK(connections > 0);
}
