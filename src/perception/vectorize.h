// Hot loops of the perception module built twice on x86-64, for AVX2 and for the baseline the
// package targets (SSE2), the one to run picked once when the program loads (GCC's and Clang's
// target_clones, an ifunc). No FMA in either, so both give the same bits; elsewhere a no-op.
#pragma once

#if defined(__x86_64__) && defined(__ELF__) && (defined(__GNUC__) || defined(__clang__)) && \
    !defined(LEGI_NO_TARGET_CLONES)
#define LEGI_TARGET_CLONES_AVX2 __attribute__((target_clones("avx2", "default")))
#else
#define LEGI_TARGET_CLONES_AVX2
#endif
