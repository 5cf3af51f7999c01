#pragma once
// The shipped rule sets' programs compiled to C++ at build time.
//
// The evaluator's threaded dispatch costs an indirect jump per instruction, one that a
// branch predictor often misses on the short, varied programs of a rewrite. rulegen
// (src/rewrite/rulegen/) compiles every rule file of rules/ into C++ functions, one per
// program, that run the same steps (template_steps.h) in straight-line code; the
// instructions are constants there, so their operand offsets and control flow fold.
// A rule file stays plain text that a TD edits without recompiling: load_rule_set
// attaches the compiled functions only when the file's programs are, bit for bit, the
// ones compiled in (program_fingerprint), and otherwise the evaluator interprets them.
// The compiled code reads the constants from the loaded file, so an edit that changes
// only a constant's value keeps it (unless the new value merges with another constant
// of the file, which moves the others); one that changes a formula's shape interprets.
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "rewrite/rule_set.h"

namespace cl::rw {

// One compiled program: the pcode index of its first instruction, and its function.
struct CompiledEntry {
    uint32_t begin;
    CompiledProgram run;
};

// A rule set's compiled programs.
struct CompiledRuleSet {
    const char* name;      // the rule file's stem, for messages
    uint64_t fingerprint;  // program_fingerprint of the rule set compiled
    const CompiledEntry* entries;
    size_t count;
};

// A hash of everything the compiled functions have built in: the instructions, the
// selects' ends, the programs' places, the value file's layout and which of its
// constants are numeric. Two rule sets with
// the same fingerprint run the same compiled code on their own constants and tables.
uint64_t program_fingerprint(const RuleSet& rs);

// Makes a compiled rule set known (the generated files call it at start-up).
void install_compiled_rule_set(const CompiledRuleSet& set);

// Attaches the compiled programs of the installed rule set with rs's fingerprint;
// the name of that set, or empty (none matches: rs is interpreted).
std::string_view attach_compiled_programs(RuleSet& rs);

// The C++ source of rs's programs, as rulegen writes it; `name` names the set.
std::string programs_as_cpp(const RuleSet& rs, std::string_view name);

}  // namespace cl::rw
