#include "bake/baker.h"

#include <fmt/format.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <array>
#include <cfloat>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <numeric>
#include <optional>
#include <set>

#include "bake/exr_writer.h"
#include "bake/half_rows.h"
#include "bake/uv_mesh.h"
#include "core/progress.h"
#include "eval/color.h"
#include "eval/huge_pages.h"
#include "eval/partial_eval.h"

namespace cl::bake {

namespace fs = std::filesystem;

bool compression_from_name(const std::string& s, Compression& c) {
    if (s == "zip") c = Compression::Zip;
    else if (s == "piz") c = Compression::Piz;
    else if (s == "none") c = Compression::None;
    else return false;
    return true;
}

bool format_from_name(const std::string& s, PixelFormat& f) {
    if (s == "auto") f = PixelFormat::Auto;
    else if (s == "half") f = PixelFormat::Half;
    else if (s == "float") f = PixelFormat::Float;
    else return false;
    return true;
}

int choose_resolution(const BakeOptions& opt, double world_area, double uv_area, std::string* reason) {
    auto pow2_at_least = [](double x) {
        int r = 1;
        while (r < x && r < (1 << 30)) r *= 2;
        return r;
    };
    int res = 0;
    std::string why;
    if (opt.resolution > 0) {
        res = opt.resolution;
        why = fmt::format("--res {}", res);
    } else if (opt.texel_density > 0) {
        if (world_area <= 0 || uv_area <= 0)
            throw BakeError("error: --texel-density needs a mesh with UVs (--mesh) to relate texels to world units");
        double need = opt.texel_density * std::sqrt(world_area / uv_area);
        res = pow2_at_least(need);
        why = fmt::format("texel density {:g}/unit needs {:.0f} texels across", opt.texel_density, need);
    } else if (opt.screen_size > 0) {
        // The object spans screen_size pixels; its charts cover uv_area of the UV square.
        double frac = uv_area > 0 ? std::min(uv_area, 1.0) : 1.0;
        double need = opt.screen_size / std::sqrt(frac);
        res = pow2_at_least(need);
        why = fmt::format("screen size {} px needs {:.0f} texels across", opt.screen_size, need);
    } else {
        res = opt.default_resolution;
        why = "default";
    }
    if (res < 1) throw BakeError(fmt::format("error: bake resolution must be at least 1 (got {})", res));
    if (res > opt.max_resolution)
        throw BakeError(fmt::format("error: bake resolution {} ({}) exceeds the cap of {} (raise it with --max-res)", res,
                                    why, opt.max_resolution));
    if (reason) *reason = why;
    return res;
}

namespace {

// ---- helpers ---------------------------------------------------------------------
std::string where(const Material& m, const eval::CompileOptions& co, SourceLoc loc) {
    std::string file;
    if (loc.valid() && co.sources && loc.file <= co.sources->file_count()) file = co.sources->name(loc.file);
    if (file.empty()) file = m.source_path.empty() ? "<material>" : m.source_path;
    return loc.valid() ? fmt::format("{}:{}:{}", file, loc.line, loc.col) : file;
}

// A compact functional spelling of a term for the metadata (depth-limited).
void print_term(const Material& m, TermId id, std::string& s, int depth) {
    if (s.size() > 4000) return;
    const Term& t = m.term(id);
    switch (t.op) {
        case Op::Const:
            if (t.type == Type::String) s += "\"" + m.const_str(id) + "\"";
            else if (t.type == Type::Int) s += std::to_string(t.ival);
            else if (is_triple(t.type)) s += fmt::format("{}({:g}, {:g}, {:g})", type_name(t.type), t.f[0], t.f[1], t.f[2]);
            else s += fmt::format("{:g}", t.f[0]);
            return;
        case Op::Global: s += std::string(global_name(t.global())); return;
        case Op::Param: s += m.params.at(size_t(t.ival)).name; return;
        case Op::Call: {
            if (depth > 48) {
                s += "...";
                return;
            }
            s += std::string(builtin_info(t.fn()).name) + "(";
            auto k = m.kids(id);
            for (size_t i = 0; i < k.size(); ++i) {
                if (i) s += ", ";
                print_term(m, k[i], s, depth + 1);
            }
            s += ")";
            return;
        }
        default: s += "<closure>"; return;
    }
}

bool safe_name(const std::string& n) {
    if (n.empty()) return false;
    for (char c : n)
        if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '.')) return false;
    return n.find("..") == std::string::npos;
}

// Deterministic per-sample jitter in [0, 1): seeded by tile, texel and sample only.
inline uint32_t mix32(uint32_t x) {
    x ^= x >> 16, x *= 0x7feb352dU, x ^= x >> 15, x *= 0x846ca68bU, x ^= x >> 16;
    return x;
}
inline float jitter(uint32_t tile, uint32_t texel, uint32_t sample, uint32_t axis) {
    uint32_t h = mix32(mix32(mix32(tile * 0x9e3779b9U ^ texel) ^ sample * 0x85ebca6bU) ^ axis);
    return float(h >> 8) * (1.0f / 16777216.0f);
}

struct Job {
    size_t target;       // index into targets
    TermId term;         // after partial evaluation
    int channels;
    eval::Variation var;
};

// Per-thread buffers for one row of lanes.
struct RowScratch {
    eval::Evaluator ev;
    std::vector<float> u, v, P[3], N[3], I[3], dPdu[3], dPdv[3];
    std::vector<int> texel;  // lane -> x
    std::vector<std::vector<float>> out;  // root*3 + c -> lanes
    std::vector<std::array<float*, 3>> outp;  // the evaluator's view of `out`
    std::vector<float> avg[3];            // one texel value per covered texel (spp > 1)
};

// What one row of one job held: the half/float statistics and, per channel, the
// range and sum of its texels (for the constant test). Kept per row and merged in
// row order, so that the sums, and so the folded value, do not depend on threads.
struct RowSummary {
    ValueStats stats;
    float lo[3] = {0, 0, 0}, hi[3] = {0, 0, 0};
    double sum[3] = {0, 0, 0};
    size_t n = 0;
};

// The per-channel range and sum of n values of nc channels. The range runs over
// eight independent lanes, so that it vectorises (min and max do not depend on the
// order for values that are never NaN, as the evaluator's are not); the sums stay
// sequential in double, one chain per channel in the same loop, so that they are
// the same bits as a plain loop and the folded mean does not change.
void range_sum(const float* const* x, int nc, size_t n, float* lo, float* hi, double* sum) {
    constexpr size_t kLanes = 8;
    for (int c = 0; c < nc; ++c) {
        const float* __restrict v = x[c];
        float l[kLanes], h[kLanes];
        for (size_t j = 0; j < kLanes; ++j) l[j] = h[j] = v[0];
        size_t i = 0;
        for (; i + kLanes <= n; i += kLanes)
            for (size_t j = 0; j < kLanes; ++j) {
                const float e = v[i + j];
                l[j] = e < l[j] ? e : l[j];
                h[j] = h[j] < e ? e : h[j];
            }
        for (; i < n; ++i) l[0] = std::min(l[0], v[i]), h[0] = std::max(h[0], v[i]);
        lo[c] = *std::min_element(l, l + kLanes), hi[c] = *std::max_element(h, h + kLanes);
    }
    double s[3] = {0, 0, 0};
    if (nc == 3) {
        for (size_t i = 0; i < n; ++i) s[0] += double(x[0][i]), s[1] += double(x[1][i]), s[2] += double(x[2][i]);
    } else {
        for (int c = 0; c < nc; ++c)
            for (size_t i = 0; i < n; ++i) s[c] += double(x[c][i]);
    }
    for (int c = 0; c < nc; ++c) sum[c] = s[c];
}

}  // namespace

std::string BakeSummary::report() const {
    std::string s = fmt::format("bake: {} texture(s) at {}x{} ({}), {} texels, {:.2f} s\n", textures.size(), resolution,
                                resolution, resolution_reason, texels, seconds);
    for (const BakedTexture& t : textures) {
        s += fmt::format("  {:<14} {} [{} ch, {}, {}]", t.name, t.path, t.channels, t.variation, t.format_reason);
        if (t.nonfinite) s += fmt::format(", {} NaN/Inf samples replaced (NaN -> 0, Inf -> largest finite)", t.nonfinite);
        if (t.clamped) s += fmt::format(", {} values clamped to +-65504", t.clamped);
        s += "\n";
    }
    for (const FoldedConstant& c : constants)
        s += fmt::format("  {:<14} folded to the constant ({:g}, {:g}, {:g}){}\n", c.name, c.value[0], c.value[1], c.value[2],
                         c.baked ? fmt::format(": its baked texels agree within {:g}, no texture written",
                                               eval::kConstantTextureEpsilon)
                                 : "");
    for (const std::string& k : kept) s += fmt::format("  {:<14} kept: uniform (depends on shader parameters)\n", k);
    for (const std::string& f : folded_textures) s += fmt::format("  constant input texture folded: {}\n", f);
    return s;
}

BakeResult bake(Material& m, const std::vector<BakeTarget>& targets, const BakeOptions& opt) {
    const auto t0 = std::chrono::steady_clock::now();
    if (opt.spp < 1) throw BakeError(fmt::format("error: --spp must be at least 1 (got {})", opt.spp));
    if (opt.padding < 0) throw BakeError("error: padding must not be negative");
    if (!safe_name(opt.material_name))
        throw BakeError(fmt::format("error: material name '{}' is not usable in a file name", opt.material_name));
    std::set<std::string> names;
    for (const BakeTarget& t : targets) {
        if (!safe_name(t.name)) throw BakeError(fmt::format("error: bake target name '{}' is not usable in a file name", t.name));
        if (!names.insert(t.name).second) throw BakeError(fmt::format("error: two bake targets are named '{}'", t.name));
        if (t.term >= m.size()) throw BakeError("error: bake target term out of range");
        const Term& tt = m.term(t.term);
        if (!is_numeric(tt.type))
            throw BakeError(fmt::format("{}: error: bake target '{}' is a {} value, not a number or colour",
                                        where(m, opt.compile, tt.loc), t.name, type_name(tt.type)));
    }

    BakeResult result;
    BakeSummary& sum = result.summary;

    // Partial evaluation: constant input textures fold, then everything above them.
    std::vector<TermId> roots;
    for (const BakeTarget& t : targets) roots.push_back(t.term);
    eval::FoldReport fold;
    std::vector<TermId> folded = eval::fold_constant_textures(m, roots, opt.compile, &fold);
    for (const auto& f : fold.textures) sum.folded_textures.push_back(f.file);
    const std::vector<eval::Variation> var = eval::classify(m);

    std::optional<UvMesh> mesh;
    if (!opt.mesh_path.empty()) mesh = load_obj(opt.mesh_path);
    try {
        sum.resolution = choose_resolution(opt, mesh ? mesh->world_area : 0, mesh ? mesh->uv_area : 0, &sum.resolution_reason);
    } catch (const BakeError& e) {
        // Located at the first argument that would be baked (the one the resolution
        // is for), so that the message reads "file:line:col: error: ...".
        size_t first = 0;
        while (first < targets.size() && var[folded[first]] <= eval::Variation::Uniform) ++first;
        if (first == targets.size()) throw;
        throw BakeError(fmt::format("{}: {} (for bake target '{}')", where(m, opt.compile, m.term(targets[first].term).loc),
                                    e.what(), targets[first].name));
    }
    const int res = sum.resolution;
    const std::vector<int> tiles = mesh ? mesh->udims : std::vector<int>{1001};

    std::vector<Job> jobs;
    for (size_t i = 0; i < targets.size(); ++i) {
        TermId t = folded[i];
        const Term& tt = m.term(t);
        const int nch = is_triple(tt.type) ? 3 : 1;
        switch (var[t]) {
            case eval::Variation::Constant: {
                FoldedConstant c;
                c.name = targets[i].name, c.source = targets[i].term, c.constant = t;
                m.const_value(t, c.value);
                sum.constants.push_back(c);
                result.substitutions.emplace_back(targets[i].term, t);
                break;
            }
            case eval::Variation::Uniform: sum.kept.push_back(targets[i].name); break;
            case eval::Variation::Position:
                if (!mesh && !opt.planar)
                    throw BakeError(fmt::format(
                        "{}: error: bake target '{}' depends on the position, normal or view (P, N, I); give a mesh "
                        "(--mesh M.obj) to bake it, or --planar for the planar approximation P = (u, v, 0)",
                        where(m, opt.compile, m.term(targets[i].term).loc), targets[i].name));
                jobs.push_back({i, t, nch, var[t]});
                break;
            case eval::Variation::UV: jobs.push_back({i, t, nch, var[t]}); break;
        }
    }
    if (jobs.empty()) {
        sum.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        return result;
    }

    std::vector<TermId> bake_roots;
    for (const Job& j : jobs) bake_roots.push_back(j.term);
    eval::Program prog = [&] {
        try {
            return eval::Program::compile(m, bake_roots, opt.compile);
        } catch (const std::runtime_error& e) {
            throw BakeError(e.what());
        }
    }();

    std::error_code ec;
    fs::create_directories(opt.out_dir, ec);
    if (ec) throw BakeError(fmt::format("{}: error: cannot create the output folder: {}", opt.out_dir, ec.message()), true);

    const int k = std::max(1, int(std::lround(std::sqrt(double(opt.spp)))));
    const int spt = k * k;  // samples per texel
    const bool need_geometry = mesh.has_value() || opt.planar;
    std::vector<size_t> nonfinite(jobs.size(), 0);
    std::vector<std::vector<BakedImage>> images(jobs.size());  // [job][tile]
    std::optional<tbb::task_arena> arena;
    if (opt.threads > 0) arena.emplace(opt.threads);
    else arena.emplace();
    tbb::enumerable_thread_specific<RowScratch> scratch;
    Progress progress("bake", tiles.size() * size_t(res));

    // Without a mesh (no dilation) and unless float is forced, rows are converted to
    // half as they are evaluated, with the statistics the format decision needs; a
    // texture whose values turn out to need float is evaluated again into floats.
    std::vector<std::vector<RowSummary>> rowsum(jobs.size(), std::vector<RowSummary>(size_t(res)));
    std::vector<std::array<double, 3>> job_sum(jobs.size());
    std::vector<std::array<float, 3>> job_lo(jobs.size()), job_hi(jobs.size());
    std::vector<size_t> job_texels(jobs.size(), 0);

    for (size_t ti = 0; ti < tiles.size(); ++ti) {
        const int udim = tiles[ti];
        const float ou = float(udim_u(udim)), ov = float(udim_v(udim));
        std::optional<Coverage> cov;
        if (mesh) cov = rasterize(*mesh, udim, res, res);
        const bool half_rows = !cov && opt.format != PixelFormat::Float;
        for (size_t j = 0; j < jobs.size(); ++j) {
            BakedImage img;
            img.width = img.height = res, img.channels = jobs[j].channels;
            const size_t n = size_t(res) * res * size_t(img.channels);
            if (half_rows) {
                img.half.reset(new uint16_t[n]);  // every texel is written below
                eval::advise_huge_pages(img.half.get(), n * sizeof(uint16_t));
            }
            else img.px.assign(n, 0.0f);
            images[j].push_back(std::move(img));
        }
        // Without a mesh and with one sample per texel the lanes of a row are its texel
        // centres, and their u is the same for every row: computed once per tile.
        const bool plain_rows = spt == 1 && !cov && !need_geometry;
        std::vector<float> row_u(plain_rows ? size_t(res) : 0);
        for (size_t x = 0; x < row_u.size(); ++x) row_u[x] = ou + eval::texel_center(int(x), res);
        // Evaluates the rows of the tile for the jobs in `active`; the first pass also
        // counts non-finite values and advances the progress bar.
        auto run_tile = [&](const std::vector<uint8_t>& active, bool first) {
          arena->execute([&] {
            tbb::parallel_for(tbb::blocked_range<int>(0, res, 1), [&](const tbb::blocked_range<int>& rows) {
                RowScratch& rs = scratch.local();
                const size_t max_lanes = size_t(res) * spt;
                auto grow = [&](std::vector<float>& a) { if (a.size() < max_lanes) a.resize(max_lanes); };
                grow(rs.u), grow(rs.v);
                if (need_geometry)
                    for (int c = 0; c < 3; ++c)
                        grow(rs.P[c]), grow(rs.N[c]), grow(rs.I[c]), grow(rs.dPdu[c]), grow(rs.dPdv[c]);
                rs.out.resize(jobs.size() * 3);
                for (auto& o : rs.out) grow(o);
                rs.outp.resize(jobs.size());
                for (size_t j = 0; j < jobs.size(); ++j)
                    for (int c = 0; c < 3; ++c) rs.outp[j][c] = rs.out[j * 3 + c].data();
                if (rs.texel.size() < size_t(res)) rs.texel.resize(size_t(res));
                if (spt > 1)
                    for (auto& a : rs.avg) if (a.size() < size_t(res)) a.resize(size_t(res));
                for (int y = rows.begin(); y < rows.end(); ++y) {
                    // Lanes: the covered texels of the row, spt samples each.
                    size_t nt = 0, lane = 0;
                    if (plain_rows) {  // every texel once at its centre: u is the same for every row
                        nt = lane = size_t(res);
                        std::fill_n(rs.v.data(), res, ov + eval::texel_center(y, res));
                        std::iota(rs.texel.begin(), rs.texel.begin() + res, 0);
                    }
                    for (int x = 0; x < res && !plain_rows; ++x) {
                        int32_t tri = cov ? cov->tri[size_t(y) * res + x] : 0;
                        if (tri < 0) continue;
                        rs.texel[nt++] = x;
                        const uint32_t texel_id = uint32_t(y) * uint32_t(res) + uint32_t(x);
                        for (int s = 0; s < spt; ++s, ++lane) {
                            float lu, lv;
                            if (spt == 1) {
                                lu = eval::texel_center(x, res), lv = eval::texel_center(y, res);
                            } else {
                                lu = (float(x) + (float(s % k) + jitter(udim, texel_id, s, 0)) / float(k)) / float(res);
                                lv = (float(y) + (float(s / k) + jitter(udim, texel_id, s, 1)) / float(k)) / float(res);
                            }
                            rs.u[lane] = ou + lu, rs.v[lane] = ov + lv;
                            if (mesh) {
                                float P[3], N[3], du[3], dv[3];
                                interpolate(*mesh, tri, udim, lu, lv, P, N);
                                surface_derivatives(*mesh, tri, du, dv);
                                for (int c = 0; c < 3; ++c) {
                                    rs.P[c][lane] = P[c], rs.N[c][lane] = N[c], rs.I[c][lane] = -N[c];
                                    rs.dPdu[c][lane] = du[c], rs.dPdv[c][lane] = dv[c];
                                }
                            } else if (opt.planar) {
                                rs.P[0][lane] = rs.u[lane], rs.P[1][lane] = rs.v[lane], rs.P[2][lane] = 0;
                                rs.N[0][lane] = 0, rs.N[1][lane] = 0, rs.N[2][lane] = 1;
                                rs.I[0][lane] = 0, rs.I[1][lane] = 0, rs.I[2][lane] = -1;
                                for (int c = 0; c < 3; ++c) rs.dPdu[c][lane] = c == 0, rs.dPdv[c][lane] = c == 1;
                            }
                        }
                    }
                    if (lane > 0) {
                        eval::Inputs in;
                        in.n = lane;
                        in.u = plain_rows ? row_u.data() : rs.u.data(), in.v = rs.v.data();
                        if (need_geometry)
                            for (int c = 0; c < 3; ++c) {
                                in.P[c] = rs.P[c].data(), in.N[c] = rs.N[c].data(), in.I[c] = rs.I[c].data();
                                in.dPdu[c] = rs.dPdu[c].data(), in.dPdv[c] = rs.dPdv[c].data();
                            }
                        rs.ev.run(prog, in,
                                  std::span<float* const[3]>(reinterpret_cast<float* const(*)[3]>(rs.outp.data()),
                                                             rs.outp.size()));
                        for (size_t j = 0; j < jobs.size(); ++j) {
                            if (!active[j]) continue;
                            BakedImage& img = images[j][ti];
                            const int nc = img.channels;
                            // The texel values of the row, one array per channel: the sample
                            // itself, or the average of the samples, where an Inf sample
                            // (FLT_MAX after the evaluator's scrub) makes its texel that marker.
                            const float* vals[3] = {nullptr, nullptr, nullptr};
                            for (int c = 0; c < nc; ++c) {
                                const float* o = rs.out[j * 3 + c].data();
                                if (spt == 1) {
                                    vals[c] = o;
                                    continue;
                                }
                                float* a = rs.avg[c].data();
                                for (size_t t = 0; t < nt; ++t) {
                                    float acc = 0, marker = 0;
                                    for (int s = 0; s < spt; ++s) {
                                        float x = o[t * spt + s];
                                        if (x == FLT_MAX || x == -FLT_MAX) marker = x;
                                        acc += x;
                                    }
                                    a[t] = marker != 0 ? marker : acc / float(spt);
                                }
                                vals[c] = a;
                            }
                            RowSummary& rsum = rowsum[j][size_t(y)];
                            rsum = RowSummary{};
                            rsum.n = nt;
                            if (nt > 0) range_sum(vals, nc, nt, rsum.lo, rsum.hi, rsum.sum);
                            if (!img.px.empty()) {
                                float* row = img.px.data() + size_t(y) * res * nc;
                                for (int c = 0; c < nc; ++c)
                                    for (size_t t = 0; t < nt; ++t) row[size_t(rs.texel[t]) * nc + c] = vals[c][t];
                            } else {  // no mesh: every texel of the row, in order
                                for (int c = 0; c < nc; ++c) rsum.stats.add(vals[c], nt);
                                planes_to_half(vals, nc, nt, img.half.get() + size_t(y) * res * nc);
                            }
                        }
                    } else {
                        for (size_t j = 0; j < jobs.size(); ++j)
                            if (active[j]) rowsum[j][size_t(y)] = RowSummary{};
                    }
                    if (first && opt.progress) progress.advance();
                }
            });
          });
            for (RowScratch& rs : scratch) {
                if (first)
                    for (size_t j = 0; j < jobs.size(); ++j) nonfinite[j] += rs.ev.nonfinite_count(j);
                rs.ev.reset_counts();
            }
        };
        run_tile(std::vector<uint8_t>(jobs.size(), 1), true);

        // Per job: the tile's statistics and range, merged in row order.
        std::vector<uint8_t> redo(jobs.size(), 0);
        for (size_t j = 0; j < jobs.size(); ++j) {
            BakedImage& img = images[j][ti];
            for (size_t y = 0; y < size_t(res); ++y) {
                const RowSummary& r = rowsum[j][y];
                if (img.half) img.half_stats.merge(r.stats);
                if (r.n == 0) continue;
                for (int c = 0; c < img.channels; ++c) {
                    const bool first_row = job_texels[j] == 0;
                    job_lo[j][c] = first_row ? r.lo[c] : std::min(job_lo[j][c], r.lo[c]);
                    job_hi[j][c] = first_row ? r.hi[c] : std::max(job_hi[j][c], r.hi[c]);
                    job_sum[j][c] += r.sum[c];
                }
                job_texels[j] += r.n;
            }
            if (img.half && opt.format == PixelFormat::Auto && decide_float(img.half_stats, nullptr)) {
                img.half.reset();
                img.half_stats = ValueStats{};
                img.px.assign(size_t(res) * res * size_t(img.channels), 0.0f);
                redo[j] = 1;
            }
        }
        if (std::find(redo.begin(), redo.end(), 1) != redo.end()) run_tile(redo, false);
        if (cov) {
            sum.texels += cov->covered;
            for (size_t j = 0; j < jobs.size(); ++j) {
                std::vector<uint8_t> mask(cov->tri.size());
                for (size_t i = 0; i < mask.size(); ++i) mask[i] = cov->tri[i] >= 0;
                BakedImage& img = images[j][ti];
                dilate(img.px.data(), res, res, img.channels, mask, opt.padding);
            }
        } else {
            sum.texels += size_t(res) * res;
        }
    }
    progress.finish();

    // Write the files and build the substitutes.
    const std::string linear = eval::ColorConfig::process()->linear_name();
    for (size_t j = 0; j < jobs.size(); ++j) {
        const BakeTarget& tg = targets[jobs[j].target];
        const Term& src = m.term(tg.term);
        // A texture whose texels all agree (the rule of constant input textures,
        // eval/partial_eval.h) becomes its mean: no file. One texel says nothing
        // about the variation, and a texture with NaN/Inf samples is kept.
        float mean[3] = {0, 0, 0};
        bool constant = opt.fold_constant_bakes && job_texels[j] > 1 && nonfinite[j] == 0;
        for (int c = 0; constant && c < jobs[j].channels; ++c) {
            mean[c] = float(job_sum[j][c] / double(job_texels[j]));
            constant = job_hi[j][c] - job_lo[j][c] <= eval::kConstantTextureEpsilon * std::max(1.0f, std::fabs(mean[c]));
        }
        if (constant) {
            if (jobs[j].channels == 1) mean[1] = mean[2] = mean[0];
            FoldedConstant fc;
            fc.name = tg.name, fc.source = tg.term, fc.baked = true;
            fc.constant = is_triple(src.type) ? m.const_triple(src.type, mean[0], mean[1], mean[2], src.loc)
                                              : m.const_float(mean[0], src.loc);
            std::copy(mean, mean + 3, fc.value);
            sum.constants.push_back(fc);
            result.substitutions.emplace_back(tg.term, fc.constant);
            images[j].clear();
            continue;
        }
        BakedTexture bt;
        bt.name = tg.name;
        bt.source = tg.term;
        bt.width = bt.height = res;
        bt.channels = jobs[j].channels;
        bt.variation = eval::variation_name(jobs[j].var);
        bt.nonfinite = nonfinite[j];
        bt.udims = tiles;
        const std::string stem = opt.material_name + "_" + tg.name;
        const bool multi = tiles.size() > 1 || tiles[0] != 1001;
        bt.path = (fs::path(opt.out_dir) / (multi ? stem + ".<UDIM>.exr" : stem + ".exr")).string();
        std::string expr = tg.expression;
        if (expr.empty()) print_term(m, jobs[j].term, expr, 0);
        ExrWriteOptions wo;
        wo.compression = opt.compression;
        wo.format = opt.format;
        wo.mipmap = opt.mipmap;
        wo.metadata = {{"closure_lod:source", opt.source_label.empty() ? m.source_path : opt.source_label},
                       {"closure_lod:material", m.name},
                       {"closure_lod:target", tg.name},
                       {"closure_lod:expression", expr},
                       {"closure_lod:colorspace", linear},
                       {"oiio:ColorSpace", linear},
                       {"closure_lod:spp", std::to_string(spt)}};
        for (size_t ti = 0; ti < tiles.size(); ++ti) {
            std::string file = (fs::path(opt.out_dir) / (multi ? fmt::format("{}.{}.exr", stem, tiles[ti]) : stem + ".exr")).string();
            ExrWriteReport wr = write_exr(file, images[j][ti], wo);
            bt.is_float |= wr.is_float;
            bt.format_reason = wr.reason;
            bt.clamped += wr.clamped;
            bt.files.push_back(file);
            images[j][ti] = {};
        }
        sum.nonfinite += bt.nonfinite;
        TermId tex = m.call(Fn::Texture, is_triple(src.type) ? src.type : Type::Float,
                            {m.const_string(bt.path), m.global(GlobalId::u), m.global(GlobalId::v)}, src.loc);
        bt.texture_term = tex;
        result.substitutions.emplace_back(tg.term, tex);
        sum.textures.push_back(std::move(bt));
    }
    sum.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return result;
}

}  // namespace cl::bake
