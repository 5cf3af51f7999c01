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

// Shortens text (with "..") until it fits max_width pixels in the caption font, so
// that long material names do not run into the next column of the contact sheet.
std::string fit_caption(std::string text, int max_width, int font_size) {
    auto width = [&](const std::string& t) { return OIIO::ImageBufAlgo::text_size(t, font_size, "DejaVuSans").width(); };
    if (width(text) <= max_width) return text;
    while (text.size() > 1 && width(text + "..") > max_width) text.pop_back();
    return text + "..";
}

}  // namespace

std::vector<LevelSummary> summarise_levels(const std::vector<MaterialTrade>& all) {
    std::vector<std::string> names;
    for (const MaterialTrade& m : all)
        for (const LevelMeasure& l : m.levels)
            if (std::find(names.begin(), names.end(), l.level) == names.end()) names.push_back(l.level);
    std::vector<LevelSummary> out;
    for (const std::string& n : names) {
        std::vector<double> bias, flip, speed, equal_time, bake_ms, tex_kib;
        LevelSummary s;
        for (const MaterialTrade& m : all)
            for (const LevelMeasure& l : m.levels)
                if (l.level == n) {
                    bias.push_back(l.relmse_bias);
                    flip.push_back(l.flip_mean);
                    speed.push_back(l.speedup);
                    equal_time.push_back(l.equal_time_relmse);
                    bake_ms.push_back(l.bake.seconds * 1e3);
                    tex_kib.push_back(double(l.bake.texture_bytes) / 1024.0);
                    s.baked += l.bake.status == "baked";
                }
        s.level = n;
        s.count = bias.size();
        s.median_relmse_bias = quantile(bias, 0.5);
        s.p95_relmse_bias = quantile(bias, 0.95);
        s.median_flip = quantile(flip, 0.5);
        s.p95_flip = quantile(flip, 0.95);
        s.median_speedup = quantile(speed, 0.5);
        s.p95_speedup = quantile(speed, 0.95);
        s.median_equal_time_relmse = quantile(equal_time, 0.5);
        s.median_bake_ms = quantile(bake_ms, 0.5);
        s.median_texture_kib = quantile(tex_kib, 0.5);
        out.push_back(s);
    }
    return out;
}

std::string trade_csv(const std::vector<MaterialTrade>& all) {
    std::string s =
        "material,level,normal_form,simplify_us,lobes,terms,render_s,ns_per_sample,ns_per_lobe_eval,lobe_evals_per_sample,"
        "speedup,relmse,relmse_bias,"
        "bias_significant,flip_mean,equal_time_spp,equal_time_relmse,bake_status,bake_ms,bake_resolution,"
        "bake_textures,texture_bytes\n";
    for (const MaterialTrade& m : all)
        for (const LevelMeasure& l : m.levels)
            s += fmt::format("{},{},{},{:.3f},{},{},{:.4f},{:.1f},{:.2f},{:.3f},{:.3f},{:.6g},{:.6g},{},{:.5f},{},{:.6g},{},{:.3f},{},{},{}\n",
                             csv_field(m.material), l.level, l.normal_form, l.simplify_us, l.lobes, l.terms,
                             l.render_seconds, l.ns_per_sample, l.ns_per_lobe_eval, l.lobe_evals_per_sample, l.speedup,
                             l.relmse, l.relmse_bias,
                             l.bias_significant ? 1 : 0, l.flip_mean, l.equal_time_spp, l.equal_time_relmse,
                             csv_field(l.bake.status), l.bake.seconds * 1e3, l.bake.resolution, l.bake.textures,
                             l.bake.texture_bytes);
    return s;
}

std::string trade_summary_markdown(const std::vector<MaterialTrade>& all, const TradeOptions& opt) {
    size_t failed = 0;
    for (const MaterialTrade& m : all) failed += !m.ok;
    std::string s = fmt::format("{} materials ({} failed), scene {}, {} spp, reference {} spp\n\n", all.size(),
                                failed, opt.scene_path, opt.spp, opt.spp * opt.reference_factor);
    s += "| level | n | relMSE bias median | relMSE bias p95 | FLIP median | FLIP p95 | speed-up median | "
         "speed-up p95 | equal-time relMSE median | baked | bake ms median | texture KiB median |\n";
    s += "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |\n";
    for (const LevelSummary& l : summarise_levels(all))
        s += fmt::format("| {} | {} | {:.3g} | {:.3g} | {:.3f} | {:.3f} | {:.2f} | {:.2f} | {:.3g} | {} | {:.2f} | {:.0f} |\n",
                         l.level, l.count, l.median_relmse_bias, l.p95_relmse_bias, l.median_flip, l.p95_flip,
                         l.median_speedup, l.p95_speedup, l.median_equal_time_relmse, l.baked, l.median_bake_ms,
                         l.median_texture_kib);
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
        mj["screen_pixels"] = m.screen_pixels;
        nlohmann::ordered_json lv = nlohmann::ordered_json::array();
        for (const LevelMeasure& l : m.levels)
            lv.push_back({{"level", l.level}, {"normal_form", l.normal_form}, {"simplify_us", l.simplify_us},
                          {"lobes", l.lobes}, {"terms", l.terms}, {"render_s", l.render_seconds},
                          {"ns_per_sample", l.ns_per_sample}, {"ns_per_lobe_eval", l.ns_per_lobe_eval},
                          {"lobe_evals_per_sample", l.lobe_evals_per_sample}, {"speedup", l.speedup}, {"relmse", l.relmse},
                          {"relmse_bias", l.relmse_bias}, {"bias_significant", l.bias_significant},
                          {"flip_mean", l.flip_mean}, {"equal_time_spp", l.equal_time_spp},
                          {"equal_time_relmse", l.equal_time_relmse},
                          {"bake", {{"status", l.bake.status}, {"ms", l.bake.seconds * 1e3},
                                    {"resolution", l.bake.resolution}, {"textures", l.bake.textures},
                                    {"texture_bytes", l.bake.texture_bytes}}}});
        mj["levels"] = lv;
        mats.push_back(mj);
    }
    j["materials"] = mats;
    nlohmann::ordered_json sum = nlohmann::ordered_json::array();
    for (const LevelSummary& s : summarise_levels(all))
        sum.push_back({{"level", s.level}, {"count", s.count}, {"median_relmse_bias", s.median_relmse_bias},
                       {"p95_relmse_bias", s.p95_relmse_bias}, {"median_flip", s.median_flip},
                       {"p95_flip", s.p95_flip}, {"median_speedup", s.median_speedup}, {"p95_speedup", s.p95_speedup},
                       {"median_equal_time_relmse", s.median_equal_time_relmse}, {"baked", s.baked},
                       {"median_bake_ms", s.median_bake_ms}, {"median_texture_kib", s.median_texture_kib}});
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
    // Round tick steps (0.05, 0.1 or 0.2) with the axis ending on one.
    const double ystep = ymax <= 0.25 ? 0.05 : ymax <= 0.5 ? 0.1 : 0.2;
    ymax = std::ceil(ymax / ystep - 1e-9) * ystep;
    const int yticks = static_cast<int>(std::lround(ymax / ystep));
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
        for (double f : {1.0, 2.0, 5.0}) {
            double v = f * std::pow(10, e);
            if (std::log10(v) > lx1 + 1e-9 || (f != 1.0 && lx1 - lx0 > 2)) continue;
            s += fmt::format("<line x1=\"{0:.1f}\" y1=\"{1}\" x2=\"{0:.1f}\" y2=\"{2}\" stroke=\"black\"/>\n", X(v), H - B,
                             H - B + 4);
            s += fmt::format("<text x=\"{:.1f}\" y=\"{}\" text-anchor=\"middle\">{:g}</text>\n", X(v), H - B + 16, v);
        }
    for (int i = 0; i <= yticks; ++i)
        s += fmt::format("<text x=\"{}\" y=\"{:.1f}\" text-anchor=\"end\">{:.2f}</text>\n", L - 6, Y(ystep * i) + 4,
                         ystep * i);
    s += fmt::format("<text x=\"{}\" y=\"{}\" text-anchor=\"middle\">shading cost (ns per sample, log)</text>\n",
                     (L + W - R) / 2, H - 20);
    s += fmt::format("<text x=\"16\" y=\"{}\" transform=\"rotate(-90 16 {})\" text-anchor=\"middle\">HDR-FLIP mean "
                     "error vs original</text>\n",
                     (T + H - B) / 2, (T + H - B) / 2);
    // Colour tells materials apart; the marker tells the level (legend at the top right).
    static const char* colours[] = {"#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2", "#7f7f7f"};
    auto marker = [](size_t level, double x, double y, const char* fill, const std::string& title) {
        std::string t = fmt::format("<title>{}</title>", title);
        switch (level) {
            case 0: return fmt::format("<circle cx=\"{:.1f}\" cy=\"{:.1f}\" r=\"4\" fill=\"{}\">{}</circle>\n", x, y, fill, t);
            case 1: return fmt::format("<rect x=\"{:.1f}\" y=\"{:.1f}\" width=\"7\" height=\"7\" fill=\"{}\">{}</rect>\n", x - 3.5,
                                       y - 3.5, fill, t);
            case 2: return fmt::format("<polygon points=\"{:.1f},{:.1f} {:.1f},{:.1f} {:.1f},{:.1f}\" fill=\"{}\">{}</polygon>\n", x,
                                       y - 4.5, x - 4, y + 3.5, x + 4, y + 3.5, fill, t);
            default: return fmt::format("<polygon points=\"{:.1f},{:.1f} {:.1f},{:.1f} {:.1f},{:.1f} {:.1f},{:.1f}\" fill=\"none\" "
                                        "stroke=\"{}\" stroke-width=\"1.5\">{}</polygon>\n",
                                        x, y - 4.5, x + 4.5, y, x, y + 4.5, x - 4.5, y, fill, t);
        }
    };
    size_t k = 0;
    std::vector<std::string> level_names;
    for (const MaterialTrade& m : all) {
        if (!m.ok) continue;
        const char* c = colours[k++ % 8];
        std::string pts;
        for (const LevelMeasure& l : m.levels) pts += fmt::format("{:.1f},{:.1f} ", X(l.ns_per_sample), Y(l.flip_mean));
        s += fmt::format("<polyline points=\"{}\" fill=\"none\" stroke=\"{}\" stroke-width=\"1\" stroke-opacity=\"0.6\"/>\n",
                         pts, c);
        for (size_t i = 0; i < m.levels.size(); ++i) {
            const LevelMeasure& l = m.levels[i];
            if (level_names.size() <= i) level_names.push_back(l.level);
            s += marker(i, X(l.ns_per_sample), Y(l.flip_mean), c,
                        fmt::format("{} {}: FLIP {:.3f}, {:.0f} ns/sample", std::filesystem::path(m.material).stem().string(),
                                    l.level, l.flip_mean, l.ns_per_sample));
        }
    }
    for (size_t i = 0; i < level_names.size(); ++i) {
        double lx = W - R - 150, ly = T + 14 + 16 * double(i);
        s += marker(i, lx, ly - 4, "#333333", level_names[i]);
        s += fmt::format("<text x=\"{:.1f}\" y=\"{:.1f}\">{}</text>\n", lx + 10, ly, level_names[i]);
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
    // Small films are shown enlarged (to at least 128 pixels) so that the tiles can
    // be compared by eye next to their captions.
    const int rw = w, rh = h, scale = std::max(1, (128 + w - 1) / w);
    w *= scale, h *= scale;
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
            if (im.width != rw || im.height != rh) continue;  // another film size: no tile
            ImageBuf tile = i == 0 ? (scale == 1 ? src : ImageBufAlgo::resize(src, "box", 0, ROI(0, w, 0, h, 0, 1, 0, 3)))
                                   : ImageBufAlgo::resize(src, "", 0, ROI(0, small_w, 0, small_h, 0, 1, 0, 3));
            int th = i == 0 ? h : small_h;
            ImageBufAlgo::paste(sheet, x, y, 0, 0, tile);
            const LevelMeasure& l = m.levels[i];
            std::string line1 = i == 0 ? std::filesystem::path(m.material).stem().string() : l.level;
            std::string line2 = i == 0 ? fmt::format("{} lobes", l.lobes)
                                       : fmt::format("FLIP {:.3f} x{:.1f}", l.flip_mean, l.speedup);
            int room = (i == 0 ? first_w : col_w) + pad - 2;
            ImageBufAlgo::render_text(sheet, x, y + th + 13, fit_caption(line1, room, 12), 12, "DejaVuSans", white);
            ImageBufAlgo::render_text(sheet, x, y + th + 27, fit_caption(line2, room, 12), 12, "DejaVuSans", white);
            x += (i == 0 ? first_w : col_w) + pad;
        }
        y += row_h;
    }
    render::ImageRgb out(sheet.spec().width, sheet.spec().height);
    sheet.get_pixels(ROI(0, out.width, 0, out.height, 0, 1, 0, 3), TypeDesc::FLOAT, out.data.data());
    return render::write_png_preview(png_path, out);
}

}  // namespace cl::trade
