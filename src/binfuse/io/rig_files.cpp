#include "binfuse/io/rig_files.h"

#include "binfuse/io/camera_yaml.h"
#include "binfuse/io/robi.h"

namespace binfuse::io {

StereoRig read_rig(const std::filesystem::path& camera, const std::filesystem::path& right_camera) {
  if (std::filesystem::is_directory(camera)) return read_rig_from_camera_dir(camera);
  const CameraFile left = read_camera_yaml(camera);
  StereoRig rig;
  rig.left = left.camera;
  rig.right = right_camera.empty() ? left.camera : read_camera_yaml(right_camera).camera;
  rig.baseline_mm = left.baseline_mm;
  rig.depth_unit_mm = left.depth_unit_mm;
  rig.disparity_shift = left.disparity_shift;
  rig.validate(camera.string());
  return rig;
}

}  // namespace binfuse::io
