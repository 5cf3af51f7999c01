#include "algebra/catalog.h"

#include <nlohmann/json.hpp>
#include <stdexcept>

namespace cl {

std::string_view embedded_catalog_json();  // generated from closures/catalog.json

namespace {

ClosureKind kind_from(const std::string& s) {
    if (s == "bsdf") return ClosureKind::Bsdf;
    if (s == "bssrdf") return ClosureKind::Bssrdf;
    if (s == "edf") return ClosureKind::Edf;
    if (s == "vdf") return ClosureKind::Vdf;
    if (s == "special") return ClosureKind::Special;
    if (s == "combinator") return ClosureKind::Combinator;
    throw std::runtime_error("catalog: unknown closure kind '" + s + "'");
}

uint32_t flag_from(const std::string& s) {
    static const std::pair<const char*, uint32_t> names[] = {
        {"reflects", kReflects}, {"transmits", kTransmits}, {"delta", kDelta}, {"straight", kStraight},
        {"layerable", kLayerable}, {"emits", kEmits}, {"volume", kVolume}, {"subsurface", kSubsurface},
        {"background", kBackground}, {"holdout", kHoldout}, {"debug", kDebug}, {"layer", kLayer},
        {"opaque", kOpaque}};
    for (auto& [n, f] : names)
        if (s == n) return f;
    throw std::runtime_error("catalog: unknown closure flag '" + s + "'");
}

ClosureParam param_from(const nlohmann::json& j, const std::string& closure) {
    ClosureParam p;
    p.name = j.at("name").get<std::string>();
    std::string t = j.at("type").get<std::string>();
    if (auto b = t.find('['); b != std::string::npos) {
        p.array_len = std::stoi(t.substr(b + 1));
        t = t.substr(0, b);
    }
    auto ty = type_from_name(t);
    if (!ty) throw std::runtime_error("catalog: " + closure + "." + p.name + ": unknown type '" + t + "'");
    p.type = p.array_len ? Type::Array : *ty;
    if (j.contains("default")) {
        p.has_default = true;
        const auto& d = j["default"];
        if (d.is_string()) p.str_default = d.get<std::string>();
        else p.num_default = d.get<double>();
    }
    return p;
}

}  // namespace

int ClosureDecl::param_index(std::string_view n) const {
    for (size_t i = 0; i < params.size(); ++i)
        if (params[i].name == n) return static_cast<int>(i);
    return -1;
}

int ClosureDecl::keyword_index(std::string_view n) const {
    for (size_t i = 0; i < keywords.size(); ++i)
        if (keywords[i].name == n) return static_cast<int>(i);
    return -1;
}

Catalog Catalog::from_json(std::string_view text) {
    Catalog cat;
    nlohmann::json doc;
    try {
        doc = nlohmann::json::parse(text);
    } catch (const nlohmann::json::exception& e) {
        throw std::runtime_error(std::string("catalog: invalid JSON: ") + e.what());
    }
    try {
        for (const auto& j : doc.at("closures")) {
            ClosureDecl d;
            d.id = static_cast<uint32_t>(cat.decls_.size());
            d.name = j.at("name").get<std::string>();
            d.kind = kind_from(j.at("kind").get<std::string>());
            for (const auto& f : j.value("flags", nlohmann::json::array())) d.flags |= flag_from(f.get<std::string>());
            d.section = j.value("section", "osl");
            d.doc = j.value("doc", "");
            for (const auto& p : j.value("params", nlohmann::json::array())) d.params.push_back(param_from(p, d.name));
            for (const auto& p : j.value("keywords", nlohmann::json::array()))
                d.keywords.push_back(param_from(p, d.name));
            d.variant = j.value("variant", "");
            d.lower_to = j.value("lower_to", "");
            cat.decls_.push_back(std::move(d));
        }
    } catch (const nlohmann::json::exception& e) {
        throw std::runtime_error(std::string("catalog: ") + e.what());
    }
    return cat;
}

const Catalog& Catalog::builtin() {
    static const Catalog cat = from_json(embedded_catalog_json());
    return cat;
}

std::vector<const ClosureDecl*> Catalog::find_all(std::string_view name) const {
    std::vector<const ClosureDecl*> out;
    for (const auto& d : decls_)
        if (d.name == name && d.variant.empty()) out.insert(out.begin(), &d);
        else if (d.name == name) out.push_back(&d);
    return out;
}

const ClosureDecl* Catalog::find(std::string_view name) const {
    for (const auto& d : decls_)
        if (d.name == name && d.variant.empty()) return &d;
    return nullptr;
}

std::string_view closure_kind_name(ClosureKind k) {
    switch (k) {
        case ClosureKind::Bsdf: return "bsdf";
        case ClosureKind::Bssrdf: return "bssrdf";
        case ClosureKind::Edf: return "edf";
        case ClosureKind::Vdf: return "vdf";
        case ClosureKind::Special: return "special";
        case ClosureKind::Combinator: return "combinator";
    }
    return "?";
}

}  // namespace cl
