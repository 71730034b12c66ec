// Inputs of `binfuse detect` and `binfuse bench-detect` (SPEC §10): the PPF model from a CAD file
// (trained, or loaded from a cached .ppf file keyed by the CAD file's bytes and the training
// settings) and scene clouds from PLY files or ROBI views.
#pragma once

#include <filesystem>
#include <optional>
#include <string>

#include "binfuse/core/point_cloud.h"
#include "binfuse/io/robi.h"
#include "binfuse/pose/ppf_model.h"

namespace binfuse::cli {

struct LoadedModel {
  pose::PpfModel ppf;
  std::vector<Eigen::Vector3f> vertices;  // the model's vertices (ADD / ADD-S points), mm
  bool from_cache = false;
  double train_seconds = 0.0;
};

// model_file: a .ppf file (loaded as is), a PLY (mesh when it has faces, else a cloud) or any CAD
// format assimp reads; coordinates multiplied by scale_to_mm. cache: when non-empty, a .ppf file
// reused when its fingerprint (file bytes, scale, training settings) matches, else (re)written.
LoadedModel load_model(const std::filesystem::path& model_file, double scale_to_mm,
                       const pose::PpfModelConfig& config, const std::filesystem::path& cache = {});

// The vertices (and normals when present) of a PLY cloud or mesh (SPEC §10: meshes are turned
// into clouds by taking their vertices).
PointCloud cloud_from_ply(const std::filesystem::path& path);

// A ROBI view's raw depth (or GT depth) back-projected into the world frame (mm), no normals.
PointCloud cloud_from_view(const io::RobiScene& scene, size_t view, bool gt_depth = false);

// Logs a warning when the model looks like metres against a millimetre scene (diameter < 1 mm
// while the scene spans more than 100 model diameters). Returns true when it warned.
bool warn_on_unit_mismatch(double model_diameter_mm, const PointCloud& scene, const std::string& model_name);

}  // namespace binfuse::cli
