#include "algebra/material.h"

#include <algorithm>
#include <bit>
#include <cstring>
#include <type_traits>

#include "algebra/fold.h"
#include "algebra/signed_zero.h"

namespace cl {

const char* op_name(Op op) {
    switch (op) {
        case Op::Const: return "const";
        case Op::Global: return "global";
        case Op::Param: return "param";
        case Op::Call: return "call";
        case Op::Closure: return "closure";
        case Op::Scale: return "scale";
        case Op::Sum: return "sum";
        case Op::Layer: return "layer";
    }
    return "?";
}

namespace {

inline uint32_t fbits(float f) { return std::bit_cast<uint32_t>(f); }

// Multiply-xor hashing of the identity, 64 bits at a time: interning runs for nearly
// every step of a rewrite, and a multiply per word is the cheapest mixing that still
// spreads the bits (the final fold moves the high bits down into the table index).
inline uint64_t mix_word(uint64_t h, uint64_t v) { return (h ^ v) * 0x9e3779b97f4a7c15ull; }

uint64_t hash_key(Op op, Type type, int32_t ival, const float f[3], std::span<const TermId> kids) {
    uint64_t h = mix_word(0x243f6a8885a308d3ull,
                          uint64_t(op) | (uint64_t(type) << 8) | (uint64_t(kids.size()) << 16) | (uint64_t(uint32_t(ival)) << 32));
    h = mix_word(h, (uint64_t(fbits(f[0])) << 32) | fbits(f[1]));
    h = mix_word(h, fbits(f[2]));
    size_t i = 0;
    for (; i + 1 < kids.size(); i += 2) h = mix_word(h, (uint64_t(kids[i]) << 32) | kids[i + 1]);
    if (i < kids.size()) h = mix_word(h, kids[i]);
    h ^= h >> 29;
    h *= 0xbf58476d1ce4e5b9ull;
    h ^= h >> 32;
    return h;
}

// Sort key of a canonical summand's base: catalog closures by catalog id, then layers.
struct SummandKey {
    uint32_t group, closure, id;
    auto operator<=>(const SummandKey&) const = default;
};

// A vector whose first N elements live on the stack. The builders run at every rewrite
// step, and heap allocation of their temporaries was their main cost. T must be
// trivially copyable (no initialisers run for the inline storage).
template <class T, size_t N>
class SmallVec {
public:
    static_assert(std::is_trivially_copyable_v<T>);
    SmallVec() = default;
    SmallVec(const SmallVec&) = delete;
    SmallVec& operator=(const SmallVec&) = delete;

    void push_back(const T& v) {
        if (size_ == cap_) grow();
        data_[size_++] = v;
    }
    size_t size() const { return size_; }
    bool empty() const { return size_ == 0; }
    T* begin() { return data_; }
    T* end() { return data_ + size_; }
    T& operator[](size_t i) { return data_[i]; }
    std::span<const T> span() const { return {data_, size_}; }

private:
    void grow() {
        std::vector<T> bigger(cap_ * 2);
        std::copy(data_, data_ + size_, bigger.begin());
        heap_.swap(bigger);
        data_ = heap_.data();
        cap_ = heap_.size();
    }
    T inline_[N];
    std::vector<T> heap_;
    T* data_ = inline_;
    size_t size_ = 0;
    size_t cap_ = N;
};

// A summand split into its weight (kNoTerm for 1) and base.
struct Part {
    TermId w, b;
};

// Linear probing in an open-addressing table of {id, hash} slots sized to a power of
// two (terms and strings alike): the id that `same` accepts, else kNoTerm with `slot`
// left on the empty slot where the probe ended, which is where that id belongs.
template <class Table, class Same>
[[gnu::always_inline]] inline uint32_t probe(const Table& table, uint32_t h, Same&& same, size_t& slot) {
    const size_t mask = table.size() - 1;
    for (slot = h & mask;; slot = (slot + 1) & mask) {
        const uint32_t id = table[slot].id;
        if (id == kNoTerm || (table[slot].hash == h && same(id))) return id;
    }
}

// The fields hash-consing compares besides the children (floats by bits: -0 is
// already folded into +0 by the callers).
inline bool same_fields(const Term& t, Op op, Type type, int32_t ival, const float f[3]) {
    return t.op == op && t.type == type && t.ival == ival && fbits(t.f[0]) == fbits(f[0]) &&
           fbits(t.f[1]) == fbits(f[1]) && fbits(t.f[2]) == fbits(f[2]);
}

// Whether the children match, id by id: terms have a few children, for which a loop
// is cheaper than std::equal's call of memcmp.
inline bool same_kids(std::span<const TermId> a, const TermId* b) {
    for (size_t i = 0; i < a.size(); ++i)
        if (a[i] != b[i]) return false;
    return true;
}

}  // namespace

Material::Material(const Catalog& catalog) : catalog_(&catalog) {
    terms_.reserve(256);
    kids_.reserve(512);
    table_.assign(512, Slot{});
    null_ = intern(Op::Sum, Type::Closure, 0, nullptr, {});
}

// Appends a new term whose probe for hash h ended on the empty `slot`. Inlined into
// both interns: as a call of its own, its eight arguments cost more than it saved.
[[gnu::always_inline]] inline TermId Material::insert(size_t slot, uint32_t h, Op op, Type type, int32_t ival,
                                                      const float f[3], std::span<const TermId> kid_ids,
                                                      SourceLoc loc) {
    Term t;
    t.op = op;
    t.type = type;
    t.nkids = static_cast<uint16_t>(kid_ids.size());
    t.kids_begin = static_cast<uint32_t>(kids_.size());
    t.ival = ival;
    std::memcpy(t.f, f, sizeof t.f);
    t.loc = loc;
    if (!kid_ids.empty()) kids_.insert(kids_.end(), kid_ids.begin(), kid_ids.end());
    const TermId id = static_cast<TermId>(terms_.size());
    terms_.push_back(t);
    table_[slot] = {id, h};
    if (++table_count_ * 2 > table_.size()) grow_table(table_);
    return id;
}

void Material::grow_table(std::vector<Slot>& table) {
    // Twice the size, re-inserted by the stored hashes.
    std::vector<Slot> old(table.size() * 2);
    table.swap(old);
    const size_t mask = table.size() - 1;
    for (const Slot& e : old) {
        if (e.id == kNoTerm) continue;
        size_t s = e.hash & mask;
        while (table[s].id != kNoTerm) s = (s + 1) & mask;
        table[s] = e;
    }
}

TermId Material::intern(Op op, Type type, int32_t ival, const float fin[3], std::span<const TermId> kid_ids,
                        SourceLoc loc) {
    float f[3] = {0, 0, 0};
    if (fin)
        for (int i = 0; i < 3; ++i) f[i] = without_minus_zero(fin[i]);
    const uint32_t h = static_cast<uint32_t>(hash_key(op, type, ival, f, kid_ids));
    size_t slot;
    const TermId found = probe(table_, h, [&](TermId id) {
        const Term& t = terms_[id];
        return same_fields(t, op, type, ival, f) && t.nkids == kid_ids.size() &&
               same_kids(kid_ids, kids_.data() + t.kids_begin);
    }, slot);
    if (found != kNoTerm) return found;
    if (!kid_ids.empty() && kid_ids.data() >= kids_.data() && kid_ids.data() < kids_.data() + kids_.size()) {
        // The children are a span of this arena (e.g. kids(x)): appending could
        // reallocate under it, so copy them out first.
        std::vector<TermId> copy(kid_ids.begin(), kid_ids.end());
        return intern(op, type, ival, f, copy, loc);
    }
    return insert(slot, h, op, type, ival, f, kid_ids, loc);
}

uint32_t Material::leaf_hash(Op op, Type type, int32_t ival, float x, float y, float z) {
    // intern()'s hash of a term without children: each finds the other's terms.
    const float f[3] = {without_minus_zero(x), without_minus_zero(y), without_minus_zero(z)};
    return static_cast<uint32_t>(hash_key(op, type, ival, f, {}));
}

TermId Material::intern_leaf(Op op, Type type, int32_t ival, float x, float y, float z, SourceLoc loc) {
    return intern_leaf_hashed(op, type, ival, x, y, z, leaf_hash(op, type, ival, x, y, z), loc);
}

TermId Material::intern_leaf_hashed(Op op, Type type, int32_t ival, float x, float y, float z, uint32_t h,
                                    SourceLoc loc) {
    const float f[3] = {without_minus_zero(x), without_minus_zero(y), without_minus_zero(z)};
    size_t slot;
    const TermId found = probe(table_, h, [&](TermId id) {
        const Term& t = terms_[id];
        return same_fields(t, op, type, ival, f) && t.nkids == 0;
    }, slot);
    if (found != kNoTerm) return found;
    return insert(slot, h, op, type, ival, f, {}, loc);
}

// ---- constants and leaves ----------------------------------------------------

TermId Material::const_int(int v, SourceLoc loc) { return intern_leaf(Op::Const, Type::Int, v, 0, 0, 0, loc); }

TermId Material::const_float(float v, SourceLoc loc) { return intern_leaf(Op::Const, Type::Float, 0, v, v, v, loc); }

TermId Material::const_triple(Type t, float x, float y, float z, SourceLoc loc) {
    return intern_leaf(Op::Const, t, 0, x, y, z, loc);
}

TermId Material::const_string(std::string_view s, uint32_t hash, SourceLoc loc) {
    return intern_leaf(Op::Const, Type::String, static_cast<int32_t>(intern_string(s, hash)), 0, 0, 0, loc);
}

TermId Material::global(GlobalId g, SourceLoc loc) {
    return intern_leaf(Op::Global, global_type(g), static_cast<int32_t>(g), 0, 0, 0, loc);
}

TermId Material::param(uint32_t index, SourceLoc loc) {
    Type t = index < params.size() ? params[index].type : Type::Float;
    return intern(Op::Param, t, static_cast<int32_t>(index), nullptr, {}, loc);
}

// ---- function graph ----------------------------------------------------------

TermId Material::convert(TermId x, Type t, SourceLoc loc) {
    Type from = terms_[x].type;
    if (from == t) return x;
    return call(Fn::Cast, t, {x}, loc);
}

TermId Material::component(TermId x, int i, SourceLoc loc) {
    const Term& t = terms_[x];
    if (!is_triple(t.type)) return x;
    if (t.op == Op::Const) return const_float(t.f[i], loc);
    if (t.op == Op::Call && t.fn() == Fn::MakeTriple) return kid(x, i);
    if (t.op == Op::Call && t.fn() == Fn::Cast && !is_triple(terms_[kid(x, 0)].type))
        return convert(kid(x, 0), Type::Float, loc);
    return call(Fn::Comp, Type::Float, {x, const_int(i)}, loc);
}

TermId Material::call(Fn fn, Type result, std::span<const TermId> args, SourceLoc loc) {
    // The common case first: without a constant argument nothing folds, and the only
    // identities that may apply are those of select, neg and cast.
    size_t nconst = 0;
    for (TermId a : args) nconst += terms_[a].op == Op::Const;
    if (nconst == 0 && fn != Fn::Select && fn != Fn::Neg && fn != Fn::Cast)
        return intern(Op::Call, result, static_cast<int32_t>(fn), nullptr, args, loc);
    const BuiltinInfo& info = builtin_info(fn);
    if (info.foldable) {
        if (nconst == args.size() && !args.empty()) {
            TermId folded = fold(fn, result, args, loc);
            if (folded != kNoTerm) return folded;
        }
    }
    // Algebraic identities that keep the result type. x*0 -> 0 assumes finite x, as
    // OSL's own optimiser does; a NaN-producing x would otherwise poison weights.
    auto same = [&](TermId x) { return terms_[x].type == result ? x : convert(x, result, loc); };
    if (args.size() == 2 && is_numeric(result) && result != Type::Int) {
        TermId a = args[0], b = args[1];
        switch (fn) {
            case Fn::Add:
                if (is_const_zero(b)) return same(a);
                if (is_const_zero(a)) return same(b);
                break;
            case Fn::Sub:
                if (is_const_zero(b)) return same(a);
                break;
            case Fn::Mul:
                if (is_const_one(b)) return same(a);
                if (is_const_one(a)) return same(b);
                if (is_const_zero(a) || is_const_zero(b))
                    return is_triple(result) ? const_triple(result, 0, 0, 0, loc) : const_float(0, loc);
                break;
            case Fn::Div:
                if (is_const_one(b)) return same(a);
                break;
            default: break;
        }
    }
    if (fn == Fn::Select && args.size() == 3) {
        float c[3];
        if (const_value(args[0], c)) return same(c[0] != 0 ? args[1] : args[2]);
        if (args[1] == args[2]) return same(args[1]);
    }
    if (fn == Fn::Neg && args.size() == 1) {
        const Term& t = terms_[args[0]];
        if (t.op == Op::Call && t.fn() == Fn::Neg) return same(kid(args[0], 0));
    }
    if (fn == Fn::Cast && args.size() == 1) {
        const Term& t = terms_[args[0]];
        if (t.type == result) return args[0];
        // cast(cast(x)) between triple kinds or from a scalar: cast x directly.
        if (t.op == Op::Call && t.fn() == Fn::Cast && is_triple(result) && is_triple(t.type))
            return call(Fn::Cast, result, {kid(args[0], 0)}, loc);
    }
    return intern(Op::Call, result, static_cast<int32_t>(fn), nullptr, args, loc);
}

TermId Material::apply(Fn fn, std::span<const TermId> args, SourceLoc loc) {
    SmallVec<Type, 8> types;
    for (TermId a : args) types.push_back(terms_[a].type);
    const BuiltinInfo& info = builtin_info(fn);
    Type result;
    bool promote = false;
    switch (fn) {
        case Fn::Select:
            result = widest_type(types.span().subspan(1));
            promote = true;
            break;
        case Fn::Eq: case Fn::Ne: case Fn::Lt: case Fn::Le: case Fn::Gt: case Fn::Ge:
            result = Type::Int;
            promote = true;
            break;
        default:
            result = builtin_result_type(fn, types.span());
            promote = info.result == ResultRule::Widest;
            break;
    }
    if (!promote) return call(fn, result, args, loc);
    Type target = fn == Fn::Eq || fn == Fn::Ne || fn == Fn::Lt || fn == Fn::Le || fn == Fn::Gt || fn == Fn::Ge
                      ? widest_type(types.span())
                      : result;
    SmallVec<TermId, 8> conv;
    for (TermId a : args) conv.push_back(a);
    size_t first = fn == Fn::Select ? 1 : 0;
    for (size_t i = first; i < conv.size(); ++i) {
        Type t = terms_[conv[i]].type;
        if (!is_numeric(t) || t == target) continue;
        // Triple-kind mismatches (point - point) stay; only widen scalars and ints.
        if (is_triple(t) && is_triple(target)) continue;
        if (t == Type::Int && target == Type::Int) continue;
        conv[i] = convert(conv[i], target, loc);
    }
    return call(fn, result, conv.span(), loc);
}

TermId Material::fold(Fn fn, Type result, std::span<const TermId> args, SourceLoc loc) {
    FoldValue in[8];
    if (args.size() > 8) return kNoTerm;
    for (size_t i = 0; i < args.size(); ++i) {
        const Term& t = terms_[args[i]];
        in[i].type = t.type;
        if (t.type == Type::String) return kNoTerm;
        if (!const_value(args[i], in[i].v)) return kNoTerm;
    }
    FoldValue out;
    if (!fold_builtin(fn, result, std::span<const FoldValue>(in, args.size()), out)) return kNoTerm;
    switch (result) {
        case Type::Int: return const_int(static_cast<int>(out.v[0]), loc);
        case Type::Float: return const_float(out.v[0], loc);
        default:
            if (is_triple(result)) return const_triple(result, out.v[0], out.v[1], out.v[2], loc);
            return kNoTerm;
    }
}

// ---- closures ------------------------------------------------------------------

TermId Material::closure(uint32_t closure_id, std::span<const TermId> args, SourceLoc loc) {
    return intern(Op::Closure, Type::Closure, static_cast<int32_t>(closure_id), nullptr, args, loc);
}

TermId Material::make_scale_raw(TermId w, TermId b, SourceLoc loc) {
    TermId k[2] = {w, b};
    return intern(Op::Scale, Type::Closure, 0, nullptr, k, loc);
}

std::pair<TermId, TermId> Material::split_scale(TermId k) const {
    const Term& t = terms_[k];
    if (t.op == Op::Scale) return {kid(k, 0), kid(k, 1)};
    return {kNoTerm, k};
}

std::vector<TermId> Material::summands(TermId c) const {
    const Term& t = terms_[c];
    if (t.op == Op::Sum) {
        auto k = kids(c);
        return {k.begin(), k.end()};
    }
    return {c};
}

TermId Material::scale(TermId weight, TermId c, SourceLoc loc) {
    if (is_null_closure(c)) return c;
    if (terms_[weight].type != Type::Color) weight = convert(weight, Type::Color, loc);
    if (is_const_zero(weight)) return null_;
    if (is_const_one(weight)) return c;
    const Term& t = terms_[c];
    if (t.op == Op::Sum) {
        // Weights are pushed onto the lobes: w * (a + b) = w*a + w*b. The children are
        // copied first: scaling them grows the arena under kids(c).
        SmallVec<TermId, 16> lobes, parts;
        for (TermId k : kids(c)) lobes.push_back(k);
        for (TermId k : lobes) parts.push_back(scale(weight, k, loc));
        return sum(parts.span(), loc);
    }
    if (t.op == Op::Scale) {
        TermId w = apply(Fn::Mul, {weight, kid(c, 0)}, loc);
        return scale(w, kid(c, 1), loc);
    }
    return make_scale_raw(weight, c, loc);
}

TermId Material::sum(std::span<const TermId> cs, SourceLoc loc) {
    // Flatten into (weight, base) pairs; kNoTerm weight means 1.
    SmallVec<Part, 16> parts;
    auto push = [&](TermId k) {
        auto [w, b] = split_scale(k);
        parts.push_back({w, b});
    };
    for (TermId c : cs) {
        const Term& t = terms_[c];
        if (t.op == Op::Sum) {
            for (TermId k : kids(c)) push(k);
        } else {
            push(c);
        }
    }
    if (parts.empty()) return null_;
    auto key = [&](TermId b) {
        const Term& t = terms_[b];
        return t.op == Op::Closure ? SummandKey{0, static_cast<uint32_t>(t.ival), b} : SummandKey{1, 0, b};
    };
    // Stable, so that the weights of equal bases add in argument order. Insertion sort
    // for the usual few summands: std::stable_sort allocates a buffer.
    auto less = [&](const Part& a, const Part& b) { return key(a.b) < key(b.b); };
    if (parts.size() <= 32) {
        for (size_t i = 1; i < parts.size(); ++i) {
            Part p = parts[i];
            size_t j = i;
            for (; j > 0 && less(p, parts[j - 1]); --j) parts[j] = parts[j - 1];
            parts[j] = p;
        }
    } else {
        std::stable_sort(parts.begin(), parts.end(), less);
    }
    // Merge equal bases by adding their weights: 0.5*d + 0.5*d = d.
    SmallVec<TermId, 16> out;
    for (size_t i = 0; i < parts.size();) {
        TermId base = parts[i].b;
        TermId w = parts[i].w;
        size_t j = i + 1;
        if (j < parts.size() && parts[j].b == base) {
            if (w == kNoTerm) w = const_color(1, 1, 1);
            for (; j < parts.size() && parts[j].b == base; ++j) {
                TermId wj = parts[j].w == kNoTerm ? const_color(1, 1, 1) : parts[j].w;
                w = apply(Fn::Add, {w, wj}, loc);
            }
        }
        i = j;
        if (w == kNoTerm) {
            out.push_back(base);
        } else if (!is_const_zero(w)) {
            out.push_back(is_const_one(w) ? base : make_scale_raw(w, base, loc));
        }
    }
    if (out.empty()) return null_;
    if (out.size() == 1) return out[0];
    return intern(Op::Sum, Type::Closure, 0, nullptr, out.span(), loc);
}

TermId Material::add(TermId a, TermId b, SourceLoc loc) {
    TermId k[2] = {a, b};
    return sum(k, loc);
}

TermId Material::layer(TermId top, TermId base, SourceLoc loc) {
    if (is_null_closure(top)) return base;
    if (is_null_closure(base)) return top;
    TermId k[2] = {top, base};
    return intern(Op::Layer, Type::Closure, 0, nullptr, k, loc);
}

TermId Material::mix(TermId a, TermId b, TermId t, SourceLoc loc) {
    Type tt = terms_[t].type == Type::Int ? Type::Float : terms_[t].type;
    t = convert(t, tt, loc);
    TermId one = tt == Type::Float ? const_float(1, loc) : const_triple(tt, 1, 1, 1, loc);
    TermId one_minus_t = apply(Fn::Sub, {one, t}, loc);
    TermId k[2] = {scale(one_minus_t, a, loc), scale(t, b, loc)};
    return sum(k, loc);
}

// ---- strings and declarations ------------------------------------------------

uint32_t Material::intern_string(std::string_view s, uint32_t h) {
    if (string_table_.empty()) string_table_.assign(16, Slot{});
    size_t slot;
    const uint32_t found = probe(string_table_, h, [&](uint32_t id) { return strings_[id] == s; }, slot);
    if (found != kNoTerm) return found;
    const uint32_t id = static_cast<uint32_t>(strings_.size());
    strings_.emplace_back(s);
    string_table_[slot] = {id, h};
    if (strings_.size() * 2 > string_table_.size()) grow_table(string_table_);
    return id;
}

const ClosureDecl& Material::closure_decl(uint32_t id) const {
    if (id < catalog_->size()) return catalog_->get(id);
    return opaque_[id - catalog_->size()];
}

uint32_t Material::add_opaque_closure(ClosureDecl decl) {
    for (const ClosureDecl& d : opaque_)
        if (d.name == decl.name) return d.id;
    decl.id = static_cast<uint32_t>(catalog_->size() + opaque_.size());
    decl.flags |= kOpaque;
    if (decl.section.empty()) decl.section = "shader";
    opaque_.push_back(std::move(decl));
    return opaque_.back().id;
}

int Material::closure_id(std::string_view name) const {
    if (const ClosureDecl* d = catalog_->find(name)) return static_cast<int>(d->id);
    for (const ClosureDecl& d : opaque_)
        if (d.name == name) return static_cast<int>(d.id);
    return -1;
}

}  // namespace cl
