binfuse_module(NAME stereo DEPS binfuse::core binfuse::io TBB::tbb nlohmann_json::nlohmann_json)
# The per-pixel, per-shift loops (NCC from window sums, local-minimum test, MLM terms) use float
# compares and selects; GCC only if-converts and vectorises them when it may assume that FP
# exceptions are not trapped. This changes no result (rounding and NaN/inf semantics stay IEEE),
# unlike -ffast-math, which the project rules out.
target_compile_options(binfuse_stereo PRIVATE -fno-trapping-math)
