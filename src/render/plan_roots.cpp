// The roots of a plan at many points in one batch: the block renderer's stage that
// shades the lanes which hit one object together. One evaluator run over all of them
// costs its set-up once instead of once per hit, and its instruction loops run over
// the lanes (the AVX2 clones of src/eval). Every lane gets exactly the floats that
// shade() would evaluate for it alone: the evaluator computes each lane by the same
// operations whatever the batch, and the texture shortcut is the same code.
#include <algorithm>

#include "render/closure_plan_impl.h"

namespace cl::render {

size_t ClosurePlan::root_floats() const { return impl_->program ? 3 * impl_->roots.size() : 0; }

void ClosurePlan::evaluate_roots(const ShadingPoint* const* sps, size_t n, ShadeScratch& scratch, float* out) const {
    const Impl& p = *impl_;
    if (!p.program || n == 0) return;
    const size_t nroots = p.roots.size(), stride = 3 * nroots;
    std::fill(out, out + n * stride, 0.0f);

    // The points the evaluator runs at: all of them, or those the texture shortcut declines.
    std::vector<uint32_t>& todo = scratch.lanes_todo;
    todo.clear();
    if (p.textures) {
        p.textures->run(sps, n, out, stride, todo);
    } else {
        for (size_t i = 0; i < n; ++i) todo.push_back(uint32_t(i));
    }
    const size_t m = todo.size();
    if (m > 0) {
        // Inputs as one array per channel: u, v, then P, N, Ng, I, dPdu, dPdv (x, y, z).
        constexpr size_t kInputs = 20;
        scratch.lanes_in.resize(kInputs * m);
        float* in_arrays = scratch.lanes_in.data();
        for (size_t k = 0; k < m; ++k) {
            const ShadingPoint& sp = *sps[todo[k]];
            const Vec3* vecs[6] = {&sp.P, &sp.N, &sp.Ng, &sp.I, &sp.dPdu, &sp.dPdv};
            in_arrays[k] = sp.u;
            in_arrays[m + k] = sp.v;
            for (size_t q = 0; q < 6; ++q) {
                in_arrays[(2 + 3 * q) * m + k] = vecs[q]->x;
                in_arrays[(3 + 3 * q) * m + k] = vecs[q]->y;
                in_arrays[(4 + 3 * q) * m + k] = vecs[q]->z;
            }
        }
        eval::Inputs in;
        in.n = m;
        in.u = in_arrays;
        in.v = in_arrays + m;
        const float** slots[6] = {in.P, in.N, in.Ng, in.I, in.dPdu, in.dPdv};
        for (size_t q = 0; q < 6; ++q)
            for (size_t c = 0; c < 3; ++c) slots[q][c] = in_arrays + (2 + 3 * q + c) * m;
        // One output array per root channel; a scalar root's channels 1 and 2 are
        // written by the broadcast below, as in shade().
        scratch.lanes_out.assign(stride * m, 0.0f);
        Impl::RootOutputs ptrs(nroots);
        for (size_t r = 0; r < nroots; ++r)
            for (size_t c = 0; c < 3; ++c) ptrs[r][c] = scratch.lanes_out.data() + (3 * r + c) * m;
        scratch.evaluator.run(*p.program, in, ptrs.span());
        for (size_t k = 0; k < m; ++k) {
            float* row = out + size_t(todo[k]) * stride;
            for (size_t j = 0; j < stride; ++j) row[j] = scratch.lanes_out[j * m + k];
        }
    }
    for (size_t i = 0; i < n; ++i) p.broadcast_scalar_roots(out + i * stride);
}

}  // namespace cl::render
