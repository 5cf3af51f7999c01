#include "render/albedo_table.h"

#include <cmath>

#include "render/lobe.h"
#include "render/rng.h"

namespace cl::render {
namespace {

// The lobe a table entry integrates, for a parameter in [0, 1].
LobeModel table_lobe(AlbedoTableId id, float p) {
    switch (id) {
        case AlbedoTableId::GGX:
        case AlbedoTableId::Beckmann: {
            MicrofacetLobe m;
            float alpha = std::max(p * p, 1e-4f);
            m.mf = Microfacet(id == AlbedoTableId::GGX ? MicrofacetKind::GGX : MicrofacetKind::Beckmann, alpha, alpha);
            return m;
        }
        case AlbedoTableId::OrenNayar: return OrenNayarLobe{p < 1.0f ? p / (1.0f - p) : 1e4f, false};
        case AlbedoTableId::MxOrenNayar: return OrenNayarLobe{p, true};
        case AlbedoTableId::Burley: return BurleyLobe{p};
        case AlbedoTableId::Sheen: return SheenLobe{p};
        case AlbedoTableId::Phong: return PhongLobe{std::expm1(p * std::log1p(1e4f))};
        case AlbedoTableId::Ward: {
            float a = std::max(p * p, 1e-3f);
            return WardLobe{a, a};
        }
        case AlbedoTableId::Count: break;
    }
    return DiffuseLobe{};
}

// [table][param][cos_i], written by compute_albedo_table() (see the header).
constexpr float kStoredTables[size_t(AlbedoTableId::Count)][kAlbedoRes * kAlbedoRes] = {
#include "render/albedo_table_data.inc"
};

}  // namespace

std::vector<float> compute_albedo_table(AlbedoTableId id) {
    constexpr int kStrata = 24;  // 576 stratified samples per entry
    std::vector<float> v(kAlbedoRes * kAlbedoRes, 0.0f);
    for (int ip = 0; ip < kAlbedoRes; ++ip) {
        LobeModel lobe = table_lobe(id, float(ip) / (kAlbedoRes - 1));
        for (int ic = 0; ic < kAlbedoRes; ++ic) {
            float c = std::max(float(ic) / (kAlbedoRes - 1), 1e-3f);
            Vec3 wi(safe_sqrt(1.0f - c * c), 0.0f, c);
            Rng rng(uint64_t(id) * 4096 + uint64_t(ip * kAlbedoRes + ic), 7);
            double sum = 0;
            for (int a = 0; a < kStrata; ++a)
                for (int b = 0; b < kStrata; ++b) {
                    Vec3 u((a + rng.next()) / kStrata, (b + rng.next()) / kStrata, rng.next());
                    LobeSample s;
                    bool ok = std::visit([&](const auto& m) { return m.sample(wi, u, s); }, lobe);
                    if (ok && is_finite(s.weight)) sum += average(s.weight);
                }
            v[size_t(ip * kAlbedoRes + ic)] = float(sum / (kStrata * kStrata));
        }
    }
    return v;
}

const float* stored_albedo_table(AlbedoTableId id) { return kStoredTables[size_t(id)]; }

float tabulated_albedo(AlbedoTableId id, float cos_i, float param) {
    const float* t = kStoredTables[size_t(id)];
    float x = clamp01(cos_i) * (kAlbedoRes - 1), y = clamp01(param) * (kAlbedoRes - 1);
    int x0 = std::min(int(x), kAlbedoRes - 2), y0 = std::min(int(y), kAlbedoRes - 2);
    float fx = x - float(x0), fy = y - float(y0);
    auto at = [t](int i, int j) { return t[j * kAlbedoRes + i]; };
    return (1 - fy) * ((1 - fx) * at(x0, y0) + fx * at(x0 + 1, y0)) +
           fy * ((1 - fx) * at(x0, y0 + 1) + fx * at(x0 + 1, y0 + 1));
}

}  // namespace cl::render
