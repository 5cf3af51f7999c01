#include "frontend/lex_cache.h"

#include <map>
#include <mutex>
#include <utility>

namespace cl {

namespace {

struct Entry {
    std::string text;
    std::shared_ptr<const LexResult> lexed;
};

// Enough for every header of the corpus several times over; beyond it the cache stops
// growing rather than evicting (lexing is correct either way).
constexpr size_t kMaxEntries = 512;

}  // namespace

std::shared_ptr<const LexResult> lex_cached(const std::string& key, uint32_t file_id, const SourceManager& sm,
                                            size_t max_errors) {
    static std::mutex mu;
    static std::map<std::pair<std::string, uint32_t>, Entry> cache;
    std::string_view text = sm.text(file_id);
    auto k = std::make_pair(key, file_id);
    {
        std::lock_guard<std::mutex> lock(mu);
        auto it = cache.find(k);
        if (it != cache.end() && it->second.text == text) return it->second.lexed;
    }
    auto lexed = std::make_shared<const LexResult>(lex_deferred(file_id, sm, max_errors));
    std::lock_guard<std::mutex> lock(mu);
    if (cache.size() < kMaxEntries || cache.count(k)) cache[k] = Entry{std::string(text), lexed};
    return lexed;
}

}  // namespace cl
