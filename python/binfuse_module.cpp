// `import binfuse`: the module definition (the bindings are split by topic into bind_*.cpp).
#include "bindings.h"

PYBIND11_MODULE(binfuse, m) {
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
