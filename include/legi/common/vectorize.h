// Hot loops (the perception pipeline, the depth noise model) are built twice on x86-64, for
// AVX2 and for the baseline the packages target (SSE2), and the one to run is picked once when
// the program loads (target_clones in GCC and Clang: an ifunc). Neither uses FMA, so both give
// the same bits. Elsewhere, or with -DLEGI_NO_TARGET_CLONES, a no-op.
#pragma once

#if defined(__x86_64__) && defined(__ELF__) && (defined(__GNUC__) || defined(__clang__)) && \
    !defined(LEGI_NO_TARGET_CLONES)
#define LEGI_TARGET_CLONES_AVX2 __attribute__((target_clones("avx2", "default")))
#else
#define LEGI_TARGET_CLONES_AVX2
#endif
