#include "pipeline/batch_inputs.h"

#include <algorithm>
#include <filesystem>
#include <unordered_set>

namespace cl::pipeline {

namespace fs = std::filesystem;

bool parse_shard(const std::string& text, Shard& out, std::string& err) {
    auto slash = text.find('/');
    try {
        if (slash == std::string::npos) throw std::invalid_argument("no slash");
        size_t pos = 0;
        unsigned long i = std::stoul(text.substr(0, slash), &pos);
        if (pos != slash) throw std::invalid_argument("index");
        std::string rest = text.substr(slash + 1);
        unsigned long n = std::stoul(rest, &pos);
        if (pos != rest.size()) throw std::invalid_argument("count");
        if (n == 0 || i >= n) {
            err = "shard '" + text + "': expected i/n with 0 <= i < n";
            return false;
        }
        out.index = i;
        out.count = n;
        return true;
    } catch (const std::exception&) {
        err = "shard '" + text + "': expected i/n, e.g. 0/4";
        return false;
    }
}

namespace {
std::string rel_name_for(const fs::path& p, const fs::path& base) {
    std::error_code ec;
    fs::path rel = fs::relative(p, base, ec);
    std::string s = (ec || rel.empty() || rel.string().starts_with("..")) ? p.filename().string() : rel.string();
    if (s.ends_with(".osl")) s.resize(s.size() - 4);
    // Keep names filesystem-safe and free of upward steps.
    for (char& c : s)
        if (c == ':' || c == '\\') c = '_';
    while (s.find("../") != std::string::npos) s.replace(s.find("../"), 3, "up/");
    return s;
}
}  // namespace

std::vector<BatchItem> collect_batch_inputs(const std::string& src, SourceManager& sm, Diagnostics& diag) {
    std::vector<BatchItem> items;
    std::error_code ec;
    if (fs::is_directory(src, ec)) {
        for (auto it = fs::recursive_directory_iterator(src, ec); !ec && it != fs::recursive_directory_iterator();
             it.increment(ec)) {
            if (it->is_regular_file() && it->path().extension() == ".osl")
                items.push_back({it->path().string(), rel_name_for(it->path(), src), 0});
        }
    } else if (fs::is_regular_file(src, ec)) {
        auto id = sm.load(src);
        if (!id) {
            diag.error({}, "cannot read manifest '{}'", src);
            return {};
        }
        fs::path base = fs::path(src).parent_path();
        std::string_view text = sm.text(*id);
        uint32_t line_no = 0;
        size_t pos = 0;
        while (pos <= text.size()) {
            size_t e = text.find('\n', pos);
            if (e == std::string_view::npos) e = text.size();
            std::string line(text.substr(pos, e - pos));
            ++line_no;
            pos = e + 1;
            if (auto h = line.find('#'); h != std::string::npos) line.resize(h);
            while (!line.empty() && std::isspace(static_cast<unsigned char>(line.back()))) line.pop_back();
            size_t b = 0;
            while (b < line.size() && std::isspace(static_cast<unsigned char>(line[b]))) ++b;
            line = line.substr(b);
            if (line.empty()) continue;
            fs::path p = fs::path(line).is_absolute() ? fs::path(line) : base / line;
            if (!fs::is_regular_file(p, ec)) {
                diag.error({*id, line_no, static_cast<uint32_t>(b + 1)}, "no such material file '{}'", p.string());
                continue;
            }
            items.push_back({p.lexically_normal().string(), rel_name_for(p.lexically_normal(), base), 0});
        }
    } else {
        diag.error({}, "'{}' is neither a folder nor a manifest file", src);
        return {};
    }
    std::sort(items.begin(), items.end(), [](const BatchItem& a, const BatchItem& b) { return a.path < b.path; });
    items.erase(std::unique(items.begin(), items.end(), [](const BatchItem& a, const BatchItem& b) { return a.path == b.path; }),
                items.end());
    // Two inputs must not share an output name: suffix later duplicates.
    std::unordered_set<std::string> seen;
    for (size_t i = 0; i < items.size(); ++i) {
        items[i].index = i;
        std::string n = items[i].rel_name;
        int k = 1;
        while (seen.count(n)) n = items[i].rel_name + "_" + std::to_string(++k);
        items[i].rel_name = n;
        seen.insert(n);
    }
    return items;
}

std::vector<BatchItem> select_shard(const std::vector<BatchItem>& all, const Shard& shard) {
    std::vector<BatchItem> out;
    for (const BatchItem& it : all)
        if (it.index % shard.count == shard.index) out.push_back(it);
    return out;
}

}  // namespace cl::pipeline
