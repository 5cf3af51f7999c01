#pragma once
#include <nlohmann/json.hpp>

#include <functional>
#include <string>
#include <vector>

#include "pipeline/batch_inputs.h"

namespace cl::pipeline {

// What processing one material produced.
struct MaterialOutcome {
    bool ok = false;
    std::string error;               // "file:line:col: error: ..." text when !ok
    nlohmann::json report;           // deterministic facts only (no timings)
    std::vector<std::string> deps;   // every file read (the input, its includes, textures)
    std::vector<std::string> outputs;  // every file written (OSL, baked textures)
    double seconds = 0;              // wall time, kept out of the report
};

using ProcessFn = std::function<MaterialOutcome(const BatchItem&)>;

struct BatchOptions {
    std::string out_dir;
    int jobs = 1;
    // Hash of everything besides the inputs that decides the outputs: the rule set's
    // text, the options, the tool version. A change re-runs every material.
    std::string fingerprint;
    bool incremental = true;
};

struct BatchSummary {
    size_t total = 0, processed = 0, skipped = 0, failed = 0;
    double seconds = 0;
    nlohmann::json json;  // the summary that was written to OUT/summary.json
};

// Runs `process` over the items on opt.jobs threads with a progress bar (terminal
// only). Writes one JSON report per material (OUT/<rel_name>.json) and
// OUT/summary.json, both atomically and in input order, so the bytes do not depend on
// the thread count; timings go to OUT/timings.json. A failing material is recorded
// and the others go on. With incremental on, a material whose previous report has the
// same fingerprint, whose dependencies still have the recorded content hashes and
// whose outputs are still there with the hashes they were written with is skipped.
BatchSummary run_batch(const std::vector<BatchItem>& items, const BatchOptions& opt, const ProcessFn& process);

}  // namespace cl::pipeline
