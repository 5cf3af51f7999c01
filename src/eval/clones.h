#pragma once
// CL_AVX2_CLONES: builds a hot loop function twice, for AVX2 and for baseline
// x86-64; the loader picks one by the CPU (GCC's and clang's target_clones). The
// clones compute the same values: AVX2 has the same IEEE operations and does not
// enable FMA, so no multiply-add is contracted. With GCC, flatten also inlines the
// kernels into each clone (clang refuses flatten on a multiversioned function, and
// inlines them without it).
#if defined(__x86_64__) && defined(__clang__)
#define CL_AVX2_CLONES [[gnu::target_clones("avx2", "default")]]
#elif defined(__x86_64__)
#define CL_AVX2_CLONES [[gnu::target_clones("avx2", "default"), gnu::flatten]]
#else
#define CL_AVX2_CLONES
#endif
// CL_AVX2_CLONES on a function that must not be inlined into its caller. Clang refuses
// noinline on a multiversioned function (its clones are reached through a resolver and
// never inlined anyway); GCC and the unversioned build need it said.
#if defined(__x86_64__) && defined(__clang__)
#define CL_AVX2_CLONES_NOINLINE CL_AVX2_CLONES
#else
#define CL_AVX2_CLONES_NOINLINE [[gnu::noinline]] CL_AVX2_CLONES
#endif
