#pragma once
#include <map>
#include <string>

#include "frontend/frontend.h"
#include "frontend/lowerer.h"

// Internal steps shared by the entry points of frontend.cpp and the shader-group
// lowering: reading a shader file into a Program and lowering its shader.
namespace cl::lower {

// Adds the stdosl prelude to prog (once per Program). Its AST is parsed once per
// process for each file id it gets in a SourceManager (locations carry the id).
void add_prelude(Program& prog, Lowerer& L);
// Registers the structs and functions of a parsed unit; reports duplicate structs.
void add_unit(Program& prog, Lowerer& L, std::shared_ptr<const ast::Unit> unit);

// Reads, preprocesses and parses a shader file into prog. Returns the shader to lower,
// or null after reporting errors (unreadable file, syntax errors, no shader).
const ast::ShaderDecl* parse_shader_file(const std::string& path, SourceManager& sm, Diagnostics& diag,
                                         const FrontendOptions& opt, Program& prog, Lowerer& L);

// The same for source text already registered as file_id (path: for the include rule).
const ast::ShaderDecl* parse_shader_source(uint32_t file_id, const std::string& path, SourceManager& sm,
                                           Diagnostics& diag, const FrontendOptions& opt, Program& prog, Lowerer& L);

// Parameter bindings from FrontendOptions::param_overrides.
std::map<std::string, ParamBinding> override_bindings(const FrontendOptions& opt);

}  // namespace cl::lower
