#include "frontend/header_units.h"

#include <mutex>
#include <unordered_map>

#include "core/diagnostics.h"
#include "frontend/parser.h"

namespace cl {

namespace {

// Below this a header parses faster than its key is checked.
constexpr size_t kMinTokens = 256;
// Distinct header sets kept; beyond it the cache stops growing.
constexpr size_t kMaxEntries = 16;

struct Entry {
    TokenList tokens;  // the key, compared token by token
    std::shared_ptr<const ast::Unit> unit;
    std::vector<std::string> structs;
};

uint64_t mix(uint64_t h, uint64_t v) { return (h ^ v) * 0x100000001b3ull; }

uint64_t mix_loc(uint64_t h, const SourceLoc& l) {
    return mix(mix(mix(h, l.file), l.line), l.col);
}

uint64_t hash_tokens(const TokenList& toks, size_t n) {
    uint64_t h = 0xcbf29ce484222325ull;
    for (size_t i = 0; i < n; ++i) {
        const Token& t = toks[i];
        h = mix(h, static_cast<uint64_t>(t.kind) | (uint64_t(t.at_line_start) << 8) | (uint64_t(t.space_before) << 9));
        h = mix(h, std::hash<std::string>{}(t.text));
        h = mix_loc(mix_loc(h, t.loc), t.expanded_from);
    }
    return h;
}

bool same_token(const Token& a, const Token& b) {
    return a.kind == b.kind && a.loc == b.loc && a.expanded_from == b.expanded_from &&
           a.at_line_start == b.at_line_start && a.space_before == b.space_before && a.text == b.text;
}

}  // namespace

HeaderSplit split_leading_headers(const TokenList& toks, uint32_t root_file, const SourceManager& sm) {
    size_t end = 0;
    while (end < toks.size() && toks[end].kind != Tok::End && toks[end].loc.file != root_file) ++end;
    if (end < kMinTokens || end >= toks.size() || toks[end].kind == Tok::End) return {};

    static std::mutex mu;
    static std::unordered_multimap<uint64_t, Entry> cache;
    uint64_t h = hash_tokens(toks, end);
    {
        std::lock_guard<std::mutex> lock(mu);
        auto [lo, hi] = cache.equal_range(h);
        for (auto it = lo; it != hi; ++it) {
            const Entry& e = it->second;
            if (e.tokens.size() != end) continue;
            size_t i = 0;
            while (i < end && same_token(e.tokens[i], toks[i])) ++i;
            if (i == end) return {e.unit, end, e.structs};
        }
    }
    // Parse the headers alone; any error means they do not end on a declaration
    // boundary (or are broken), and the caller parses everything as one, reporting it.
    Diagnostics scratch(sm);
    auto unit = std::make_shared<const ast::Unit>(parse_unit_range(toks, 0, end, scratch, {}));
    if (scratch.error_count() != 0 || !unit->shaders.empty()) return {};
    Entry e;
    e.tokens.assign(toks.begin(), toks.begin() + static_cast<long>(end));
    e.unit = unit;
    for (const ast::StructDecl& s : unit->structs) e.structs.push_back(s.name);
    HeaderSplit split{unit, end, e.structs};
    std::lock_guard<std::mutex> lock(mu);
    if (cache.size() < kMaxEntries) cache.emplace(h, std::move(e));
    return split;
}

}  // namespace cl
