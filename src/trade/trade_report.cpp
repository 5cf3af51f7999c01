#include "trade/trade_report.h"

#include <fmt/format.h>

#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "render/image.h"

namespace cl::trade {

namespace {

double quantile(std::vector<double> v, double q) {
    if (v.empty()) return 0;
    std::sort(v.begin(), v.end());
    double pos = q * (v.size() - 1);
    size_t i = static_cast<size_t>(pos);
    double f = pos - i;
    return i + 1 < v.size() ? v[i] * (1 - f) + v[i + 1] * f : v[i];
}

std::string csv_field(const std::string& s) {
    if (s.find_first_of(",\"\n") == std::string::npos) return s;
    std::string q = "\"";
    for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
    return q + "\"";
}

}  // namespace

std::vector<LevelSummary> summarise_levels(const std::vector<MaterialTrade>& all) {
    std::vector<std::string> names;
    for (const MaterialTrade& m : all)
        for (const LevelMeasure& l : m.levels)
            if (std::find(names.begin(), names.end(), l.level) == names.end()) names.push_back(l.level);
    std::vector<LevelSummary> out;
    for (const std::string& n : names) {
        std::vector<double> bias, flip, speed;
        for (const MaterialTrade& m : all)
            for (const LevelMeasure& l : m.levels)
                if (l.level == n) {
                    bias.push_back(l.relmse_bias);
                    flip.push_back(l.flip_mean);
                    speed.push_back(l.speedup);
                }
        LevelSummary s;
        s.level = n;
        s.count = bias.size();
        s.median_relmse_bias = quantile(bias, 0.5);
        s.p95_relmse_bias = quantile(bias, 0.95);
        s.median_flip = quantile(flip, 0.5);
        s.p95_flip = quantile(flip, 0.95);
        s.median_speedup = quantile(speed, 0.5);
        s.p95_speedup = quantile(speed, 0.95);
        out.push_back(s);
    }
    return out;
}

std::string trade_csv(const std::vector<MaterialTrade>& all) {
    std::string s =
        "material,level,normal_form,simplify_us,lobes,terms,render_s,ns_per_sample,speedup,relmse,relmse_bias,"
        "bias_significant,flip_mean,equal_time_spp,equal_time_relmse\n";
    for (const MaterialTrade& m : all)
        for (const LevelMeasure& l : m.levels)
            s += fmt::format("{},{},{},{:.3f},{},{},{:.4f},{:.1f},{:.3f},{:.6g},{:.6g},{},{:.5f},{},{:.6g}\n",
                             csv_field(m.material), l.level, l.normal_form, l.simplify_us, l.lobes, l.terms,
                             l.render_seconds, l.ns_per_sample, l.speedup, l.relmse, l.relmse_bias,
                             l.bias_significant ? 1 : 0, l.flip_mean, l.equal_time_spp, l.equal_time_relmse);
    return s;
}

std::string trade_json(const std::vector<MaterialTrade>& all, const TradeOptions& opt) {
    nlohmann::ordered_json j;
    j["scene"] = opt.scene_path;
    j["spp"] = opt.spp;
    j["reference_spp"] = opt.spp * opt.reference_factor;
    nlohmann::ordered_json mats = nlohmann::ordered_json::array();
    for (const MaterialTrade& m : all) {
        nlohmann::ordered_json mj;
        mj["material"] = m.material;
        mj["ok"] = m.ok;
        if (!m.ok) mj["error"] = m.error;
        nlohmann::ordered_json lv = nlohmann::ordered_json::array();
        for (const LevelMeasure& l : m.levels)
            lv.push_back({{"level", l.level}, {"normal_form", l.normal_form}, {"simplify_us", l.simplify_us},
                          {"lobes", l.lobes}, {"terms", l.terms}, {"render_s", l.render_seconds},
                          {"ns_per_sample", l.ns_per_sample}, {"speedup", l.speedup}, {"relmse", l.relmse},
                          {"relmse_bias", l.relmse_bias}, {"bias_significant", l.bias_significant},
                          {"flip_mean", l.flip_mean}, {"equal_time_spp", l.equal_time_spp},
                          {"equal_time_relmse", l.equal_time_relmse}});
        mj["levels"] = lv;
        mats.push_back(mj);
    }
    j["materials"] = mats;
    nlohmann::ordered_json sum = nlohmann::ordered_json::array();
    for (const LevelSummary& s : summarise_levels(all))
        sum.push_back({{"level", s.level}, {"count", s.count}, {"median_relmse_bias", s.median_relmse_bias},
                       {"p95_relmse_bias", s.p95_relmse_bias}, {"median_flip", s.median_flip},
                       {"p95_flip", s.p95_flip}, {"median_speedup", s.median_speedup}, {"p95_speedup", s.p95_speedup}});
    j["summary"] = sum;
    return j.dump(1) + "\n";
}

std::string trade_svg(const std::vector<MaterialTrade>& all) {
    // x: shading cost (ns per sample, log), y: HDR-FLIP against the original (linear).
    const double W = 720, H = 480, L = 70, R = 20, T = 30, B = 60;
    double xmin = 1e30, xmax = 0, ymax = 0.05;
    for (const MaterialTrade& m : all)
        for (const LevelMeasure& l : m.levels)
            if (l.ns_per_sample > 0) {
                xmin = std::min(xmin, l.ns_per_sample);
                xmax = std::max(xmax, l.ns_per_sample);
                ymax = std::max(ymax, l.flip_mean);
            }
    if (xmax <= 0) xmin = 1, xmax = 10;
    double lx0 = std::floor(std::log10(xmin)), lx1 = std::ceil(std::log10(xmax));
    if (lx1 <= lx0) lx1 = lx0 + 1;
    ymax = std::ceil(ymax * 20) / 20;
    auto X = [&](double v) { return L + (std::log10(std::max(v, 1e-9)) - lx0) / (lx1 - lx0) * (W - L - R); };
    auto Y = [&](double v) { return H - B - v / ymax * (H - T - B); };
    std::string s = fmt::format(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{}\" height=\"{}\" font-family=\"sans-serif\" font-size=\"12\">\n"
        "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n"
        "<text x=\"{}\" y=\"18\" font-size=\"14\">closure-lod trade curve: error against shading cost</text>\n",
        W, H, L);
    s += fmt::format("<line x1=\"{0}\" y1=\"{1}\" x2=\"{2}\" y2=\"{1}\" stroke=\"black\"/>\n", L, H - B, W - R);
    s += fmt::format("<line x1=\"{0}\" y1=\"{1}\" x2=\"{0}\" y2=\"{2}\" stroke=\"black\"/>\n", L, H - B, T);
    for (double e = lx0; e <= lx1; e += 1)
        s += fmt::format("<text x=\"{}\" y=\"{}\" text-anchor=\"middle\">{:g}</text>\n", X(std::pow(10, e)), H - B + 16,
                         std::pow(10, e));
    for (int i = 0; i <= 5; ++i)
        s += fmt::format("<text x=\"{}\" y=\"{}\" text-anchor=\"end\">{:.2f}</text>\n", L - 6, Y(ymax * i / 5) + 4,
                         ymax * i / 5);
    s += fmt::format("<text x=\"{}\" y=\"{}\" text-anchor=\"middle\">shading cost (ns per sample, log)</text>\n",
                     (L + W - R) / 2, H - 20);
    s += fmt::format("<text x=\"16\" y=\"{}\" transform=\"rotate(-90 16 {})\" text-anchor=\"middle\">HDR-FLIP mean "
                     "error vs original</text>\n",
                     (T + H - B) / 2, (T + H - B) / 2);
    static const char* colours[] = {"#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2", "#7f7f7f"};
    size_t k = 0;
    for (const MaterialTrade& m : all) {
        if (!m.ok) continue;
        const char* c = colours[k++ % 8];
        std::string pts;
        for (const LevelMeasure& l : m.levels) pts += fmt::format("{:.1f},{:.1f} ", X(l.ns_per_sample), Y(l.flip_mean));
        s += fmt::format("<polyline points=\"{}\" fill=\"none\" stroke=\"{}\" stroke-width=\"1.5\"/>\n", pts, c);
        for (const LevelMeasure& l : m.levels)
            s += fmt::format("<circle cx=\"{:.1f}\" cy=\"{:.1f}\" r=\"3.5\" fill=\"{}\"><title>{} {}</title></circle>\n",
                             X(l.ns_per_sample), Y(l.flip_mean), c, std::filesystem::path(m.material).stem().string(),
                             l.level);
    }
    s += "</svg>\n";
    return s;
}

std::string write_contact_sheet(const std::string& png_path, const std::vector<MaterialTrade>& all) {
    using namespace OIIO;
    int w = 0, h = 0;
    size_t rows = 0, levels = 0;
    for (const MaterialTrade& m : all)
        if (m.ok && !m.images.empty()) {
            w = m.images[0].width;
            h = m.images[0].height;
            ++rows;
            levels = std::max(levels, m.images.size());
        }
    if (rows == 0) return "contact sheet: no material rendered";
    // Original at full size, each level at half size beside it, captions under each.
    const int pad = 8, caption = 34, small_w = w / 2, small_h = h / 2;
    const int col_w = std::max(small_w, 130), first_w = std::max(w, 130);
    const int sheet_w = pad + first_w + pad + int(levels - 1) * (col_w + pad);
    const int row_h = h + caption + pad;
    ImageBuf sheet(ImageSpec(sheet_w, int(rows) * row_h + pad, 3, TypeDesc::FLOAT));
    ImageBufAlgo::fill(sheet, {0.02f, 0.02f, 0.02f});
    int y = pad;
    const float white[3] = {1, 1, 1};
    for (const MaterialTrade& m : all) {
        if (!m.ok || m.images.empty()) continue;
        int x = pad;
        for (size_t i = 0; i < m.images.size(); ++i) {
            const metrics::RgbImage& im = m.images[i];
            ImageBuf src(ImageSpec(im.width, im.height, 3, TypeDesc::FLOAT), const_cast<float*>(im.rgb.data()));
            ImageBuf tile = i == 0 ? src : ImageBufAlgo::resize(src, "", 0, ROI(0, small_w, 0, small_h, 0, 1, 0, 3));
            int th = i == 0 ? h : small_h;
            ImageBufAlgo::paste(sheet, x, y, 0, 0, tile);
            const LevelMeasure& l = m.levels[i];
            std::string line1 = i == 0 ? std::filesystem::path(m.material).stem().string() : l.level;
            std::string line2 = i == 0 ? fmt::format("{} lobes", l.lobes)
                                       : fmt::format("FLIP {:.3f} x{:.1f}", l.flip_mean, l.speedup);
            ImageBufAlgo::render_text(sheet, x, y + th + 13, line1, 12, "DejaVuSans", white);
            ImageBufAlgo::render_text(sheet, x, y + th + 27, line2, 12, "DejaVuSans", white);
            x += (i == 0 ? first_w : col_w) + pad;
        }
        y += row_h;
    }
    render::ImageRgb out(sheet.spec().width, sheet.spec().height);
    sheet.get_pixels(ROI(0, out.width, 0, out.height, 0, 1, 0, 3), TypeDesc::FLOAT, out.data.data());
    return render::write_png_preview(png_path, out);
}

}  // namespace cl::trade
