#include "frontend/shader_group.h"

#include <pugixml.hpp>

#include <filesystem>
#include <string_view>

namespace cl {
namespace {

namespace fs = std::filesystem;

enum class GKind { Word, Number, String, Punct, Metadata, End };

struct GTok {
    GKind kind = GKind::End;
    std::string text;
    SourceLoc loc;
};

bool is_word_start(char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || c == '_';
}
bool is_digit(char c) { return c >= '0' && c <= '9'; }
bool is_word_char(char c) { return is_word_start(c) || is_digit(c); }

// The five predefined XML entities; scene files are read with entity decoding off so
// that byte offsets stay those of the file.
std::string decode_xml_entities(std::string_view s) {
    std::string out;
    for (size_t i = 0; i < s.size(); ++i) {
        if (s[i] == '&') {
            static const std::pair<std::string_view, char> kEntities[] = {
                {"&lt;", '<'}, {"&gt;", '>'}, {"&amp;", '&'}, {"&quot;", '"'}, {"&apos;", '\''}};
            bool hit = false;
            for (const auto& [name, c] : kEntities)
                if (s.substr(i, name.size()) == name) {
                    out += c;
                    i += name.size() - 1;
                    hit = true;
                    break;
                }
            if (hit) continue;
        }
        out += s[i];
    }
    return out;
}

// Splits a stretch [begin, end) of a registered file into group tokens.
class GroupLexer {
public:
    GroupLexer(uint32_t file, std::string_view text, size_t begin, size_t end, bool xml,
               Diagnostics& diag)
        : file_(file), text_(text), p_(begin), end_(end), xml_(xml), diag_(diag) {
        for (size_t i = 0; i < begin; ++i)
            if (text[i] == '\n') ++line_, line_start_ = i + 1;
    }

    void run(std::vector<GTok>& out) {
        while (true) {
            skip_space();
            if (p_ >= end_) return;
            GTok t;
            t.loc = here();
            char c = text_[p_];
            if (is_word_start(c)) {
                size_t s = p_;
                while (p_ < end_ && is_word_char(text_[p_])) ++p_;
                t.kind = GKind::Word;
                t.text = std::string(text_.substr(s, p_ - s));
            } else if (is_digit(c) || ((c == '-' || c == '+' || c == '.') && p_ + 1 < end_ &&
                                       (is_digit(text_[p_ + 1]) || text_[p_ + 1] == '.'))) {
                t.kind = GKind::Number;
                t.text = number();
            } else if (c == '"') {
                if (!string(t)) continue;
            } else if (c == '[' && p_ + 1 < end_ && text_[p_ + 1] == '[') {
                if (!metadata(t)) return;
            } else if (c == ';' || c == '.' || c == '[' || c == ']' || c == ',' || c == '=') {
                t.kind = GKind::Punct;
                t.text = std::string(1, c);
                ++p_;
            } else {
                diag_.error(t.loc, "unexpected character '{}' in shader group", c);
                ++p_;
                continue;
            }
            out.push_back(std::move(t));
        }
    }

private:
    SourceLoc here() const {
        return {file_, line_, static_cast<uint32_t>(p_ - line_start_ + 1)};
    }
    void advance_over(char c) {
        if (c == '\n') ++line_, line_start_ = p_ + 1;
        ++p_;
    }
    void skip_space() {
        while (p_ < end_) {
            char c = text_[p_];
            if (c == ' ' || c == '\t' || c == '\r' || c == '\n') {
                advance_over(c);
            } else if (c == '#' || (c == '/' && p_ + 1 < end_ && text_[p_ + 1] == '/')) {
                while (p_ < end_ && text_[p_] != '\n') ++p_;
            } else {
                return;
            }
        }
    }
    std::string number() {
        size_t s = p_;
        if (text_[p_] == '-' || text_[p_] == '+') ++p_;
        while (p_ < end_ && (is_digit(text_[p_]) || text_[p_] == '.')) ++p_;
        if (p_ < end_ && (text_[p_] == 'e' || text_[p_] == 'E')) {
            ++p_;
            if (p_ < end_ && (text_[p_] == '-' || text_[p_] == '+')) ++p_;
            while (p_ < end_ && is_digit(text_[p_])) ++p_;
        }
        while (p_ < end_ && is_word_char(text_[p_])) ++p_;  // a bad suffix stays in the text
        return std::string(text_.substr(s, p_ - s));
    }
    bool string(GTok& t) {
        SourceLoc start = here();
        ++p_;
        std::string raw;
        while (p_ < end_ && text_[p_] != '"' && text_[p_] != '\n') {
            char c = text_[p_++];
            if (c == '\\' && p_ < end_) {
                char e = text_[p_++];
                raw += e == 'n' ? '\n' : e == 't' ? '\t' : e;
            } else {
                raw += c;
            }
        }
        if (p_ >= end_ || text_[p_] != '"') {
            diag_.error(start, "unterminated string in shader group");
            return false;
        }
        ++p_;
        t.kind = GKind::String;
        t.text = xml_ ? decode_xml_entities(raw) : raw;
        return true;
    }
    bool metadata(GTok& t) {
        SourceLoc start = here();
        p_ += 2;
        size_t s = p_;
        bool in_string = false;
        while (p_ < end_) {
            char c = text_[p_];
            if (c == '"') in_string = !in_string;
            if (!in_string && c == ']' && p_ + 1 < end_ && text_[p_ + 1] == ']') break;
            advance_over(c);
        }
        if (p_ >= end_) {
            diag_.error(start, "metadata '[[' has no matching ']]'");
            return false;
        }
        t.kind = GKind::Metadata;
        std::string_view body = text_.substr(s, p_ - s);
        while (!body.empty() && (body.front() == ' ' || body.front() == '\t')) body.remove_prefix(1);
        while (!body.empty() && (body.back() == ' ' || body.back() == '\t')) body.remove_suffix(1);
        t.text = xml_ ? decode_xml_entities(body) : std::string(body);
        p_ += 2;
        return true;
    }

    uint32_t file_;
    std::string_view text_;
    size_t p_, end_;
    bool xml_;
    Diagnostics& diag_;
    uint32_t line_ = 1;
    size_t line_start_ = 0;
};

bool known_type(const std::string& t) {
    return t == "int" || t == "float" || t == "color" || t == "point" || t == "vector" ||
           t == "normal" || t == "matrix" || t == "string";
}

// Statement-level parser over the group tokens.
class GroupParser {
public:
    GroupParser(std::vector<GTok> toks, SourceLoc end_loc, Diagnostics& diag)
        : toks_(std::move(toks)), diag_(diag) {
        GTok end;
        end.loc = end_loc;
        toks_.push_back(std::move(end));
    }

    bool run(ShaderGroup& g) {
        size_t errors_before = diag_.error_count();
        while (cur().kind != GKind::End && !diag_.saturated()) {
            bool ok = is_word("shader")    ? shader(g)
                      : is_word("connect") ? connect(g)
                                           : param();
            if (!ok) recover();
        }
        if (!pending_.empty())
            diag_.error(pending_.front().loc,
                        "parameter '{}' is not followed by a 'shader' statement that uses it",
                        pending_.front().name);
        return diag_.error_count() == errors_before;
    }

private:
    const GTok& cur() const { return toks_[pos_]; }
    bool is_word(const char* w) const { return cur().kind == GKind::Word && cur().text == w; }
    bool is_punct(const char* p) const { return cur().kind == GKind::Punct && cur().text == p; }
    std::string describe() const {
        return cur().kind == GKind::End ? "the end of the group" : "'" + cur().text + "'";
    }
    bool fail(const std::string& what) {
        diag_.error(cur().loc, "expected {} in shader group, found {}", what, describe());
        return false;
    }
    void recover() {
        while (cur().kind != GKind::End && !is_punct(";")) ++pos_;
        if (is_punct(";")) ++pos_;
    }
    // `;`, or nothing before the end of the group (testrender allows that).
    bool end_of_statement() {
        if (is_punct(";")) {
            ++pos_;
            return true;
        }
        return cur().kind == GKind::End || fail("';'");
    }
    bool name(std::string& out, const char* what) {
        if (cur().kind != GKind::Word && cur().kind != GKind::String) return fail(what);
        out = toks_[pos_++].text;
        return true;
    }

    bool shader(ShaderGroup& g) {
        GroupLayer layer;
        layer.loc = cur().loc;
        ++pos_;
        if (!name(layer.shader, "a shader name") || !name(layer.name, "a layer name")) return false;
        if (!end_of_statement()) return false;
        for (const GroupLayer& l : g.layers)
            if (l.name == layer.name) {
                diag_.error(layer.loc, "duplicate layer name '{}' in shader group", layer.name);
                diag_.note(l.loc, "the first layer '{}' is here", l.name);
                return true;
            }
        layer.params = std::move(pending_);
        pending_.clear();
        g.layers.push_back(std::move(layer));
        return true;
    }

    // layer.param, where param may continue with .member or [index].
    bool endpoint(std::string& layer, std::string& param) {
        if (!name(layer, "a layer name")) return false;
        if (!is_punct(".")) return fail("'.' after the layer name");
        ++pos_;
        if (cur().kind != GKind::Word) return fail("a parameter name");
        param = toks_[pos_++].text;
        while (true) {
            if (is_punct(".") && toks_[pos_ + 1].kind == GKind::Word) {
                param += "." + toks_[pos_ + 1].text;
                pos_ += 2;
            } else if (is_punct("[") && toks_[pos_ + 1].kind == GKind::Number &&
                       toks_[pos_ + 2].kind == GKind::Punct && toks_[pos_ + 2].text == "]") {
                param += "[" + toks_[pos_ + 1].text + "]";
                pos_ += 3;
            } else {
                return true;
            }
        }
    }

    bool connect(ShaderGroup& g) {
        GroupConnection c;
        c.loc = cur().loc;
        ++pos_;
        SourceLoc src_loc = cur().loc;
        if (!endpoint(c.src_layer, c.src_param)) return false;
        SourceLoc dst_loc = cur().loc;
        if (!endpoint(c.dst_layer, c.dst_param) || !end_of_statement()) return false;
        auto find = [&](const std::string& n, SourceLoc at, size_t& index) {
            for (size_t i = 0; i < g.layers.size(); ++i)
                if (g.layers[i].name == n) return index = i, true;
            diag_.error(at, "connect: no layer named '{}' has been declared before this point",
                        n);
            return false;
        };
        if (!find(c.src_layer, src_loc, c.src_index) || !find(c.dst_layer, dst_loc, c.dst_index))
            return true;
        if (c.src_index >= c.dst_index) {
            diag_.error(c.loc,
                        "connect: the source layer '{}' must be declared before the destination "
                        "layer '{}'",
                        c.src_layer, c.dst_layer);
            return true;
        }
        g.connections.push_back(std::move(c));
        return true;
    }

    bool param() {
        GroupParam p;
        p.loc = cur().loc;
        if (is_word("param")) ++pos_;
        if (cur().kind != GKind::Word) return fail("'param', 'shader' or 'connect'");
        if (!known_type(cur().text)) {
            diag_.error(cur().loc,
                        "unknown parameter type '{}' (expected int, float, color, point, vector, "
                        "normal, matrix or string)",
                        cur().text);
            return false;
        }
        p.type = toks_[pos_++].text;
        if (is_punct("[")) {
            ++pos_;
            p.array_length = 0;
            if (cur().kind == GKind::Number) {
                const std::string& n = cur().text;
                if (n.find_first_not_of("0123456789") != std::string::npos || n.size() > 6 ||
                    std::stoi(n) == 0)
                    return fail("a positive array length");
                p.array_length = std::stoi(n);
                ++pos_;
            }
            if (!is_punct("]")) return fail("']' after the array length");
            ++pos_;
        }
        if (cur().kind != GKind::Word) return fail("a parameter name");
        p.name = toks_[pos_++].text;
        while (cur().kind == GKind::Number || cur().kind == GKind::String) {
            if (!check_value(p)) return false;
            p.values.push_back(cur().text);
            p.value_locs.push_back(cur().loc);
            ++pos_;
        }
        if (cur().kind == GKind::Metadata) p.metadata = toks_[pos_++].text;
        if (p.values.empty()) return fail("a value for parameter '" + p.name + "'");
        size_t max = static_cast<size_t>(p.components()) *
                     static_cast<size_t>(p.array_length > 0 ? p.array_length : 1);
        if (p.array_length != 0 && p.values.size() > max) {
            diag_.error(p.value_locs[max], "too many values for {} parameter '{}' (at most {})",
                        p.type + (p.array_length > 0 ? fmt::format("[{}]", p.array_length) : ""),
                        p.name, max);
            return false;
        }
        if (!end_of_statement()) return false;
        for (GroupParam& q : pending_)
            if (q.name == p.name) {  // testrender keeps the last value
                q = std::move(p);
                return true;
            }
        pending_.push_back(std::move(p));
        return true;
    }

    bool check_value(const GroupParam& p) {
        const GTok& v = cur();
        if (p.is_string()) {
            if (v.kind != GKind::String)
                return fail("a quoted string value for string parameter '" + p.name + "'");
            return true;
        }
        if (v.kind != GKind::Number)
            return fail("a number for " + p.type + " parameter '" + p.name + "'");
        size_t used = 0;
        bool ok = true;
        try {
            if (p.type == "int") {
                (void)std::stoll(v.text, &used);
            } else {
                (void)std::stod(v.text, &used);
            }
        } catch (const std::exception&) {
            ok = false;
        }
        if (!ok || used != v.text.size()) {
            diag_.error(v.loc, "'{}' is not a valid {} value for parameter '{}'", v.text,
                        p.type == "int" ? "integer" : "number", p.name);
            return false;
        }
        return true;
    }

    std::vector<GTok> toks_;
    Diagnostics& diag_;
    size_t pos_ = 0;
    std::vector<GroupParam> pending_;
};

SourceLoc loc_of_offset(uint32_t file, std::string_view text, size_t offset) {
    SourceLoc loc{file, 1, 1};
    size_t line_start = 0;
    for (size_t i = 0; i < offset && i < text.size(); ++i)
        if (text[i] == '\n') ++loc.line, line_start = i + 1;
    loc.col = static_cast<uint32_t>(offset - line_start + 1);
    return loc;
}

std::string folder_of(const std::string& path) {
    fs::path parent = fs::path(path).parent_path();
    return parent.empty() ? std::string(".") : parent.string();
}

bool looks_like_xml(const std::string& path, std::string_view text) {
    if (path.size() >= 4 && path.compare(path.size() - 4, 4, ".xml") == 0) return true;
    size_t i = text.find_first_not_of(" \t\r\n");
    return i != std::string_view::npos && text[i] == '<';
}

std::optional<std::vector<ShaderGroup>> groups_of_xml(uint32_t file, const SourceManager& sm,
                                                      Diagnostics& diag) {
    std::string_view text = sm.text(file);
    pugi::xml_document doc;
    // No entity or end-of-line conversion: text nodes keep the file's byte offsets.
    unsigned flags = pugi::parse_default & ~(pugi::parse_escapes | pugi::parse_eol);
    pugi::xml_parse_result r = doc.load_buffer(text.data(), text.size(), flags);
    if (!r) {
        diag.error(loc_of_offset(file, text, static_cast<size_t>(r.offset)), "malformed XML: {}",
                   r.description());
        return std::nullopt;
    }
    std::vector<ShaderGroup> groups;
    bool ok = true;
    // Document order, iteratively (a deep XML file must not overflow the stack).
    std::vector<pugi::xml_node> stack{doc};
    while (!stack.empty()) {
        pugi::xml_node n = stack.back();
        stack.pop_back();
        for (pugi::xml_node c = n.last_child(); c; c = c.previous_sibling())
            if (c.type() == pugi::node_element) stack.push_back(c);
        if (n.type() != pugi::node_element || std::string_view(n.name()) != "ShaderGroup") continue;
        ShaderGroup g;
        g.name = n.attribute("name").value();
        g.usage = n.attribute("type") ? n.attribute("type").value() : "surface";
        g.folder = folder_of(sm.name(file));
        size_t at = static_cast<size_t>(n.offset_debug());
        g.loc = loc_of_offset(file, text, at > 0 ? at - 1 : 0);  // the '<'
        std::vector<GTok> toks;
        SourceLoc end_loc = g.loc;
        for (pugi::xml_node c = n.first_child(); c; c = c.next_sibling()) {
            if (c.type() != pugi::node_pcdata && c.type() != pugi::node_cdata) continue;
            std::string_view value = c.value();
            size_t off = static_cast<size_t>(c.offset_debug());
            if (text.substr(off, value.size()) != value) off = text.find(value, off);
            if (off == std::string_view::npos) off = at;
            GroupLexer(file, text, off, off + value.size(), true, diag).run(toks);
            end_loc = loc_of_offset(file, text, off + value.size());
        }
        size_t before = diag.error_count();
        ok &= GroupParser(std::move(toks), end_loc, diag).run(g) && diag.error_count() == before;
        groups.push_back(std::move(g));
    }
    if (!ok) return std::nullopt;
    return groups;
}

}  // namespace

int GroupParam::components() const {
    if (type == "color" || type == "point" || type == "vector" || type == "normal") return 3;
    if (type == "matrix") return 16;
    return 1;
}

std::optional<ShaderGroup> parse_shader_group(uint32_t file_id, const SourceManager& sm,
                                              Diagnostics& diag) {
    std::string_view text = sm.text(file_id);
    ShaderGroup g;
    g.usage = "surface";
    g.folder = folder_of(sm.name(file_id));
    g.loc = {file_id, 1, 1};
    std::vector<GTok> toks;
    size_t before = diag.error_count();
    GroupLexer(file_id, text, 0, text.size(), false, diag).run(toks);
    bool ok = GroupParser(std::move(toks), loc_of_offset(file_id, text, text.size()), diag).run(g);
    if (!ok || diag.error_count() != before) return std::nullopt;
    return g;
}

std::optional<std::vector<ShaderGroup>> read_scene_shader_groups(const std::string& path,
                                                                 SourceManager& sm,
                                                                 Diagnostics& diag) {
    std::optional<uint32_t> file = sm.load(path);
    if (!file) {
        diag.error({}, "cannot read shader group file '{}'", path);
        return std::nullopt;
    }
    return groups_of_xml(*file, sm, diag);
}

std::optional<ShaderGroup> read_shader_group(const std::string& spec, SourceManager& sm,
                                             Diagnostics& diag) {
    std::string path = spec;
    size_t index = 0;
    bool indexed = false;
    size_t hash = spec.rfind('#');
    if (hash != std::string::npos) {
        std::string n = spec.substr(hash + 1);
        if (n.empty() || n.size() > 6 || n.find_first_not_of("0123456789") != std::string::npos) {
            diag.error({}, "bad shader group index '#{}' in '{}' (expected FILE#N, N >= 0)", n,
                       spec);
            return std::nullopt;
        }
        path = spec.substr(0, hash);
        index = std::stoul(n);
        indexed = true;
    }
    std::optional<uint32_t> file = sm.load(path);
    if (!file) {
        diag.error({}, "cannot read shader group file '{}'", path);
        return std::nullopt;
    }
    if (!looks_like_xml(path, sm.text(*file))) {
        if (indexed && index != 0) {
            diag.error({*file, 0, 0}, "'{}' holds one shader group; '#{}' is out of range", path,
                       index);
            return std::nullopt;
        }
        return parse_shader_group(*file, sm, diag);
    }
    std::optional<std::vector<ShaderGroup>> groups = groups_of_xml(*file, sm, diag);
    if (!groups) return std::nullopt;
    if (index >= groups->size()) {
        diag.error({*file, 0, 0},
                   "'{}' has {} <ShaderGroup> element{}; index #{} is out of range (0-based)",
                   path, groups->size(), groups->size() == 1 ? "" : "s", index);
        return std::nullopt;
    }
    return std::move((*groups)[index]);
}

}  // namespace cl
