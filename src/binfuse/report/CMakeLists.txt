# Reports (docs/report.md, docs/results.md): the HTML report of a results folder (tables, pictures,
# SVG plots, the 3D viewer's data) and the results.md / results.json of the benchmarks. Above eval:
# it reads the evaluation's typed results and writes strings and files.
binfuse_module(NAME report DEPS binfuse::core binfuse::io binfuse::stereo binfuse::geometry binfuse::fusion
               binfuse::eval TBB::tbb nlohmann_json::nlohmann_json spdlog::spdlog fmt::fmt)
