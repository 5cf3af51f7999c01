#include "render/agreement.h"

#include <algorithm>
#include <cmath>
#include <fstream>

#include <nlohmann/json.hpp>

namespace cl::render {

bool load_reference_case(const std::string& dir, const std::string& name, ReferenceCase& c, std::string& error) {
    std::ifstream in(dir + "/cases/" + name + ".json");
    if (!in) {
        error = "cannot read " + dir + "/cases/" + name + ".json";
        return false;
    }
    nlohmann::json j;
    try {
        in >> j;
        c = ReferenceCase{};
        c.name = name;
        c.width = j["film"]["width"].get<int>();
        c.height = j["film"]["height"].get<int>();
        c.spp = j["film"]["spp"].get<int>();
        c.reference_seconds = j["stats"].value("render_seconds", 0.0);
        const auto& stats = j["stats"]["regions"];
        auto rgb = [](const nlohmann::json& a) { return Rgb(a[0].get<float>(), a[1].get<float>(), a[2].get<float>()); };
        for (const auto& r : j["regions"]) {
            ReferenceRegion reg;
            reg.name = r["name"].get<std::string>();
            reg.x0 = r["x0"].get<int>();
            reg.y0 = r["y0"].get<int>();
            reg.x1 = r["x1"].get<int>();
            reg.y1 = r["y1"].get<int>();
            if (!stats.contains(reg.name)) continue;
            reg.ref_mean = rgb(stats[reg.name]["mean_rgb"]);
            reg.ref_se = rgb(stats[reg.name]["stderr_rgb"]);
            c.regions.push_back(reg);
        }
        if (stats.contains("full_image")) {
            ReferenceRegion reg{"full_image", 0, 0, c.width, c.height, rgb(stats["full_image"]["mean_rgb"]),
                                rgb(stats["full_image"]["stderr_rgb"])};
            c.regions.push_back(reg);
        }
    } catch (const std::exception& e) {
        error = name + ".json: " + e.what();
        return false;
    }
    if (!read_image(dir + "/images/" + name + ".exr", c.image, error)) return false;
    if (!read_image(dir + "/images/" + name + "_stderr.exr", c.stderr_image, error)) return false;
    return true;
}

void region_stats(const std::vector<ImageRgb>& passes, int x0, int y0, int x1, int y1, Rgb* mean, Rgb* se) {
    size_t k = passes.size();
    std::vector<Rgb> m(k, Rgb(0.0f));
    double n = double(x1 - x0) * double(y1 - y0);
    for (size_t p = 0; p < k; ++p) {
        double acc[3] = {0, 0, 0};
        for (int y = y0; y < y1; ++y)
            for (int x = x0; x < x1; ++x) {
                Rgb v = passes[p].at(x, y);
                acc[0] += v.x;
                acc[1] += v.y;
                acc[2] += v.z;
            }
        m[p] = Rgb(float(acc[0] / n), float(acc[1] / n), float(acc[2] / n));
    }
    Rgb mu(0.0f);
    for (const Rgb& v : m) mu += v * (1.0f / float(k));
    Rgb var(0.0f);
    for (const Rgb& v : m) var += (v - mu) * (v - mu);
    *mean = mu;
    float denom = k > 1 ? float(k - 1) * float(k) : 1.0f;
    *se = Rgb(std::sqrt(var.x / denom), std::sqrt(var.y / denom), std::sqrt(var.z / denom));
}

CaseAgreement compare_to_reference(const ReferenceCase& c, const std::vector<ImageRgb>& passes, double rel_tol,
                                   double z_tol, const std::vector<std::string>& only) {
    CaseAgreement out;
    for (const ReferenceRegion& r : c.regions) {
        if (!only.empty() && std::find(only.begin(), only.end(), r.name) == only.end()) continue;
        RegionAgreement a;
        a.name = r.name;
        region_stats(passes, r.x0, r.y0, r.x1, r.y1, &a.ours, &a.ours_se);
        a.ref = r.ref_mean;
        a.ref_se = r.ref_se;
        a.pass = true;
        for (int ch = 0; ch < 3; ++ch) {
            double sigma = std::sqrt(double(a.ours_se[ch]) * a.ours_se[ch] + double(a.ref_se[ch]) * a.ref_se[ch]);
            double d = double(a.ours[ch]) - a.ref[ch];
            a.z[ch] = sigma > 0 ? float(d / sigma) : (d == 0 ? 0.0f : 1e9f);
            double tol = std::max(rel_tol * std::fabs(a.ref[ch]), z_tol * sigma);
            if (!(std::fabs(d) <= tol)) a.pass = false;
        }
        out.pass = out.pass && a.pass;
        out.regions.push_back(a);
    }
    // Per-pixel chi2 over the compared regions' pixels (the whole film when all are), so
    // that the pixels a crop render left at 0 are not counted against the reference.
    std::vector<char> in_regions;
    if (!only.empty()) {
        in_regions.assign(size_t(c.width) * size_t(c.height), 0);
        for (const ReferenceRegion& r : c.regions) {
            if (std::find(only.begin(), only.end(), r.name) == only.end()) continue;
            for (int y = std::max(r.y0, 0); y < std::min(r.y1, c.height); ++y)
                for (int x = std::max(r.x0, 0); x < std::min(r.x1, c.width); ++x) in_regions[size_t(y) * c.width + x] = 1;
        }
    }
    size_t k = passes.size();
    double sum = 0;
    size_t count = 0;
    // The reference's own rounding: Mitsuba sums its samples in float32, so a pixel's
    // mean carries about sqrt(spp) * 2^-24 of relative rounding error (1.3e-6 measured
    // on env_direct_view's constant R = 2 texels, against 3.8e-6 for 4096 spp). Without
    // it, a channel that is noiseless in both images (se 0 in the reference, ~0 over our
    // passes) divides that rounding by ~0: at 4096 spp env_direct_view's chi2 read 3.35
    // and env_mirror's 2.67, with it 0.76 and 0.93. Far below a one-pixel shift's error.
    const double round_rel = std::sqrt(double(std::max(c.spp, 1))) * 0x1p-24;
    for (int y = 0; y < c.height; ++y)
        for (int x = 0; x < c.width; ++x) {
            if (!in_regions.empty() && !in_regions[size_t(y) * c.width + x]) continue;
            for (int ch = 0; ch < 3; ++ch) {
                double mu = 0, m2 = 0;
                for (size_t p = 0; p < k; ++p) mu += passes[p].at(x, y)[ch];
                mu /= double(k);
                for (size_t p = 0; p < k; ++p) m2 += (passes[p].at(x, y)[ch] - mu) * (passes[p].at(x, y)[ch] - mu);
                double se2 = k > 1 ? m2 / double(k - 1) / double(k) : 0.0;
                double ref_se = c.stderr_image.at(x, y)[ch];
                const double ref_v = c.image.at(x, y)[ch], round = round_rel * std::fabs(ref_v);
                double s2 = se2 + ref_se * ref_se + round * round;
                if (!(s2 > 0)) continue;
                double d = mu - ref_v;
                sum += d * d / s2;
                ++count;
            }
        }
    out.chi2_pixels = count / 3;
    out.pixel_chi2 = count ? sum / double(count) : 0.0;
    return out;
}

}  // namespace cl::render
