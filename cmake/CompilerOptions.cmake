# Strict warnings as errors for binfuse's own targets (third-party headers are SYSTEM includes).
function(binfuse_set_compiler_options target)
  target_compile_options(${target} PRIVATE
    -Wall -Wextra -Wpedantic -Wconversion -Wsign-conversion -Wshadow -Wnon-virtual-dtor
    -Wold-style-cast -Wcast-align -Woverloaded-virtual $<$<BOOL:${BINFUSE_WERROR}>:-Werror>
    # No code of ours reads errno after a math call or unmasks floating-point traps; without these
    # flags GCC cannot vectorise a loop with sqrt (libm's errno side effect) or with selects over
    # float arithmetic (it may not compute both sides of a branch that might trap). Rounding and
    # results are unchanged. -ffp-contract=off: no a * b + c fused into one FMA (GCC's C++
    # default is to fuse wherever FMA is available), so results never depend on the CPU target
    # (the AVX2 clones of core/target_clones.h, -march=native builds).
    -fno-math-errno -fno-trapping-math -ffp-contract=off)
  if(BINFUSE_SANITIZE)
    target_compile_options(${target} PRIVATE -fsanitize=address,undefined -fno-omit-frame-pointer
                                             -fno-sanitize-recover=undefined)
    target_link_options(${target} PRIVATE -fsanitize=address,undefined)
  endif()
  if(BINFUSE_FUZZ)  # coverage for libFuzzer in every library the harnesses call
    target_compile_options(${target} PRIVATE -fsanitize=fuzzer-no-link)
  endif()
endfunction()

if(CMAKE_BUILD_TYPE STREQUAL "Release")
  # -O3 without -ffast-math: the update rules must be reproducible and NaN-safe.
  add_compile_options(-O3)
endif()
