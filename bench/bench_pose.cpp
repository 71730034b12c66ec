// Benchmark of the PPF detector (SPEC §10, issue 8 "Performance"): training and matching time of
// binfuse and of OpenCV contrib's cv::ppf_match_3d::PPF3DDetector (Drost et al.'s method as well)
// on the same model and the same simulated bin clouds, in the same process, with the detection
// rate of both under the SPEC §10.2 protocol (top-k, one-to-one, ADD-S < 0.1 d for the Gear).
//
// Data: the procedural Gear (d = 45 mm); one simulated low bin (5 parts, top-centre view only)
// and one full bin (18 parts, the first kFusedViews dome views), image scale 0.5, made by the
// simulator at start-up. Three clouds: the low bin's and the full bin's top-centre raw depth, and
// the full bin fused (SPEC §7 PSDF over all its views, 1 mm voxels, the mesh's vertices: what
// bench-detect's psdf input is). The clouds both detectors get are identical: the input cropped
// to the bin interior (floor and walls cut by 1.5 mm), voxel-subsampled at tau_d = 0.05 d with PCA
// normals towards the top-centre camera (binfuse's preprocess_scene). OpenCV samples the scene
// again on its own grid (relativeSceneDistance set so that its cells are half tau_d, which keeps
// the cloud) and uses every 5th point as a reference, as binfuse does.
// A fourth input, binfuse only: a full bin at image scale 1 fused by TSDF at 0.5 mm (about 2.7 M
// vertices with their normals), on which the whole detection, preprocessing included, is timed
// against issue 13's budget of 5 s (BM_Detect_full_res_binfuse).
//
// OpenCV's parameters (tuned to match SPEC §10.1 where it lets us): PPF3DDetector(0.05, 0.05, 30),
// setSearchParams(0.1 d, 12 degrees, weighted clustering on), match(scene, 1/5, see below). Its known
// defects as SPEC §10.2 lists them, stated here and not fixed: relativeDistanceStep is ignored,
// alpha ends up in 24-degree bins instead of 12, its pose clustering thresholds do not behave as
// the parameters say, and without OpenMP the voting accumulator leaks. Its training samples the
// model its own way, so model sizes differ.
#include <benchmark/benchmark.h>

#include <filesystem>
#include <numbers>
#include <random>

#include "binfuse/core/parallel.h"
#include "binfuse/eval/detection.h"
#include "binfuse/fusion/scene_fusion.h"
#include "binfuse/geometry/knn.h"
#include "binfuse/io/depth_sequence.h"
#include "binfuse/io/json_util.h"
#include "binfuse/io/robi.h"
#include "binfuse/pose/ppf_detector.h"
#include "binfuse/pose/sampling.h"
#include "binfuse/sim/generator.h"
#include "binfuse/sim/parts.h"

#ifdef BINFUSE_HAVE_OPENCV_PPF
#include <opencv2/surface_matching.hpp>
#include <opencv2/surface_matching/ppf_helpers.hpp>
#endif

namespace {

using namespace binfuse;

// Views of the full bin: fused for the fused cloud (the top-centre one is also the single view).
constexpr int kFusedViews = 12;
// Views of the full-resolution bin (image scale 1, TSDF at 0.5 mm voxels as the paper fuses):
// enough for a mesh of about 2 M vertices, few enough to simulate in about a minute.
constexpr int kFullResViews = 8;

// An unprocessed input as `binfuse detect` gets it (a fused mesh's vertices with its vertex
// normals), for the full-detection rows: preprocessing (crop, subsampling, normals) is timed too.
struct RawScene {
  std::string label;
  PointCloud cloud;  // all vertices, with the mesh's normals
  pose::PpfConfig config;  // crop box and viewpoint of the bin
  std::vector<eval::GroundTruthInstance> instances;
  int k = 0;
};

struct BinScene {
  std::string label;  // "low bin", "full bin", "full bin fused"
  PointCloud cloud;  // cropped, subsampled, with normals
  size_t input_points = 0, cropped_points = 0;  // before subsampling
  std::vector<eval::GroundTruthInstance> instances;
  int k = 0;
};

struct Fixture {
  sim::PartModel part = sim::make_part("Gear");
  PointCloud model_cloud;  // OpenCV's training input
  pose::PpfModel model;
  std::unique_ptr<pose::PoseErrorMetric> metric;
  std::vector<BinScene> scenes;
  RawScene full_res;
  std::filesystem::path dir;

  Fixture() {
    dir = std::filesystem::temp_directory_path() / ("binfuse_bench_pose_" + std::to_string(std::random_device{}()));
    model = pose::train_ppf_model(part.mesh);
    // OpenCV trains on binfuse's own tau_d samples with their normals (it samples them again at
    // 0.05 d, which keeps about the same set): the same model for both. Fed the dense
    // tau_d / 4 samples instead, its training ran for more than 5 minutes without finishing.
    model_cloud.points = model.points;
    model_cloud.normals = model.normals;
    metric = std::make_unique<pose::PoseErrorMetric>(part.mesh.vertices);
    for (const std::string bin : {"low", "full"}) {
      sim::SimulationConfig c;
      c.out_dir = dir;
      c.object = "Gear";
      c.bin = bin;
      c.first_scene = bin == "low" ? 1 : 2;
      c.views = bin == "low" ? 1 : kFusedViews;  // the first dome view is the top-centre one
      c.scale = 0.5;
      c.seed = bin == "low" ? 901 : 902;
      c.overwrite = true;
      sim::simulate(c);
      const io::RobiScene robi = io::read_robi_scene(dir / "Gear" / ("Scene_" + std::to_string(c.first_scene)));
      const size_t view = eval::top_centre_view_index(robi);
      const auto instances = eval::read_ground_truth_instances(robi, robi.views[view].name);
      const pose::PpfConfig pc = config(robi.views[view].T_world_camera.translation());
      PointCloud raw;
      const DepthImage depth = robi.load_depth(view);
      const geometry::OrganisedCloud oc = geometry::organised_cloud_from_depth(depth, robi.rig.left);
      for (size_t i = 0; i < oc.points.size(); ++i)
        if (oc.valid[i]) raw.points.push_back((robi.views[view].T_world_camera * oc.points[i].cast<double>()).cast<float>());
      add_scene(bin + " bin", raw, instances, pc);
      if (bin == "full") add_scene("full bin fused", fused_vertices(robi), instances, pc);
    }
    make_full_res();
  }
  // A third, full bin at image scale 1 (1280 x 1024), its first kFullResViews dome views fused by
  // TSDF at 0.5 mm voxels and 1.5 mm truncation (the paper's grid): the input size of the paper-scale
  // benchmark's detections (issue 13: 1-4 M vertices).
  void make_full_res() {
    sim::SimulationConfig c;
    c.out_dir = dir;
    c.object = "Gear";
    c.bin = "full";
    c.first_scene = 3;
    c.views = kFullResViews;
    c.scale = 1.0;
    c.seed = 903;
    c.overwrite = true;
    sim::simulate(c);
    const io::RobiScene robi = io::read_robi_scene(dir / "Gear" / "Scene_3");
    const size_t view = eval::top_centre_view_index(robi);
    full_res.label = "full bin fused, full resolution (TSDF, " + std::to_string(kFullResViews) + " views)";
    full_res.instances = eval::read_ground_truth_instances(robi, robi.views[view].name);
    for (const auto& g : full_res.instances) full_res.k += g.visib_fract >= 0.5;
    full_res.config = config(robi.views[view].T_world_camera.translation());
    Mesh mesh = fused_mesh(robi, "tsdf", 0.5, 1.5);
    full_res.cloud.points = std::move(mesh.vertices);
    full_res.cloud.normals = std::move(mesh.normals);
  }
  // Every view of a scene fused with one method, meshed.
  static Mesh fused_mesh(const io::RobiScene& robi, const std::string& method, double voxel_mm, double truncation_mm) {
    const auto sequence = io::make_depth_sequence(robi);
    fusion::SceneFusionInputs inputs;
    inputs.sequence = sequence.get();
    inputs.robi = &robi;
    fusion::MethodConfig mc;
    mc.method = fusion::fusion_method_from_string(method, "bench_pose fused_mesh");
    mc.grid.voxel_size_mm = voxel_mm;
    mc.integration.truncation_mm = truncation_mm;
    const auto f = fusion::make_scene_fusion(mc, inputs);
    for (size_t v = 0; v < robi.views.size(); ++v) f->integrate(v);
    return f->extract_mesh();
  }
  void add_scene(const std::string& label, const PointCloud& input, const std::vector<eval::GroundTruthInstance>& instances,
                 const pose::PpfConfig& pc) {
    BinScene s;
    s.label = label;
    s.instances = instances;
    for (const auto& g : s.instances) s.k += g.visib_fract >= 0.5;
    pose::PpfStats stats;
    s.cloud = pose::preprocess_scene(input, model, pc, stats);
    s.input_points = stats.input_points;
    s.cropped_points = stats.cropped_points;
    scenes.push_back(std::move(s));
  }
  // PSDF over every view of the scene (1 mm voxels, 3 mm truncation for the 0.5-scale images:
  // a pixel covers about 0.85 mm at 450 mm), the mesh's vertices without their normals.
  static PointCloud fused_vertices(const io::RobiScene& robi) {
    PointCloud out;
    out.points = fused_mesh(robi, "psdf", 1.0, 3.0).vertices;
    return out;
  }
  ~Fixture() {
    std::error_code ec;
    std::filesystem::remove_all(dir, ec);
  }
  static pose::PpfConfig config(const Eigen::Vector3d& viewpoint) {
    pose::PpfConfig c;
    c.viewpoint = viewpoint;
    c.recompute_normals = true;
    c.crop_box = Eigen::AlignedBox3f(Eigen::Vector3f(-138.5f, -93.5f, 1.5f), Eigen::Vector3f(138.5f, 93.5f, 150.0f));
    return c;
  }
  double rate(const BinScene& s, const std::vector<eval::ScoredPose>& hyps) const {
    const auto m = eval::match_detections(hyps, s.instances, *metric, pose::PoseErrorKind::add_s, model.diameter_mm);
    return m.counted > 0 ? 100.0 * m.matched / m.counted : 0.0;
  }
};

const Fixture& fixture() {
  static const Fixture f;
  return f;
}

void BM_Train_binfuse(benchmark::State& state) {
  const Fixture& f = fixture();
  ThreadLimit limit(static_cast<int>(state.range(0)));
  pose::PpfModel m;
  for (auto _ : state) {
    m = pose::train_ppf_model(f.part.mesh);
    benchmark::DoNotOptimize(m.entries.data());
  }
  state.counters["model_points"] = static_cast<double>(m.points.size());
  state.counters["pairs"] = static_cast<double>(m.pair_count());
  state.SetLabel("Gear");
}
BENCHMARK(BM_Train_binfuse)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_Match_binfuse(benchmark::State& state) {
  const Fixture& f = fixture();
  const BinScene& s = f.scenes[static_cast<size_t>(state.range(0))];
  ThreadLimit limit(static_cast<int>(state.range(1)));
  pose::PpfConfig c;
  c.max_hypotheses = std::max(1, s.k);
  c.refine_icp = state.range(2) != 0;
  pose::PpfDetection det;
  for (auto _ : state) {
    det = pose::detect(f.model, s.cloud, c);
    benchmark::DoNotOptimize(det.hypotheses.data());
  }
  std::vector<eval::ScoredPose> hyps;
  for (const auto& h : det.hypotheses) hyps.push_back({h.T_scene_model, h.score});
  state.counters["scene_points"] = static_cast<double>(s.cloud.size());
  state.counters["input_points"] = static_cast<double>(s.input_points);
  state.counters["cropped_points"] = static_cast<double>(s.cropped_points);
  state.counters["k"] = s.k;
  state.counters["detection_rate_percent"] = f.rate(s, hyps);
  // Where the time goes (one run), and the top score to compare runs with.
  state.counters["votes"] = static_cast<double>(det.stats.votes);
  state.counters["voting_s"] = det.stats.voting_s;
  state.counters["clustering_s"] = det.stats.clustering_s;
  state.counters["icp_s"] = det.stats.icp_s;
  state.counters["top_score"] = det.hypotheses.empty() ? 0.0 : det.hypotheses[0].score;
  state.SetLabel(s.label + (c.refine_icp ? ", with ICP" : ", no ICP"));
}
BENCHMARK(BM_Match_binfuse)
    ->Args({0, 2, 0})->Args({0, 2, 1})->Args({1, 2, 0})->Args({1, 2, 1})->Args({2, 2, 0})->Args({2, 2, 1})
    ->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(1);

// The whole detection of `binfuse detect` on the full-resolution fused mesh: preprocessing of all
// its vertices (crop, tau_d subsampling, normals), voting, clustering and ICP, 2 threads. Arg:
// 0 = the mesh's vertex normals (what `binfuse detect` uses for a PLY with normals), 1 = PCA
// normals on the subsampled cloud (bench-detect's recompute_normals, SPEC §10.1); 2 and 3 = the
// mesh's normals with fewer scene points: normal clusters under 0.2 of a voxel merged
// (scene_min_cluster_fraction), or one point per voxel (scene_normal_cluster_deg 180), the
// trade-off docs/pose.md measures. Issue 13's budget: <= 5 s.
void BM_Detect_full_res_binfuse(benchmark::State& state) {
  const Fixture& f = fixture();
  const RawScene& s = f.full_res;
  ThreadLimit limit(2);
  pose::PpfConfig c = s.config;
  const int64_t mode = state.range(0);
  c.recompute_normals = mode == 1;
  if (mode == 2) c.scene_min_cluster_fraction = 0.2;
  if (mode == 3) c.scene_normal_cluster_deg = 180.0;
  c.max_hypotheses = std::max(20, s.k);
  pose::PpfDetection det;
  for (auto _ : state) {
    det = pose::detect(f.model, s.cloud, c);
    benchmark::DoNotOptimize(det.hypotheses.data());
  }
  std::vector<eval::ScoredPose> hyps;
  for (const auto& h : det.hypotheses) hyps.push_back({h.T_scene_model, h.score});
  // As `binfuse detect --top 20 --truth`: how many of the top 20 took an instance (every
  // instance a candidate, visible or not).
  eval::DetectionProtocolConfig all;
  all.visibility_threshold = 0.0;
  const auto m20 = eval::match_detections(hyps, s.instances, *f.metric, pose::PoseErrorKind::add_s,
                                          f.model.diameter_mm, all);
  const auto mk = eval::match_detections(hyps, s.instances, *f.metric, pose::PoseErrorKind::add_s,
                                         f.model.diameter_mm);
  state.counters["input_points"] = static_cast<double>(det.stats.input_points);
  state.counters["cropped_points"] = static_cast<double>(det.stats.cropped_points);
  state.counters["scene_points"] = static_cast<double>(det.stats.scene_points);
  state.counters["reference_points"] = static_cast<double>(det.stats.reference_points);
  state.counters["k"] = s.k;
  state.counters["detection_rate_percent"] = mk.counted > 0 ? 100.0 * mk.matched / mk.counted : 0.0;
  state.counters["correct_of_top20"] = m20.matched;
  state.counters["votes"] = static_cast<double>(det.stats.votes);
  state.counters["preprocess_s"] = det.stats.preprocess_s;
  state.counters["voting_s"] = det.stats.voting_s;
  state.counters["clustering_s"] = det.stats.clustering_s;
  state.counters["icp_s"] = det.stats.icp_s;
  state.counters["top_score"] = det.hypotheses.empty() ? 0.0 : det.hypotheses[0].score;
  const char* const modes[] = {", mesh normals", ", PCA normals", ", mesh normals, clusters < 0.2 merged",
                               ", mesh normals, one point per voxel"};
  state.SetLabel(s.label + modes[mode] + ", with ICP");
}
BENCHMARK(BM_Detect_full_res_binfuse)->Arg(0)->Arg(1)->Arg(2)->Arg(3)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(1);

#ifdef BINFUSE_HAVE_OPENCV_PPF
cv::Mat to_cv(const PointCloud& c) {
  cv::Mat m(static_cast<int>(c.size()), 6, CV_32F);
  for (size_t i = 0; i < c.size(); ++i) {
    float* r = m.ptr<float>(static_cast<int>(i));
    r[0] = c.points[i].x(), r[1] = c.points[i].y(), r[2] = c.points[i].z();
    r[3] = c.normals[i].x(), r[4] = c.normals[i].y(), r[5] = c.normals[i].z();
  }
  return m;
}

std::unique_ptr<cv::ppf_match_3d::PPF3DDetector> opencv_detector(const Fixture& f) {
  auto d = std::make_unique<cv::ppf_match_3d::PPF3DDetector>(0.05, 0.05, 30);
  d->setSearchParams(0.1 * f.model.diameter_mm, 12.0 * std::numbers::pi / 180.0, true);
  return d;
}

void BM_Train_opencv(benchmark::State& state) {
  const Fixture& f = fixture();
  const cv::Mat pc = to_cv(f.model_cloud);
  for (auto _ : state) {
    auto d = opencv_detector(f);
    d->trainModel(pc);
    benchmark::DoNotOptimize(d.get());
  }
  state.SetLabel("Gear");
}
BENCHMARK(BM_Train_opencv)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(1);

void BM_Match_opencv(benchmark::State& state) {
  const Fixture& f = fixture();
  const BinScene& s = f.scenes[static_cast<size_t>(state.range(0))];
  auto d = opencv_detector(f);
  d->trainModel(to_cv(f.model_cloud));
  const cv::Mat scene = to_cv(s.cloud);
  // OpenCV resamples the scene on a grid of 1 / relativeSceneDistance cells per axis of the
  // scene's bounding box (not of the model's diameter: 0.05 would mean 14 mm cells across this
  // bin, a sixth of the points). A cell of half tau_d on the longest axis keeps the given cloud.
  Eigen::AlignedBox3f box;
  for (const auto& p : s.cloud.points) box.extend(p);
  const double relative_scene_distance =
      0.5 * f.model.quantisation.distance_step_mm / static_cast<double>(box.sizes().maxCoeff());
  std::vector<cv::ppf_match_3d::Pose3DPtr> results;
  for (auto _ : state) {
    results.clear();
    d->match(scene, results, 1.0 / 5.0, relative_scene_distance);
    benchmark::DoNotOptimize(results.data());
  }
  std::vector<eval::ScoredPose> hyps;
  for (size_t i = 0; i < results.size() && i < static_cast<size_t>(std::max(1, s.k)); ++i) {
    Eigen::Matrix4d m;
    for (int r = 0; r < 4; ++r)
      for (int c = 0; c < 4; ++c) m(r, c) = results[i]->pose(r, c);
    Pose T = Pose::Identity();
    T.linear() = Eigen::Quaterniond(m.topLeftCorner<3, 3>()).normalized().toRotationMatrix();
    T.translation() = m.topRightCorner<3, 1>();
    hyps.push_back({T, static_cast<double>(results[i]->numVotes)});
  }
  state.counters["scene_points"] = static_cast<double>(s.cloud.size());
  state.counters["k"] = s.k;
  state.counters["detection_rate_percent"] = f.rate(s, hyps);
  state.counters["relative_scene_distance"] = relative_scene_distance;
  state.SetLabel(s.label + ", no ICP");
}
BENCHMARK(BM_Match_opencv)->Arg(0)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(1);
#endif

}  // namespace

BENCHMARK_MAIN();
