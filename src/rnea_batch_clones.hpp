// The batch passes' multiversioning (src/rnea_batch.cpp, src/rnea_batch4.cpp): each is compiled for
// the x86-64 baseline and for x86-64-v3 (AVX2 and FMA) with GCC's `target_clones`, the loader picking
// the clone the CPU can run; `flatten` inlines the whole recursion into each clone, so the v3 clone's
// packs are 256-bit operations. Clang (the fuzzing build) does not take `flatten` beside
// `target_clones`: there, and off x86-64, one baseline build.
#pragma once

#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && defined(__ELF__)
#define HEXO_BATCH_CLONES __attribute__((target_clones("arch=x86-64-v3", "default"), flatten))
#else
#define HEXO_BATCH_CLONES __attribute__((flatten))
#endif
