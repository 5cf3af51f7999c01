// Entry points of the front-end: file -> preprocess -> parse -> lower -> Material.
#include "frontend/frontend.h"

#include <filesystem>
#include <mutex>
#include <unordered_map>

#include "frontend/compile.h"
#include "frontend/header_units.h"
#include "frontend/lexer.h"
#include "frontend/load_stats.h"
#include "frontend/parser.h"
#include "frontend/prelude.h"
#include "frontend/preprocessor.h"

namespace cl {

namespace fs = std::filesystem;

std::vector<std::string> default_include_dirs(const std::string& shader_path) {
    std::vector<std::string> dirs;
    auto add = [&](const fs::path& p) {
        std::error_code ec;
        if (fs::is_directory(p, ec)) dirs.push_back(p.lexically_normal().string());
    };
    std::string generic = fs::path(shader_path).generic_string();
    for (auto [marker, own] : {std::pair{"/materialx/osl/", "materialx"}, std::pair{"/cycles/shaders/", "cycles"}}) {
        size_t at = generic.rfind(marker);
        if (at == std::string::npos) continue;
        fs::path root = generic.substr(0, at);
        add(root / own / "include");
        add(root / "osl" / "include");
        return dirs;
    }
    std::error_code ec;
    fs::path dir = fs::absolute(fs::path(shader_path), ec).parent_path();
    for (fs::path p = dir.parent_path(); !p.empty(); p = p.parent_path()) {
        if (fs::is_directory(p / "include", ec)) {
            add(p / "include");
            break;
        }
        if (p == p.parent_path()) break;
    }
    return dirs;
}

namespace lower {

void add_unit(Program& prog, Lowerer& L, std::shared_ptr<const ast::Unit> unit) {
    for (const ast::StructDecl& s : unit->structs) {
        if (prog.struct_ids.count(s.name)) {
            L.diag.error(s.loc, "struct '{}' is already defined", s.name);
            continue;
        }
        StructInfo info;
        info.name = s.name;
        info.loc = s.loc;
        int id = static_cast<int>(prog.structs.size());
        prog.struct_ids[s.name] = id;
        prog.structs.push_back(info);
        for (const ast::StructField& f : s.fields) {
            try {
                LType t = L.resolve_type(f.type);
                prog.structs[id].field_names.push_back(f.name);
                prog.structs[id].field_types.push_back(t);
            } catch (const LowerError&) {
            }
        }
    }
    for (const ast::FunctionDecl& f : unit->functions) prog.functions[f.name].push_back(&f);
    prog.units.push_back(std::move(unit));
}

void add_prelude(Program& prog, Lowerer& L) {
    uint32_t fid = L.sm.add("<stdosl.h>", std::string(stdosl_prelude_source()));
    // The prelude text is fixed and error-free, so its AST depends only on fid.
    static std::mutex mu;
    static std::unordered_map<uint32_t, std::shared_ptr<const ast::Unit>> parsed;
    std::shared_ptr<const ast::Unit> unit;
    {
        std::lock_guard<std::mutex> lock(mu);
        if (auto it = parsed.find(fid); it != parsed.end()) unit = it->second;
    }
    if (!unit) {
        TokenList toks = lex(fid, L.sm, L.diag);
        unit = std::make_shared<const ast::Unit>(parse_unit(toks, L.diag));
        std::lock_guard<std::mutex> lock(mu);
        parsed.emplace(fid, unit);
    }
    add_unit(prog, L, std::move(unit));
}

std::map<std::string, ParamBinding> override_bindings(const FrontendOptions& opt) {
    std::map<std::string, ParamBinding> b;
    for (const auto& [name, text] : opt.param_overrides) b[name].override_expr = text;
    return b;
}

static PreprocessOptions pp_options(const std::string& path, const FrontendOptions& opt) {
    PreprocessOptions pp;
    pp.include_dirs = opt.include_dirs.empty() ? default_include_dirs(path) : opt.include_dirs;
    pp.osl_version_major = opt.osl_version_major;
    pp.osl_version_minor = opt.osl_version_minor;
    pp.defines = opt.defines;
    return pp;
}

const ast::ShaderDecl* parse_shader_file(const std::string& path, SourceManager& sm, Diagnostics& diag,
                                         const FrontendOptions& opt, Program& prog, Lowerer& L) {
    std::optional<uint32_t> fid = sm.load(path);
    if (!fid) {
        diag.error(sm.file_location(path), "cannot read the file");
        return nullptr;
    }
    return parse_shader_source(*fid, path, sm, diag, opt, prog, L);
}

const ast::ShaderDecl* parse_shader_source(uint32_t file_id, const std::string& path, SourceManager& sm,
                                           Diagnostics& diag, const FrontendOptions& opt, Program& prog, Lowerer& L) {
    std::optional<uint32_t> fid = file_id;
    size_t errors_before = diag.error_count();
    TokenList toks = preprocess(*fid, sm, diag, pp_options(path, opt));
    if (diag.error_count() != errors_before) return nullptr;
    // The declarations of the leading #includes come from the header cache when this
    // exact token sequence was parsed before in the process (see header_units.h).
    HeaderSplit split = split_leading_headers(toks, *fid, sm);
    std::shared_ptr<const ast::Unit> headers = split.unit;
    auto unit = std::make_unique<ast::Unit>(headers ? parse_unit_range(toks, split.end, toks.size(), diag, split.structs)
                                                    : parse_unit(toks, diag));
    if (diag.error_count() != errors_before) return nullptr;
    if (unit->shaders.empty()) {
        bool blank = sm.text(*fid).find_first_not_of(" \t\r\n") == std::string_view::npos;
        diag.error(SourceLoc{*fid, 1, 1}, "{}", blank ? "empty file: expected a shader declaration"
                                                     : "no shader declaration (shader, surface, volume, displacement)");
        return nullptr;
    }
    if (unit->shaders.size() > 1)
        diag.warning(unit->shaders[1].loc, "more than one shader in the file: only '{}' is used", unit->shaders[0].name);
    const ast::ShaderDecl* shader = &unit->shaders[0];
    add_prelude(prog, L);
    if (headers) add_unit(prog, L, std::move(headers));
    add_unit(prog, L, std::move(unit));
    if (diag.error_count() != errors_before) return nullptr;
    return shader;
}

}  // namespace lower

std::unique_ptr<Material> load_shader_file(const std::string& path, SourceManager& sm, Diagnostics& diag,
                                           const FrontendOptions& opt, LoadStats& stats) {
    auto m = std::make_unique<Material>();
    lower::Program prog;
    lower::Lowerer L(*m, sm, diag, prog);
    const ast::ShaderDecl* shader = lower::parse_shader_file(path, sm, diag, opt, prog, L);
    if (!shader) return nullptr;
    m->source_path = path;
    bool ok = L.lower_shader(*shader, opt.bind_params, lower::override_bindings(opt));
    stats.closure_calls = L.closure_calls();
    if (!ok) return nullptr;
    return m;
}

std::unique_ptr<Material> load_shader_file(const std::string& path, SourceManager& sm, Diagnostics& diag,
                                           const FrontendOptions& opt) {
    LoadStats unused;
    return load_shader_file(path, sm, diag, opt, unused);
}

std::unique_ptr<Material> load_shader_source(const std::string& name, std::string text, SourceManager& sm,
                                             Diagnostics& diag, const FrontendOptions& opt) {
    auto m = std::make_unique<Material>();
    lower::Program prog;
    lower::Lowerer L(*m, sm, diag, prog);
    uint32_t fid = sm.add(name, std::move(text));
    const ast::ShaderDecl* shader = lower::parse_shader_source(fid, name, sm, diag, opt, prog, L);
    if (!shader) return nullptr;
    m->source_path = name;
    if (!L.lower_shader(*shader, opt.bind_params, lower::override_bindings(opt))) return nullptr;
    return m;
}

std::unique_ptr<Material> load_expression(std::string_view closure_expr, SourceManager& sm, Diagnostics& diag,
                                          const FrontendOptions& opt) {
    auto m = std::make_unique<Material>();
    lower::Program prog;
    lower::Lowerer L(*m, sm, diag, prog);
    size_t errors_before = diag.error_count();
    uint32_t fid = sm.add("<expr>", std::string(closure_expr));
    PreprocessOptions pp;
    pp.include_dirs = opt.include_dirs;
    pp.osl_version_major = opt.osl_version_major;
    pp.osl_version_minor = opt.osl_version_minor;
    pp.defines = opt.defines;
    TokenList toks = preprocess(fid, sm, diag, pp);
    if (diag.error_count() != errors_before) return nullptr;
    ast::ExprPtr e = parse_expression(toks, diag);
    if (!e) return nullptr;
    lower::add_prelude(prog, L);
    m->source_path = "<expr>";
    m->name = "expr";
    if (!L.lower_expression(*e)) return nullptr;
    return m;
}

}  // namespace cl
