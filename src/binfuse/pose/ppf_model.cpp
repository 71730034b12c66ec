#include "binfuse/pose/ppf_model.h"

#include <fmt/format.h>
#include <spdlog/spdlog.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <numbers>

#include "binfuse/core/error.h"
#include "binfuse/core/hash.h"
#include "binfuse/geometry/normals.h"
#include "binfuse/io/atomic_file.h"
#include "binfuse/pose/sampling.h"

namespace binfuse::pose {

void PpfModelConfig::validate(const std::string& where) const {
  require(std::isfinite(sampling_ratio) && sampling_ratio >= 0.005 && sampling_ratio <= 0.5,
          "the PPF sampling ratio tau_d / d must be in [0.005, 0.5]", where + ".sampling_ratio",
          "use 0.05 (SPEC §10.1)");
  require(angle_bins >= 2 && angle_bins <= 360, "the PPF angle bin count must be in [2, 360]",
          where + ".angle_bins", "use 30 (12 degree bins)");
  require(std::isfinite(normal_cluster_deg) && normal_cluster_deg > 0.0 && normal_cluster_deg <= 180.0,
          "the normal cluster angle must be in (0, 180] degrees", where + ".normal_cluster_deg",
          "use 30");
  require(std::isfinite(mesh_oversampling) && mesh_oversampling >= 1.0 && mesh_oversampling <= 20.0,
          "the mesh oversampling factor must be in [1, 20]", where + ".mesh_oversampling", "use 4");
  require(std::isfinite(icp_sampling_ratio) && icp_sampling_ratio >= 0.001 && icp_sampling_ratio <= sampling_ratio,
          "the ICP sampling ratio must be in [0.001, sampling_ratio]", where + ".icp_sampling_ratio",
          "use 0.01");
  require(std::isfinite(max_pair_normal_angle_deg) && max_pair_normal_angle_deg > 0.0 && max_pair_normal_angle_deg <= 180.0,
          "the largest pair normal angle must be in (0, 180] degrees", where + ".max_pair_normal_angle_deg",
          "use 150, or 180 to keep every pair");
  require(model_normal_neighbours >= 3, "model normal estimation needs k >= 3",
          where + ".model_normal_neighbours", "use 16");
  require(std::isfinite(max_pair_table_mb) && max_pair_table_mb > 0.0,
          "the pair table's memory limit must be a positive number of MB", where + ".max_pair_table_mb",
          "use 4096");
}

namespace {

constexpr uint32_t kNoKey = std::numeric_limits<uint32_t>::max();

// The pair table of n samples must fit config.max_pair_table_mb and the uint32 offsets (2^32 - 1
// pairs): checked before anything n^2 is allocated (0.005 on a compact part asked for 24 GB and was
// killed for memory). samples_at(ratio) counts the voting samples at another ratio (a voxel
// subsampling, linear in the dense samples) for the ratio the error suggests.
template <class SamplesAt>
void check_pair_table(size_t n, double diameter_mm, const PpfModelConfig& config, const std::string& where,
                      const std::string& config_where, SamplesAt samples_at) {
  auto fits = [&](size_t samples) {
    const double bytes = pair_table_bytes(samples);
    return bytes / 1e6 <= config.max_pair_table_mb && bytes / 16.0 <= static_cast<double>(kNoKey);
  };
  if (fits(n)) return;
  const double bytes = pair_table_bytes(n);
  const bool offsets_bind = config.max_pair_table_mb * 1e6 > 16.0 * static_cast<double>(kNoKey);
  const double limit_mb = offsets_bind ? 16.0 * static_cast<double>(kNoKey) / 1e6 : config.max_pair_table_mb;
  // n grows as 1 / ratio^2, the table as n^2: start at the ratio where the power law would fit,
  // then step up (by 5 %, at 0.001 resolution) until the samples at that ratio do.
  double ratio = std::max(config.sampling_ratio * std::pow(bytes / 1e6 / limit_mb, 0.25), config.sampling_ratio);
  std::string suggestion = offsets_bind ? "no ratio up to 0.5 fits it: the table cannot hold more pairs"
                                        : "no ratio up to 0.5 fits it; raise the pair table's limit (max_pair_table_mb)";
  for (int step = 0; step < 60 && ratio <= 0.5; ++step, ratio *= 1.05) {
    const double rounded = std::ceil(ratio * 1000.0 - 1e-9) / 1000.0;
    if (rounded > 0.5) break;
    if (fits(samples_at(rounded))) {
      suggestion = fmt::format("use a sampling ratio of at least {:.3f}, whose samples' table fits: the samples grow "
                               "as 1 / ratio^2, and 0.05 is the paper's (SPEC §10.1)",
                               rounded);
      break;
    }
  }
  // Whole MB from 1000 MB on, four digits below (a limit near the table's own size stays legible).
  auto mb = [](double value) { return value >= 1000.0 ? fmt::format("{:.0f}", value) : fmt::format("{:.4g}", value); };
  throw Error(fmt::format("the model {} (diameter {:.1f} mm) has {} voting samples at sampling ratio {} (tau_d = {:.3f} "
                          "mm): their {:.4g} ordered pairs would need {} MB to train, above the limit of {} MB{}",
                          where, diameter_mm, n, config.sampling_ratio, config.sampling_ratio * diameter_mm,
                          bytes / 16.0, mb(bytes / 1e6), mb(limit_mb),
                          offsets_bind ? " (the table's uint32 offsets hold at most 2^32 - 1 pairs)" : ""),
              config_where + ".sampling_ratio", suggestion);
}

// check_pair_table's samples_at: the voting samples of `source` at another ratio, subsampled with
// the voting samples' own settings.
auto samples_at_ratio(const PointCloud& source, const VoxelSubsampleConfig& vc, double diameter_mm) {
  return [&source, vc, diameter_mm](double ratio) {
    VoxelSubsampleConfig coarser = vc;
    coarser.voxel_mm = ratio * diameter_mm;
    return voxel_subsample(source, coarser).size();
  };
}

// samples: the voting samples, whose pair table the caller checked (check_pair_table).
PpfModel build_model(PointCloud samples, PointCloud dense, double diameter_mm,
                     const PpfModelConfig& config, const std::string& where) {
  const size_t n = samples.size();
  require(n >= 2, "the model has fewer than 2 surface samples at tau_d = " +
                      std::to_string(config.sampling_ratio * diameter_mm) + " mm",
          where, "check the model's units (mm) and that it is not degenerate");
  PpfModel m;
  m.diameter_mm = diameter_mm;
  m.config = config;
  m.quantisation.distance_step_mm = config.sampling_ratio * diameter_mm;
  m.quantisation.angle_bins = config.angle_bins;
  m.quantisation.distance_bins = static_cast<int>(std::floor(1.0 / config.sampling_ratio + 1e-9)) + 1;
  m.points = std::move(samples.points);
  m.normals = std::move(samples.normals);
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (const auto& p : m.points) c += p.cast<double>();
  m.centroid = (c / static_cast<double>(n)).cast<float>();
  m.icp_points = std::move(dense.points);
  m.icp_normals = std::move(dense.normals);
  for (const auto& p : m.icp_points) m.radius_mm = std::max(m.radius_mm, static_cast<double>((p - m.centroid).norm()));
  for (const auto& p : m.points) m.radius_mm = std::max(m.radius_mm, static_cast<double>((p - m.centroid).norm()));

  // Every ordered pair (i, j), i != j, in slot i * (n - 1) + (j < i ? j : j - 1).
  const size_t per = n - 1;
  std::vector<uint32_t> keys(n * per, kNoKey);
  std::vector<float> alphas(n * per, 0.0f);
  const PpfQuantisation& q = m.quantisation;
  const auto cos_max_pair = static_cast<float>(std::cos(config.max_pair_normal_angle_deg * std::numbers::pi / 180.0));
  const bool prune_normals = config.max_pair_normal_angle_deg < 180.0;  // unit dots may round below -1
  tbb::parallel_for(tbb::blocked_range<size_t>(0, n, 16), [&](const tbb::blocked_range<size_t>& r) {
    for (size_t i = r.begin(); i < r.end(); ++i) {
      const Eigen::Isometry3f T = canonical_transform(m.points[i], m.normals[i]);
      for (size_t j = 0; j < n; ++j) {
        if (j == i) continue;
        const size_t slot = i * per + (j < i ? j : j - 1);
        QuantisedFeature qf;
        if (!quantise(compute_ppf(m.points[i], m.normals[i], m.points[j], m.normals[j]), q, qf)) continue;
        if (config.skip_coplanar_pairs && is_coplanar(qf, q)) continue;
        if (prune_normals && m.normals[i].dot(m.normals[j]) < cos_max_pair) continue;
        keys[slot] = feature_key(qf, q.feature_angle_bins());
        alphas[slot] = planar_angle(T, m.points[j]);
      }
    }
  });
  // Counting sort by key; slots in increasing order keep (reference, partner) order per bucket.
  m.offsets.assign(static_cast<size_t>(q.key_count()) + 1, 0);
  for (uint32_t k : keys)
    if (k != kNoKey) ++m.offsets[static_cast<size_t>(k) + 1];
  for (size_t k = 1; k < m.offsets.size(); ++k) m.offsets[k] += m.offsets[k - 1];
  m.entries.resize(m.offsets.back());
  std::vector<uint32_t> fill(m.offsets.begin(), m.offsets.end() - 1);
  for (size_t s = 0; s < keys.size(); ++s) {
    if (keys[s] == kNoKey) continue;
    m.entries[fill[keys[s]]++] = {static_cast<uint32_t>(s / per), alphas[s]};
  }
  return m;
}

}  // namespace

PpfModel train_ppf_model(const Mesh& mesh, const PpfModelConfig& config, const std::string& where,
                         const std::string& config_where) {
  config.validate(config_where);
  require(!mesh.vertices.empty() && !mesh.triangles.empty(), "the model mesh is empty", where,
          "pass a triangle mesh (STL, OBJ, PLY with faces)");
  const double d = point_set_diameter(mesh.vertices);
  require(d > 0.0, "the model has zero diameter", where, "pass a real 3D model");
  const double tau = config.sampling_ratio * d;
  const PointCloud dense = sample_mesh_surface(mesh, tau / config.mesh_oversampling);
  VoxelSubsampleConfig vc;
  vc.voxel_mm = tau;
  vc.normal_cluster_deg = config.normal_cluster_deg;
  PointCloud samples = voxel_subsample(dense, vc);
  // Checked before the ICP's denser samples are drawn (they grow as 1 / icp_sampling_ratio^2 too).
  // A coarser ratio's samples: the same dense samples (finer than its tau_d / 4) subsampled.
  check_pair_table(samples.size(), d, config, where, config_where, samples_at_ratio(dense, vc, d));
  return build_model(std::move(samples), sample_mesh_surface(mesh, config.icp_sampling_ratio * d), d, config, where);
}

PpfModel train_ppf_model(const PointCloud& cloud, const PpfModelConfig& config, const std::string& where,
                         const std::string& config_where) {
  config.validate(config_where);
  cloud.validate(where);
  require(cloud.size() >= 3, "the model cloud has fewer than 3 points", where,
          "pass the model as a mesh or a cloud of its surface");
  const double d = point_set_diameter(cloud.points);
  require(d > 0.0, "the model has zero diameter", where, "pass a real 3D model");
  PointCloud with_normals = cloud;
  with_normals.attributes.clear();
  if (!with_normals.has_normals()) {
    // PCA normals oriented towards the centroid, then flipped: outward for convex-ish parts.
    spdlog::info("{}: no normals, estimating them by PCA (k = {}), oriented away from the centroid",
                 where, config.model_normal_neighbours);
    Eigen::Vector3d c = Eigen::Vector3d::Zero();
    for (const auto& p : cloud.points) c += p.cast<double>();
    c /= static_cast<double>(cloud.size());
    geometry::NormalEstimationConfig nc;
    nc.neighbours = config.model_normal_neighbours;
    geometry::estimate_normals(with_normals, c, nc);
    for (auto& nrm : with_normals.normals) nrm = -nrm;
  }
  VoxelSubsampleConfig vc;
  vc.voxel_mm = config.sampling_ratio * d;
  vc.normal_cluster_deg = config.normal_cluster_deg;
  VoxelSubsampleConfig dense = vc;
  dense.voxel_mm = config.icp_sampling_ratio * d;
  PointCloud samples = voxel_subsample(with_normals, vc);
  check_pair_table(samples.size(), d, config, where, config_where, samples_at_ratio(with_normals, vc, d));
  return build_model(std::move(samples), voxel_subsample(with_normals, dense), d, config, where);
}

// ---- file format ----

namespace {

constexpr char kMagic[8] = {'B', 'F', 'P', 'P', 'F', 'M', 'D', 'L'};

class Writer {
 public:
  template <typename T>
  void put(const T& v) {
    const auto* p = reinterpret_cast<const char*>(&v);
    bytes_.append(p, sizeof(T));
  }
  template <typename T>
  void put_array(const std::vector<T>& v) {
    put<uint64_t>(v.size());
    bytes_.append(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(T));
  }
  std::string& bytes() { return bytes_; }

 private:
  std::string bytes_;
};

class Reader {
 public:
  Reader(const std::string& bytes, size_t end, std::string where)
      : bytes_(bytes), end_(end), where_(std::move(where)) {}
  template <typename T>
  T get() {
    need(sizeof(T));
    T v;
    std::memcpy(&v, bytes_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
    return v;
  }
  template <typename T>
  std::vector<T> get_array(size_t max_count) {
    const auto count = get<uint64_t>();
    require(count <= max_count, "implausible array length in the PPF model file", where_,
            "delete the file and retrain the model");
    need(count * sizeof(T));
    std::vector<T> v(count);
    if (count > 0)  // an empty vector's data() may be null, and memcpy from / to null is undefined
      std::memcpy(static_cast<void*>(v.data()), bytes_.data() + pos_, count * sizeof(T));
    pos_ += count * sizeof(T);
    return v;
  }
  size_t pos() const { return pos_; }

 private:
  void need(size_t n) const {
    require(pos_ + n <= end_, "the PPF model file is truncated", where_,
            "delete the file and retrain the model");
  }
  const std::string& bytes_;
  size_t end_;
  size_t pos_ = 0;
  std::string where_;
};

}  // namespace

void save_ppf_model(const std::filesystem::path& path, const PpfModel& m) {
  Writer w;
  for (char c : kMagic) w.put(c);
  w.put<uint32_t>(kPpfModelFileVersion);
  w.put<double>(m.diameter_mm);
  w.put<double>(m.quantisation.distance_step_mm);
  w.put<int32_t>(m.quantisation.angle_bins);
  w.put<int32_t>(m.quantisation.distance_bins);
  w.put<double>(m.config.sampling_ratio);
  w.put<int32_t>(m.config.angle_bins);
  w.put<double>(m.config.normal_cluster_deg);
  w.put<double>(m.config.mesh_oversampling);
  w.put<int32_t>(m.config.model_normal_neighbours);
  w.put<double>(m.config.icp_sampling_ratio);
  w.put<uint8_t>(m.config.skip_coplanar_pairs ? 1 : 0);
  w.put<double>(m.config.max_pair_normal_angle_deg);
  w.put<double>(m.radius_mm);
  w.put<uint64_t>(m.source_hash);
  w.put<float>(m.centroid.x());
  w.put<float>(m.centroid.y());
  w.put<float>(m.centroid.z());
  w.put_array(m.points);
  w.put_array(m.normals);
  w.put_array(m.offsets);
  w.put_array(m.entries);
  w.put_array(m.icp_points);
  w.put_array(m.icp_normals);
  const uint64_t checksum = fnv1a(w.bytes().data(), w.bytes().size());
  w.put<uint64_t>(checksum);
  io::write_bytes_atomically(path, w.bytes());
}

PpfModel load_ppf_model(const std::filesystem::path& path) {
  const std::string where = path.string();
  const std::string bytes = io::read_file_bytes(path, "PPF model file");
  const std::string fix = "delete the file and retrain the model";
  require(bytes.size() >= sizeof(kMagic) + 4 + 8 && std::memcmp(bytes.data(), kMagic, sizeof(kMagic)) == 0,
          "not a binfuse PPF model file (bad magic or too short)", where, fix);
  const size_t body = bytes.size() - sizeof(uint64_t);
  Reader r(bytes, body, where);
  for (size_t i = 0; i < sizeof(kMagic); ++i) r.get<char>();
  const auto version = r.get<uint32_t>();
  require(version == kPpfModelFileVersion,
          "PPF model file version " + std::to_string(version) + ", this binfuse reads version " +
              std::to_string(kPpfModelFileVersion),
          where, fix);
  uint64_t stored = 0;
  std::memcpy(&stored, bytes.data() + body, sizeof(stored));
  require(stored == fnv1a(bytes.data(), body),
          "the PPF model file is corrupt or truncated (checksum mismatch)", where, fix);
  PpfModel m;
  m.diameter_mm = r.get<double>();
  m.quantisation.distance_step_mm = r.get<double>();
  m.quantisation.angle_bins = r.get<int32_t>();
  m.quantisation.distance_bins = r.get<int32_t>();
  m.config.sampling_ratio = r.get<double>();
  m.config.angle_bins = r.get<int32_t>();
  m.config.normal_cluster_deg = r.get<double>();
  m.config.mesh_oversampling = r.get<double>();
  m.config.model_normal_neighbours = r.get<int32_t>();
  m.config.icp_sampling_ratio = r.get<double>();
  m.config.skip_coplanar_pairs = r.get<uint8_t>() != 0;
  m.config.max_pair_normal_angle_deg = r.get<double>();
  m.radius_mm = r.get<double>();
  m.source_hash = r.get<uint64_t>();
  m.centroid.x() = r.get<float>();
  m.centroid.y() = r.get<float>();
  m.centroid.z() = r.get<float>();
  m.quantisation.validate(where);
  const size_t limit = bytes.size();
  m.points = r.get_array<Eigen::Vector3f>(limit);
  m.normals = r.get_array<Eigen::Vector3f>(limit);
  m.offsets = r.get_array<uint32_t>(limit);
  m.entries = r.get_array<PpfEntry>(limit);
  m.icp_points = r.get_array<Eigen::Vector3f>(limit);
  m.icp_normals = r.get_array<Eigen::Vector3f>(limit);
  require(r.pos() == body, "the PPF model file has trailing bytes", where, fix);
  require(m.normals.size() == m.points.size() && m.icp_normals.size() == m.icp_points.size() && m.offsets.size() == m.quantisation.key_count() + 1ull &&
              !m.offsets.empty() && m.offsets.back() == m.entries.size() &&
              std::is_sorted(m.offsets.begin(), m.offsets.end()),
          "the PPF model file's tables are inconsistent", where, fix);
  for (const PpfEntry& e : m.entries)
    require(e.model_point < m.points.size(), "the PPF model file has a bad point index", where, fix);
  return m;
}

}  // namespace binfuse::pose
