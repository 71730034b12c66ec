// BINFUSE_TARGET_CLONES: a hot loop compiled twice, for AVX2 and for the x86-64 baseline (SSE2),
// the clone picked at load time by the CPU (GCC function multi-versioning, an ifunc). Empty on other
// compilers and architectures (clang's target_clones differs in its rules).
//
// Both clones give the same bits: integer arithmetic is exact, and the float / double operations
// are the same IEEE operations in the same order, since the AVX2 target does not include FMA and
// the build passes -ffp-contract=off (cmake/CompilerOptions.cmake; GCC's default for C++ is
// fast contraction, so this matters as soon as FMA is enabled, e.g. by -march=native).
#pragma once

#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
#define BINFUSE_TARGET_CLONES __attribute__((target_clones("avx2", "default")))
#else
#define BINFUSE_TARGET_CLONES
#endif
