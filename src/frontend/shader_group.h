#pragma once
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "core/diagnostics.h"
#include "core/source_manager.h"

namespace cl {

// The OSL shader-group serialisation (OSL spec, "Describing shader groups"), as OSL's
// testrender reads it from a scene file's <ShaderGroup> element or from a plain file:
//
//   param float Kd 0.5 ;                      instance value for the next `shader`
//   param color[2] c 1 0 0  0 1 0 [[ int lockgeom = 0 ]] ;
//   shader matte layer1 ;                     a layer (names may be quoted)
//   connect tex.Cout layer1.Cs ;              upstream output -> downstream input
//
// As testrender accepts: the `param` keyword may be left out (`float Kd 0.5;`), the
// last statement may lack its `;`, and `#` or `//` start a comment to the end of line.
// A parameter given twice for one layer keeps the last value. Checked here: the
// statement syntax, known types, value kinds and counts (at most the type's component
// count, fewer is allowed and means zero-filled), unique layer names, connections
// between declared layers with the source before the destination, no parameters left
// without a shader. Whether the parameters exist in the shaders is the lowering's job.

struct GroupParam {
    std::string type;          // base type: int float color point vector normal matrix string
    int array_length = -1;     // -1: not an array; 0: `type[]` (length from the values)
    std::string name;
    std::vector<std::string> values;  // number spellings, or unescaped string contents
    std::string metadata;             // the raw text between [[ and ]], if any
    SourceLoc loc;                    // of the statement
    std::vector<SourceLoc> value_locs;
    bool is_string() const { return type == "string"; }
    // Components per element: 1, 3 (color/point/vector/normal) or 16 (matrix).
    int components() const;
};

struct GroupLayer {
    std::string shader;  // shader name, resolved to <folder>/<shader>.osl by the lowering
    std::string name;    // the layer name
    std::vector<GroupParam> params;
    SourceLoc loc;
};

struct GroupConnection {
    std::string src_layer, src_param;  // param may name a member or element: "c.x", "a[1]"
    std::string dst_layer, dst_param;
    size_t src_index = 0, dst_index = 0;  // indices into ShaderGroup::layers
    SourceLoc loc;
};

struct ShaderGroup {
    std::string name;    // the XML `name` attribute, if any
    std::string usage;   // the XML `type` attribute ("surface" when absent, "displacement" ...)
    std::string folder;  // where the group's shaders are looked up (the file's folder)
    SourceLoc loc;       // the <ShaderGroup> element, or the start of a plain file
    std::vector<GroupLayer> layers;
    std::vector<GroupConnection> connections;
    // The last layer: testrender's group output.
    const GroupLayer* root() const { return layers.empty() ? nullptr : &layers.back(); }
};

// Parses the serialised text of registered file `file_id` (all of it).
std::optional<ShaderGroup> parse_shader_group(uint32_t file_id, const SourceManager& sm,
                                              Diagnostics& diag);

// Every <ShaderGroup> of a testrender scene file, in document order. Locations point
// into the XML file. nullopt (errors reported) if the file cannot be read or any group
// is malformed.
std::optional<std::vector<ShaderGroup>> read_scene_shader_groups(const std::string& path,
                                                                 SourceManager& sm,
                                                                 Diagnostics& diag);

// "scene.xml#N" (0-based N, default 0) picks the N-th <ShaderGroup> of a scene file; a
// file whose name does not end in .xml (and whose text does not start with '<') is read
// as a plain serialised group.
std::optional<ShaderGroup> read_shader_group(const std::string& spec, SourceManager& sm,
                                             Diagnostics& diag);

}  // namespace cl
