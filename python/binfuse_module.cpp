// `import binfuse`: the module definition (the bindings are split by topic into bind_*.cpp).
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include "bindings.h"

PYBIND11_MODULE(binfuse, m) {
  // Log lines (warnings) go to stderr, as the CLI's do: stdout belongs to the user's script.
  spdlog::default_logger()->sinks().clear();
  spdlog::default_logger()->sinks().push_back(std::make_shared<spdlog::sinks::stderr_color_sink_mt>());
  m.doc() =
      "binfuse: TSDF and probabilistic (PSDF) fusion of active stereo depth maps, pushed frame by frame "
      "from numpy arrays (depth in mm, poses as 4x4 T_world_camera in mm).";
  m.attr("__version__") = BINFUSE_VERSION;
  binfuse::python::bind_core(m);
  binfuse::python::bind_stereo(m);
  binfuse::python::bind_fusion(m);
  binfuse::python::bind_io(m);
  binfuse::python::bind_eval(m);
  binfuse::python::bind_nbv(m);
}
