#include "open3d_tsdf.h"

#include <open3d/Open3D.h>

namespace binfuse::peers {
namespace {

Mesh from_legacy(const open3d::geometry::TriangleMesh& m) {
  Mesh mesh;
  mesh.vertices.reserve(m.vertices_.size());
  for (const auto& v : m.vertices_) mesh.vertices.push_back(v.cast<float>());
  mesh.triangles.reserve(m.triangles_.size());
  for (const auto& t : m.triangles_)
    mesh.triangles.push_back({static_cast<uint32_t>(t[0]), static_cast<uint32_t>(t[1]), static_cast<uint32_t>(t[2])});
  return mesh;
}

open3d::core::Tensor intrinsic_tensor(const Camera& c) {
  const std::vector<double> k = {c.fx, 0, c.cx, 0, c.fy, c.cy, 0, 0, 1};
  return open3d::core::Tensor(k, {3, 3}, open3d::core::Float64);
}

open3d::core::Tensor extrinsic_tensor(const Pose& T_world_camera) {
  const Eigen::Matrix4d e = T_world_camera.inverse().matrix();
  std::vector<double> values(16);
  for (int r = 0; r < 4; ++r)
    for (int col = 0; col < 4; ++col) values[static_cast<size_t>(r * 4 + col)] = e(r, col);
  return open3d::core::Tensor(values, {4, 4}, open3d::core::Float64);
}

}  // namespace

struct Open3dVoxelBlockGrid::Impl {
  Open3dTsdfConfig config;
  Camera camera;
  open3d::core::Tensor intrinsic;
  std::unique_ptr<open3d::t::geometry::VoxelBlockGrid> grid;
  cv::Mat_<uint16_t> depth_u16;  // per-frame buffers (reused)
  cv::Mat_<float> depth_f32;
};

Open3dVoxelBlockGrid::Open3dVoxelBlockGrid(const Open3dTsdfConfig& config, const Camera& camera, int block_count)
    : impl_(std::make_unique<Impl>()) {
  impl_->config = config;
  impl_->camera = camera;
  impl_->intrinsic = intrinsic_tensor(camera);
  impl_->grid = std::make_unique<open3d::t::geometry::VoxelBlockGrid>(
      std::vector<std::string>{"tsdf", "weight"},
      std::vector<open3d::core::Dtype>{open3d::core::Float32, open3d::core::Float32},
      std::vector<open3d::core::SizeVector>{{1}, {1}}, static_cast<float>(config.voxel_size_mm),
      config.block_resolution, block_count, open3d::core::Device("CPU:0"));
}

Open3dVoxelBlockGrid::~Open3dVoxelBlockGrid() = default;

void Open3dVoxelBlockGrid::integrate(const DepthImage& depth_mm, const Pose& T_world_camera) {
  // Open3D divides depth by depth_scale: pass mm with scale 1, as float or as uint16 mm (what a
  // Kinect PNG holds). The tensor wraps the image's memory (no copy).
  const int64_t rows = depth_mm.rows, cols = depth_mm.cols;
  if (impl_->config.uint16_depth) {
    impl_->depth_u16.create(depth_mm.rows, depth_mm.cols);
    for (int v = 0; v < depth_mm.rows; ++v) {
      const float* in = depth_mm.ptr<float>(v);
      uint16_t* out = impl_->depth_u16.ptr<uint16_t>(v);
      for (int u = 0; u < depth_mm.cols; ++u)
        out[u] = in[u] > 0.0f && in[u] < 65535.5f ? static_cast<uint16_t>(in[u] + 0.5f) : uint16_t{0};
    }
  } else if (!depth_mm.isContinuous()) {
    impl_->depth_f32 = depth_mm.clone();
  }
  void* data = impl_->config.uint16_depth ? static_cast<void*>(impl_->depth_u16.ptr<uint16_t>(0))
               : depth_mm.isContinuous()  ? const_cast<float*>(depth_mm.ptr<float>(0))
                                          : static_cast<void*>(impl_->depth_f32.ptr<float>(0));
  const open3d::core::Tensor t(data, impl_->config.uint16_depth ? open3d::core::UInt16 : open3d::core::Float32,
                               {rows, cols, 1});
  const open3d::t::geometry::Image depth(t);
  const auto extrinsic = extrinsic_tensor(T_world_camera);
  const auto multiplier = static_cast<float>(impl_->config.truncation_mm / impl_->config.voxel_size_mm);
  const auto max_depth = static_cast<float>(impl_->config.depth_max_mm);
  const auto coords = impl_->grid->GetUniqueBlockCoordinates(depth, impl_->intrinsic, extrinsic, 1.0f, max_depth, multiplier);
  impl_->grid->Integrate(coords, depth, impl_->intrinsic, extrinsic, 1.0f, max_depth, multiplier);
}

Mesh Open3dVoxelBlockGrid::extract_mesh() const {
  auto mesh = impl_->grid->ExtractTriangleMesh(impl_->config.weight_threshold);
  return from_legacy(mesh.ToLegacy());
}

size_t Open3dVoxelBlockGrid::num_blocks() const { return static_cast<size_t>(impl_->grid->GetHashMap().Size()); }

size_t Open3dVoxelBlockGrid::bytes_per_voxel() const { return 2 * sizeof(float); }

struct Open3dScalableTsdf::Impl {
  Camera camera;
  Open3dTsdfConfig config;
  open3d::camera::PinholeCameraIntrinsic intrinsic;
  std::unique_ptr<open3d::pipelines::integration::ScalableTSDFVolume> volume;
};

Open3dScalableTsdf::Open3dScalableTsdf(const Open3dTsdfConfig& config, const Camera& camera)
    : impl_(std::make_unique<Impl>()) {
  impl_->camera = camera;
  impl_->config = config;
  impl_->intrinsic = open3d::camera::PinholeCameraIntrinsic(camera.width, camera.height, camera.fx, camera.fy,
                                                            camera.cx, camera.cy);
  // volume_unit_resolution is the block edge in voxels (binfuse's block_size).
  impl_->volume = std::make_unique<open3d::pipelines::integration::ScalableTSDFVolume>(
      config.voxel_size_mm, config.truncation_mm, open3d::pipelines::integration::TSDFVolumeColorType::NoColor,
      config.block_resolution, 4);
}

Open3dScalableTsdf::~Open3dScalableTsdf() = default;

void Open3dScalableTsdf::integrate(const DepthImage& depth_mm, const Pose& T_world_camera) {
  open3d::geometry::Image depth;
  depth.Prepare(depth_mm.cols, depth_mm.rows, 1, 4);
  for (int v = 0; v < depth_mm.rows; ++v)
    std::memcpy(depth.data_.data() + static_cast<size_t>(v) * static_cast<size_t>(depth_mm.cols) * 4,
                depth_mm.ptr<float>(v), static_cast<size_t>(depth_mm.cols) * 4);
  open3d::geometry::Image color;
  color.Prepare(depth_mm.cols, depth_mm.rows, 3, 1);
  const auto rgbd = open3d::geometry::RGBDImage::CreateFromColorAndDepth(
      color, depth, 1.0, impl_->config.depth_max_mm, false);
  impl_->volume->Integrate(*rgbd, impl_->intrinsic, T_world_camera.inverse().matrix());
}

Mesh Open3dScalableTsdf::extract_mesh() const { return from_legacy(*impl_->volume->ExtractTriangleMesh()); }

}  // namespace binfuse::peers
