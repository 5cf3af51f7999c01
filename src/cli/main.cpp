// closure-lod: simplified and level-of-detail versions of OSL materials.
#include <algorithm>
#include <cstdio>
#include <exception>

#include "cli/command.h"

namespace cl::cli {
std::vector<Command>& registry() {
    static std::vector<Command> r;
    return r;
}
}  // namespace cl::cli

int main(int argc, char** argv) {
    using namespace cl::cli;
    CLI::App app{"closure-lod: automatic level of detail for OSL closure materials (Kettner 2017)"};
    app.require_subcommand(1);
    app.set_version_flag("--version", "closure-lod 0.1.0");
    auto& cmds = registry();
    std::sort(cmds.begin(), cmds.end(), [](const Command& a, const Command& b) { return a.name < b.name; });
    std::function<int()> run;
    for (Command& c : cmds) {
        CLI::App* sub = app.add_subcommand(c.name, c.help);
        auto fn = c.setup(*sub);
        sub->callback([&run, fn] { run = fn; });
    }
    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        int rc = app.exit(e);
        return rc == 0 ? kExitOk : kExitBadInput;
    }
    try {
        return run ? run() : kExitBadInput;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "closure-lod: error: %s\n", e.what());
        return kExitFailure;
    }
}
