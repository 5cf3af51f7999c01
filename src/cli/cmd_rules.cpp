// closure-lod rules check FILE|NAME: load, compile and prove a rule file.
#include <fmt/format.h>

#include <filesystem>

#include "cli/command.h"
#include "rewrite/compiled_rules.h"
#include "rewrite/rule_set.h"

namespace cl::cli {

namespace {

// A rule file path, or a target name resolved to rules/<name>.rules.
std::string resolve_rules(const std::string& arg) {
    if (std::filesystem::exists(arg) || arg.find('/') != std::string::npos || arg.ends_with(".rules")) return arg;
    return rw::rules_path_for_target(arg);
}

int run_check(const std::vector<std::string>& files, bool verbose) {
    int rc = kExitOk;
    for (const std::string& arg : files) {
        SourceManager sm;
        Diagnostics diag(sm);
        std::string path = resolve_rules(arg);
        if (!std::filesystem::is_regular_file(path)) {
            fmt::print(stderr, "{}: error: cannot read rule file (not found)\n", path);
            rc = kExitBadInput;
            continue;
        }
        auto rs = rw::load_rule_set(path, sm, diag);
        diag.print(stderr);
        if (!rs) {
            rc = kExitBadInput;
            continue;
        }
        size_t leaves = 0, cells = 0;
        for (const ClosureDecl& d : rs->catalog->all())
            if (d.variant.empty() && d.kind != ClosureKind::Combinator) ++leaves;
        for (const rw::Cell& c : rs->add) cells += c.count > 0;
        for (const rw::Cell& c : rs->layer) cells += c.count > 0;
        for (const rw::Cell& c : rs->scale) cells += c.count > 0;
        fmt::print("{}: ok: target '{}', {} rules, {} normal forms, {} options; table total over {} catalog closures "
                   "+ opaque and {} composite cells; every replacement is a normal form\n",
                   path, rs->target, rs->rules.size(), rs->states.size(), rs->options.size(), leaves, cells);
        // Whether the rewriter runs the programs compiled in at build time or
        // interprets them (compiled_rules.h): an edit of a formula's shape interprets; the
        // compiled code reads this file's constants.
        const std::string_view compiled = rw::attach_compiled_programs(*rs);
        if (!compiled.empty()) fmt::print("  programs: compiled in (those of rules/{}.rules, with this file's constants)\n", compiled);
        else fmt::print("  programs: interpreted (no rule set compiled in has these programs)\n");
        if (verbose) {
            for (size_t s = 0; s < rs->states.size(); ++s) fmt::print("  normal {}\n", rw::state_pattern(*rs, int(s)));
            for (const rw::Option& o : rs->options) fmt::print("  option {} = {}\n", o.name, o.value);
            for (const rw::Rule& r : rs->rules) fmt::print("  rule {} ({}:{})\n", r.name, r.loc.line, r.loc.col);
        }
    }
    return rc;
}

const Registration reg{{"rules", "Check rule files: totality, termination, shadowing, variables",
                        [](CLI::App& app) -> std::function<int()> {
                            auto files = std::make_shared<std::vector<std::string>>();
                            auto verbose = std::make_shared<bool>(false);
                            app.require_subcommand(1);
                            CLI::App* check = app.add_subcommand("check", "Load, compile and check rule files (exit 2 on any error)");
                            check->add_option("files", *files, "Rule files, or target names (rules/<name>.rules)")->required();
                            check->add_flag("-v,--verbose", *verbose, "List the normal forms, options and rules");
                            return [files, verbose] { return run_check(*files, *verbose); };
                        }}};

}  // namespace

}  // namespace cl::cli
