#pragma once
#include <string>
#include <vector>

#include "core/diagnostics.h"

namespace cl::pipeline {

struct BatchItem {
    std::string path;      // as given or resolved (manifest entries are relative to the manifest)
    std::string rel_name;  // unique, filesystem-safe name for its outputs, e.g. "metals/gold"
    size_t index = 0;      // position in the full sorted list (before sharding)
};

// A shard of a job array: shard `index` of `count` takes the items whose position in
// the sorted list is index modulo count. Every shard sees the same list, so a render
// farm's job array needs no coordination.
struct Shard {
    size_t index = 0, count = 1;
};
// Parses "i/n" (0 <= i < n). Returns false and sets err on bad text.
bool parse_shard(const std::string& text, Shard& out, std::string& err);

// A folder (every *.osl below it, recursively) or a manifest file (one path a line,
// relative to the manifest's folder; blank lines and # comments skipped). The list is
// sorted by path so that results do not depend on directory order. Errors (a missing
// folder, a manifest line naming a missing file) are reported with file:line.
std::vector<BatchItem> collect_batch_inputs(const std::string& dir_or_manifest, SourceManager& sm,
                                            Diagnostics& diag);
std::vector<BatchItem> select_shard(const std::vector<BatchItem>& all, const Shard& shard);

}  // namespace cl::pipeline
