#pragma once
#include <CLI/CLI.hpp>

#include <functional>
#include <string>
#include <vector>

namespace cl::cli {

// Exit codes (documented in the README).
constexpr int kExitOk = 0;
constexpr int kExitFailure = 1;   // processing failed (a render, a bake, some materials of a batch)
constexpr int kExitBadInput = 2;  // bad input or usage: parse errors, rule errors, bad options

// Each subcommand lives in its own cmd_*.cpp and registers itself here with a
// static Registration object. `setup` adds the options to its CLI::App and returns
// the function to run once the command line has been parsed.
struct Command {
    std::string name;
    std::string help;
    std::function<std::function<int()>(CLI::App&)> setup;
};

std::vector<Command>& registry();

struct Registration {
    explicit Registration(Command c) { registry().push_back(std::move(c)); }
};

}  // namespace cl::cli
