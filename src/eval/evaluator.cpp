// Evaluator::run: executes a compiled Program over batches of kBatch lanes.
//
// Each instruction is one plain loop over the lanes of its registers. The scalar
// kernels are inline (algebra/scalar_kernels.h), so arithmetic, comparisons, select, min/max,
// clamp, mix, floor and friends vectorise at -O2/-O3; transcendental functions call
// libm per lane. A destination never aliases a source within an instruction (see
// compile.cpp), so the loops take __restrict pointers; sources may share memory (a
// grey texture's three channels), which restrict allows for read-only data.
// Batches of kBatch lanes keep every register of a program in L1/L2; the register
// table and scratch are allocated once per Evaluator and program, never per batch.
// GCC will not if-convert, so not vectorise, a loop whose arms compute (x / y,
// sqrt) under -ftrapping-math. Nothing here reads floating-point exception flags and
// the option changes no value, so it is off for this file (before the includes, so
// that the kernels inlined here carry the same options). Likewise errno: sqrt of a
// negative number is NaN either way, and setting errno for it (a branch and a call
// per lane) kept length, distance and normalize from vectorising; nothing reads it,
// so CMakeLists.txt builds this file with -fno-math-errno (GCC 12 ignores that
// option in the pragma).
// Output writes: a result whose only use is an output is written there by its
// producer (compile.cpp), so the caller's output arrays must not overlap its inputs.
#pragma GCC optimize("no-trapping-math")
#include <fmt/format.h>

#include <algorithm>
#include <bit>
#include <cfloat>
#include <stdexcept>

#include "algebra/scalar_kernels.h"
#include "eval/clones.h"
#include "eval/lane_kernels.h"
#include "eval/program.h"

namespace cl::eval {

namespace {

// Where a texture instruction's direct path reads, resolved once per thread and
// program (the cache's lookup of the resident planes takes a lock).
struct DirectTexture {
    bool resolved = false;
    TextureCache::Planes planes;  // channels == 0: never direct
    size_t lanes = 0;             // served since the last report to the cache
};

// The resident planes a texture op may read directly, or none. The direct path must
// return what OIIO would (texture.h): colour conversion applies to the first three
// channels of a colour lookup, so a converted lookup of a grey, two-channel or
// offset (firstchannel) file is left to OIIO.
TextureCache::Planes direct_planes(const TextureOpDesc& td) {
    const TextureInfo& info = td.cache->info(td.id);
    const ColorTransform* cc = td.channels >= 3 ? td.color.get() : nullptr;
    if (!info.found || info.channels > 4 || td.volume || td.lane != 0 ||
        !TextureCache::direct_allowed(td.opt, td.has_derivs))
        return {};
    if (cc && (info.channels < 3 || td.opt.firstchannel != 0)) return {};
    return td.cache->level0(td.id, cc);
}

}  // namespace

struct Evaluator::Scratch {
    std::vector<float> temps, consts;
    std::vector<float> zeros = std::vector<float>(kBatch, 0.0f), ones = std::vector<float>(kBatch, 1.0f);
    std::vector<float> time = std::vector<float>(kBatch, 0.0f);
    std::vector<float*> R;
    std::vector<DirectTexture> direct;  // per texture op
    uint64_t serial = 0;
};

namespace {

// The last texel test of a batch: texture ops that read the same input registers
// (u, v: they do not change within a batch) from files of the same size, as in the
// usual bake, reuse its answer.
struct TexelMemo {
    const float* s = nullptr;
    const float* t = nullptr;
    int width = 0, height = 0, x0 = 0, y = 0;
    bool exact = false;
};

// The direct path of a texture op (texture.h): when every lane is a texel centre of
// one row, the op's registers point at the resident texels instead of receiving a
// copy. They are registers of their own (compile.cpp), so nothing writes through
// them; when OIIO serves the batch instead, they point back at their scratch.
bool texture_direct(const TextureOpDesc& td, DirectTexture& dt, const Instr& ins, size_t n, float** R, float* temps,
                    uint32_t input_base, TexelMemo& memo) {
    if (!dt.resolved) dt.planes = direct_planes(td), dt.resolved = true;
    const TextureCache::Planes& pl = dt.planes;
    bool exact = false;
    if (pl.channels != 0) {
        const float* s = R[ins.s[0]];
        const float* t = R[ins.s[1]];
        const bool inputs = ins.s[0] >= input_base && ins.s[1] >= input_base;
        if (!inputs || memo.s != s || memo.t != t || memo.width != pl.width || memo.height != pl.height) {
            memo = TexelMemo{inputs ? s : nullptr, inputs ? t : nullptr, pl.width, pl.height};
            memo.exact = TextureCache::texel_exact(s, t, n, pl.width, pl.height, memo.x0, memo.y);
        }
        exact = memo.exact;
    }
    if (!exact) {
        for (int c = 0; c < td.channels; ++c) R[ins.d[c]] = temps + size_t(ins.d[c]) * kBatch;
        return false;
    }
    const size_t off = size_t(memo.y) * size_t(pl.width) + size_t(memo.x0);
    for (int c = 0; c < td.channels; ++c) {
        int src = td.opt.firstchannel + c;
        if (pl.channels == 1 && td.opt.firstchannel == 0) src = 0;  // grey replicated, as OIIO's gray_to_rgb
        float* own = temps + size_t(ins.d[c]) * kBatch;
        if (src < pl.channels) {
            R[ins.d[c]] = const_cast<float*>(pl.plane[src] + off);
            // The next batch usually reads the texels right after these (the rest of
            // the row, or the next row): fetching them now, a cache line (16 texels)
            // at a time, overlaps that memory traffic with this batch's arithmetic.
            const size_t total = size_t(pl.width) * size_t(pl.height);
            for (size_t q = off + n; q < std::min(total, off + 2 * n); q += 16) __builtin_prefetch(pl.plane[src] + q);
        } else {
            std::fill_n(own, n, td.opt.fill);
            R[ins.d[c]] = own;
        }
    }
    dt.lanes += n;
    return true;
}

// What one batch of the run needs besides the registers.
struct BatchContext {
    const Program::Impl& p;
    std::span<float* const[3]> out;
    size_t off;  // first lane of the batch in the caller's arrays
    float* temps;
    DirectTexture* direct;
    size_t* per_root;
    size_t nonfinite = 0;
    std::string err;
    bool failed = false;  // a texture lookup failed; err says where and why
};

// The instructions over one batch of n lanes. Cloned for AVX2 (clones.h): the loops
// then run eight lanes per instruction, with the same values.
CL_AVX2_CLONES void run_batch(BatchContext& ctx, float** Rm, size_t n) {
    const Program::Impl& p = ctx.p;
    float* const* R = Rm;
    TexelMemo memo;
    // The destination of a scalar op: its register, or the output it was fused with.
    auto dest = [&](const Instr& ins) {
        return ins.aux ? ctx.out[(ins.aux - 1) / 3][(ins.aux - 1) % 3] + ctx.off : R[ins.d[0]];
    };
    for (const Instr& ins : p.code) {
        if (ins.op < kFnEnd) {
            run_scalar(static_cast<Fn>(ins.op), ins.nargs, R, ins, n, dest(ins), ins.konst);
            continue;
        }
        switch (static_cast<Opc>(ins.op)) {
            case Opc::Copy: std::copy_n(R[ins.s[0]], n, R[ins.d[0]]); break;
            case Opc::IDiv: map2(R[ins.d[0]], R[ins.s[0]], R[ins.s[1]], n, k::idiv); break;
            case Opc::IMod: map2(R[ins.d[0]], R[ins.s[0]], R[ins.s[1]], n, k::imod); break;
            case Opc::ToInt: map1(R[ins.d[0]], R[ins.s[0]], n, k::to_int); break;
            case Opc::TriEq:
            case Opc::TriNe: {
                const bool want = static_cast<Opc>(ins.op) == Opc::TriEq;
                for (size_t i = 0; i < n; ++i) {
                    float e = k::all3(k::eq(R[ins.s[0]][i], R[ins.s[3]][i]), k::eq(R[ins.s[1]][i], R[ins.s[4]][i]),
                                      k::eq(R[ins.s[2]][i], R[ins.s[5]][i]));
                    R[ins.d[0]][i] = want ? e : k::not_(e);
                }
                break;
            }
            case Opc::Dot: {
                Ptr d = R[ins.d[0]];
                CPtr ax = R[ins.s[0]], ay = R[ins.s[1]], az = R[ins.s[2]];
                CPtr bx = R[ins.s[3]], by = R[ins.s[4]], bz = R[ins.s[5]];
                for (size_t i = 0; i < n; ++i) d[i] = ax[i] * bx[i] + ay[i] * by[i] + az[i] * bz[i];
                break;
            }
            case Opc::Cross: triples<2>(R, ins, n, [](k::V3 a, k::V3 b, k::V3) { return k::cross(a, b); }); break;
            case Opc::Length: triple_float<1>(R, ins, n, [](k::V3 a, k::V3) { return k::length(a); }); break;
            case Opc::Distance: triple_float<2>(R, ins, n, [](k::V3 a, k::V3 b) { return k::distance(a, b); }); break;
            case Opc::Normalize: triples<1>(R, ins, n, [](k::V3 a, k::V3, k::V3) { return k::normalize(a); }); break;
            case Opc::Faceforward:
                triples<3>(R, ins, n, [](k::V3 a, k::V3 b, k::V3 c) { return k::faceforward(a, b, c); });
                break;
            case Opc::Reflect: triples<2>(R, ins, n, [](k::V3 a, k::V3 b, k::V3) { return k::reflect(a, b); }); break;
            case Opc::Refract: {  // the float eta stands in as the third triple
                const Tri a = tri(R, ins.s), b = tri(R, ins.s + 3);
                CPtr eta = R[ins.s[6]];
                tri_to_tri(R[ins.d[0]], R[ins.d[1]], R[ins.d[2]], a.x, a.y, a.z, b.x, b.y, b.z, eta, eta, eta, n,
                           [](k::V3 i3, k::V3 n3, k::V3 e) { return k::refract(i3, n3, e.x); });
                break;
            }
            case Opc::Rotate:
                for (size_t i = 0; i < n; ++i)
                    store3(R, ins.d, i,
                           k::rotate(load3(R, ins.s, i), R[ins.s[3]][i], load3(R, ins.s + 6, i),
                                     load3(R, ins.s + 9, i)));
                break;
            case Opc::Luminance: triple_float<1>(R, ins, n, [](k::V3 a, k::V3) { return k::luminance(a); }); break;
            case Opc::Blackbody:
                for (size_t i = 0; i < n; ++i) store3(R, ins.d, i, k::blackbody(R[ins.s[0]][i]));
                break;
            case Opc::Wavelength:
                for (size_t i = 0; i < n; ++i) store3(R, ins.d, i, k::wavelength_color(R[ins.s[0]][i]));
                break;
            case Opc::Transformc: {
                const ColorOp& co = p.color_ops[ins.aux];
                auto from = static_cast<k::ColorModel>(co.from), to = static_cast<k::ColorModel>(co.to);
                for (size_t i = 0; i < n; ++i)
                    store3(R, ins.d, i, k::from_rgb(to, k::to_rgb(from, load3(R, ins.s, i))));
                break;
            }
            case Opc::Backfacing:
                triple_float<2>(R, ins, n, [](k::V3 a, k::V3 b) { return k::dot(a, b) > 0.0f ? 1.0f : 0.0f; });
                break;
            case Opc::Noise: {
                const NoiseOp& no = p.noise_ops[ins.aux];
                const float* pt[4] = {R[ins.s[0]], R[ins.s[1]], R[ins.s[2]], R[ins.s[3]]};
                const float* per[4] = {R[ins.s[4]], R[ins.s[5]], R[ins.s[6]], R[ins.s[7]]};
                float* o[3] = {R[ins.d[0]], R[ins.d[1]], R[ins.d[2]]};
                if (no.kind == NoiseKind::Gabor) gabor_batch(no.gabor, no.dims, no.periodic, no.channels, n, pt, per, o);
                else noise_batch(no.kind, no.dims, no.periodic, no.channels, n, pt, per, o);
                break;
            }
            case Opc::Texture:
            case Opc::Environment: {
                const TextureOpDesc& td = p.texture_ops[ins.aux];
                if (static_cast<Opc>(ins.op) == Opc::Texture &&
                    texture_direct(td, ctx.direct[ins.aux], ins, n, Rm, ctx.temps, p.input_base(), memo))
                    break;
                float* o[3] = {R[ins.d[0]], R[ins.d[1]], R[ins.d[2]]};
                LaneOptions lane;
                auto lane_reg = [&](LaneSlot s) { return td.lane & lane_bit(s) ? R[ins.s[s]] : nullptr; };
                lane.sblur = lane_reg(kLaneSblur), lane.tblur = lane_reg(kLaneTblur);
                lane.swidth = lane_reg(kLaneSwidth), lane.twidth = lane_reg(kLaneTwidth);
                lane.rblur = lane_reg(kLaneRblur);
                const LaneOptions* lp = td.lane ? &lane : nullptr;
                bool ok;
                if (static_cast<Opc>(ins.op) == Opc::Texture && td.volume) {
                    const float* P[3] = {R[ins.s[0]], R[ins.s[1]], R[ins.s[2]]};
                    ok = td.cache->lookup3d(td.id, td.opt, td.color.get(), n, P, td.channels, o, ctx.err, lp);
                } else if (static_cast<Opc>(ins.op) == Opc::Texture) {
                    const float* dv[4] = {R[ins.s[4]], R[ins.s[5]], R[ins.s[6]], R[ins.s[7]]};
                    ok = td.cache->lookup(td.id, td.opt, td.color.get(), n, R[ins.s[0]], R[ins.s[1]],
                                          td.has_derivs ? dv : nullptr, td.channels, o, ctx.err, lp);
                } else {
                    const float* dir[3] = {R[ins.s[0]], R[ins.s[1]], R[ins.s[2]]};
                    ok = td.cache->environment(td.id, td.opt, td.color.get(), n, dir, td.channels, o, ctx.err);
                }
                // Reported, not thrown: unwinding out of the target_clones function
                // (flattened) ends in std::terminate with GCC 12; Evaluator::run throws.
                if (!ok) {
                    ctx.err = p.texture_where[ins.aux] + ": error: " + ctx.err;
                    ctx.failed = true;
                    return;
                }
                break;
            }
            case Opc::MulAdd:
            case Opc::MulMulAdd:
            case Opc::MulAddClamp:
            case Opc::MulMulAddClamp: {
                const Opc op = static_cast<Opc>(ins.op);
                if (!ins.aux) {
                    run_affine<false>(op, R, ins, n, R[ins.d[0]]);
                    break;
                }
                // Writing an output: the fused Store's check was done in the loop.
                float* d = dest(ins);
                if (run_affine<true>(op, R, ins, n, d)) {
                    const size_t bad = scrub(d, n);
                    ctx.nonfinite += bad;
                    ctx.per_root[(ins.aux - 1) / 3] += bad;
                }
                break;
            }
            case Opc::Store:
            case Opc::StoreInPlace: {
                const size_t root = ins.aux / 3, ch = ins.aux % 3;
                float* d = ctx.out[root][ch] + ctx.off;
                // Copy (unless the producer wrote the output itself) and look for
                // non-finite values in the same pass; only a batch that has one pays
                // for the scrub.
                const float* src = static_cast<Opc>(ins.op) == Opc::Store ? R[ins.s[0]] : d;
                if (!all_finite(src, d, n)) {
                    const size_t bad = scrub(d, n);
                    ctx.nonfinite += bad;
                    ctx.per_root[root] += bad;
                }
                break;
            }
        }
    }
}

}  // namespace

Evaluator::Evaluator() : s_(std::make_unique<Scratch>()) {}
Evaluator::~Evaluator() = default;

void Evaluator::run(const Program& prog, const Inputs& in, std::span<float* const[3]> out) {
    const Program::Impl& p = *prog.impl();
    Scratch& s = *s_;
    if (out.size() < p.root_channels.size()) throw std::invalid_argument("Evaluator::run: too few outputs");
    const uint32_t nconst = static_cast<uint32_t>(p.consts.size());
    const uint32_t ibase = p.input_base();
    if (s.serial != p.serial) {
        s.temps.assign(size_t(p.temps) * kBatch, 0.0f);
        s.consts.resize(size_t(nconst) * kBatch);
        for (uint32_t c = 0; c < nconst; ++c) std::fill_n(s.consts.data() + size_t(c) * kBatch, kBatch, p.consts[c]);
        s.R.assign(ibase + kInCount, nullptr);
        for (uint32_t r = 0; r < p.temps; ++r) s.R[r] = s.temps.data() + size_t(r) * kBatch;
        for (uint32_t c = 0; c < nconst; ++c) s.R[p.temps + c] = s.consts.data() + size_t(c) * kBatch;
        s.direct.assign(p.texture_ops.size(), DirectTexture{});
        s.serial = p.serial;
    }
    std::fill(s.time.begin(), s.time.end(), in.time);
    if (per_root_.size() < p.root_channels.size()) per_root_.resize(p.root_channels.size(), 0);
    float* zeros = s.zeros.data();
    float* ones = s.ones.data();
    // Inputs are read in place: the input registers point into the caller's arrays.
    auto bind = [&](uint32_t ch, const float* src, size_t off, float* fallback) {
        s.R[ibase + ch] = src ? const_cast<float*>(src) + off : fallback;
    };
    for (size_t off = 0; off < in.n; off += kBatch) {
        const size_t n = std::min(kBatch, in.n - off);
        bind(kInU, in.u, off, zeros);
        bind(kInV, in.v, off, zeros);
        for (int c = 0; c < 3; ++c) {
            bind(kInP0 + c, in.P[c], off, zeros);
            bind(kInN0 + c, in.N[c], off, c == 2 ? ones : zeros);
            // Ng defaults to N.
            if (in.Ng[c]) bind(kInNg0 + c, in.Ng[c], off, zeros);
            else s.R[ibase + kInNg0 + c] = s.R[ibase + kInN0 + c];
            bind(kInI0 + c, in.I[c], off, zeros);
            bind(kInDPdu0 + c, in.dPdu[c], off, zeros);
            bind(kInDPdv0 + c, in.dPdv[c], off, zeros);
        }
        s.R[ibase + kInTime] = s.time.data();
        s.R[ibase + kInZero] = zeros;
        s.R[ibase + kInOne] = ones;

        BatchContext ctx{p, out, off, s.temps.data(), s.direct.data(), per_root_.data(), 0, {}};
        run_batch(ctx, s.R.data(), n);
        if (ctx.failed) throw std::runtime_error(ctx.err);
        nonfinite_ += ctx.nonfinite;
    }
    for (size_t i = 0; i < s.direct.size(); ++i)
        if (s.direct[i].lanes) p.texture_ops[i].cache->add_direct(s.direct[i].lanes), s.direct[i].lanes = 0;
}

std::string Program::Impl::describe() const {
    std::string s;
    auto name = [&](uint32_t r) {
        if (r < temps) return fmt::format("t{}", r);
        if (r < input_base()) return fmt::format("{}", consts[r - temps]);
        static const char* in[] = {"u",   "v",   "P.x",  "P.y",  "P.z",  "N.x",  "N.y",  "N.z",
                                   "Ng.x", "Ng.y", "Ng.z", "I.x", "I.y", "I.z", "dPdu.x", "dPdu.y",
                                   "dPdu.z", "dPdv.x", "dPdv.y", "dPdv.z", "time", "0", "1"};
        return std::string(in[r - input_base()]);
    };
    for (const Instr& in : code) {
        std::string op = in.op < kFnEnd ? std::string(builtin_info(static_cast<Fn>(in.op)).name)
                                        : fmt::format("op{}", in.op - kFnEnd);
        s += fmt::format("{} {} <- {} {} {}\n", op, name(in.d[0]), name(in.s[0]), name(in.s[1]), name(in.s[2]));
    }
    return s;
}

}  // namespace cl::eval
