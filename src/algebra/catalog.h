#pragma once
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "algebra/types.h"

namespace cl {

enum class ClosureKind : uint8_t { Bsdf, Bssrdf, Edf, Vdf, Special, Combinator };

// Closure flags, from the catalog's "flags" list.
enum ClosureFlag : uint32_t {
    kReflects = 1u << 0,
    kTransmits = 1u << 1,
    kDelta = 1u << 2,
    kStraight = 1u << 3,  // straight-through transmission (transparent): a cutout
    kLayerable = 1u << 4,
    kEmits = 1u << 5,
    kVolume = 1u << 6,
    kSubsurface = 1u << 7,
    kBackground = 1u << 8,
    kHoldout = 1u << 9,
    kDebug = 1u << 10,
    kLayer = 1u << 11,
    kOpaque = 1u << 12,  // renderer-specific, declared in a shader, unknown to the catalog
};

struct ClosureParam {
    std::string name;
    Type type = Type::Float;
    int array_len = 0;          // > 0 for "color[8]"
    bool has_default = false;   // optional trailing positional parameter
    double num_default = 0.0;   // for int/float defaults
    std::string str_default;    // for string defaults
};

// One closure of the catalog. A closure term has one child per entry of `params`
// followed by one per entry of `keywords`, always all of them (defaults filled in).
struct ClosureDecl {
    uint32_t id = 0;
    std::string name;
    ClosureKind kind = ClosureKind::Bsdf;
    uint32_t flags = 0;
    std::string section;  // "osl", "materialx", "cycles", "shader" (opaque)
    std::string doc;
    std::vector<ClosureParam> params;
    std::vector<ClosureParam> keywords;
    // A variant (e.g. the 5-argument microfacet) is only a front-end spelling: the
    // front-end lowers it with `lower_to`, an OSL call over the variant's params.
    std::string variant;
    std::string lower_to;

    size_t arity() const { return params.size() + keywords.size(); }
    int param_index(std::string_view n) const;    // positional index or -1
    int keyword_index(std::string_view n) const;  // index into keywords or -1
    bool has(ClosureFlag f) const { return (flags & f) != 0; }
};

// The closure catalog, loaded from closures/catalog.json (compiled into the binary).
class Catalog {
public:
    // The built-in catalog. Throws std::runtime_error if the embedded JSON is invalid.
    static const Catalog& builtin();
    // Parses a catalog JSON document. Throws std::runtime_error with a message.
    static Catalog from_json(std::string_view json_text);

    const std::vector<ClosureDecl>& all() const { return decls_; }
    const ClosureDecl& get(uint32_t id) const { return decls_[id]; }
    size_t size() const { return decls_.size(); }
    // All entries with this name (the main form first, then variants).
    std::vector<const ClosureDecl*> find_all(std::string_view name) const;
    // The main (non-variant) form, or null.
    const ClosureDecl* find(std::string_view name) const;

private:
    std::vector<ClosureDecl> decls_;
};

std::string_view closure_kind_name(ClosureKind k);

}  // namespace cl
