// The reconstruction benchmark's plan and work folder without running a phase: the scene list and
// its train / test split written out by hand, the parsers of shards, phases and parts, the presets'
// documented numbers, and the work folder's refusal, also of a bench.json as the program wrote it
// before the protocol moved into the library (resuming such a folder must keep working).
#include "binfuse/bench/recon_benchmark.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <functional>
#include <sstream>
#include <tuple>
#include <vector>

#include "binfuse/bench/recon_work_folder.h"
#include "binfuse/core/error.h"
#include "binfuse/io/json_util.h"
#include "test_support.h"

namespace binfuse::bench {
namespace {

ReconBenchmarkConfig paper_config() {
  ReconBenchmarkConfig c;
  const ReconPreset p = recon_preset("paper", "preset");
  c.image_scale = p.image_scale;
  c.fusion.grid.voxel_size_mm = p.voxel_size_mm;
  c.fusion.integration.truncation_mm = p.truncation_mm;
  c.fusion.integration.distance = p.sdf_distance;
  return c;
}

TEST(ReconBenchmark, ScenesAreFullBinsThenLowBinsAndTheFirstOfEachTypeTrain) {
  ReconBenchmarkConfig c;
  c.parts = {"Gear", "Zigzag"};
  c.full_bins = 3;
  c.low_bins = 2;
  c.train_per_bin = 1;
  const auto scenes = benchmark_scenes(c);
  ASSERT_EQ(scenes.size(), 10u);
  const std::vector<std::tuple<std::string, int, std::string, bool>> expected = {
      {"Gear", 1, "full", true},    {"Gear", 2, "full", false},   {"Gear", 3, "full", false},
      {"Gear", 4, "low", true},     {"Gear", 5, "low", false},    {"Zigzag", 1, "full", true},
      {"Zigzag", 2, "full", false}, {"Zigzag", 3, "full", false}, {"Zigzag", 4, "low", true},
      {"Zigzag", 5, "low", false}};
  for (size_t i = 0; i < scenes.size(); ++i) {
    EXPECT_EQ(scenes[i].part, std::get<0>(expected[i])) << i;
    EXPECT_EQ(scenes[i].number, std::get<1>(expected[i])) << i;
    EXPECT_EQ(scenes[i].bin, std::get<2>(expected[i])) << i;
    EXPECT_EQ(scenes[i].train, std::get<3>(expected[i])) << i;
  }
  EXPECT_EQ(scenes[3].id(), "Gear_Scene_4");
  EXPECT_EQ(scenes[3].dir("w/data"), std::filesystem::path("w/data/Gear/Scene_4"));
}

TEST(ReconBenchmark, DefaultsAreEveryPartAtThePapersScale) {
  const ReconBenchmarkConfig c;
  EXPECT_EQ(c.parts, sim::part_names());
  EXPECT_EQ(c.full_bins, 3);
  EXPECT_EQ(c.low_bins, 2);
  EXPECT_EQ(benchmark_scenes(c).size(), 5 * sim::part_names().size());
  const ReconPreset paper = recon_preset("paper", "preset"), quick = recon_preset("quick", "preset");
  EXPECT_DOUBLE_EQ(paper.image_scale, 1.0);
  EXPECT_DOUBLE_EQ(paper.voxel_size_mm, 0.5);
  EXPECT_DOUBLE_EQ(paper.truncation_mm, 1.5);
  EXPECT_DOUBLE_EQ(quick.image_scale, 0.25);
  EXPECT_DOUBLE_EQ(quick.voxel_size_mm, 1.5);
  EXPECT_DOUBLE_EQ(quick.truncation_mm, 4.5);
  // The paper preset fuses with the distance kept on the paper-scale train split (issue 13 item 5);
  // quick keeps SPEC §6's projective one, the FuseConfig default.
  EXPECT_EQ(paper.sdf_distance, fusion::SdfDistance::incidence);
  EXPECT_EQ(quick.sdf_distance, fusion::SdfDistance::projective);
  EXPECT_EQ(quick.sdf_distance, fusion::IntegrationConfig{}.distance);
  // The paper preset sweeps the grid docs/results.md was chosen on; quick keeps the default grid.
  EXPECT_EQ(paper.sweep_kappas, (std::vector<double>{5, 10, 20, 40}));
  EXPECT_EQ(paper.sweep_inlier_thresholds, (std::vector<double>{0.3, 0.4, 0.5, 0.6, 0.7}));
  EXPECT_EQ(quick.sweep_kappas, eval::default_sweep_kappas());
  EXPECT_EQ(quick.sweep_inlier_thresholds, eval::default_sweep_inlier_thresholds());
  EXPECT_THROW(recon_preset("huge", "preset"), Error);
}

TEST(ReconBenchmark, ParsersAcceptTheirSyntaxAndNameTheirFlagOtherwise) {
  EXPECT_EQ(shard_from_string("0/1", "--shard"), std::make_pair(0, 1));
  EXPECT_EQ(shard_from_string("3/4", "--shard"), std::make_pair(3, 4));
  for (const std::string bad : {"2/2", "1", "a/b", "0/0", "-1/2", "0/1x", "0 1"}) {
    try {
      shard_from_string(bad, "--shard");
      ADD_FAILURE() << bad;
    } catch (const Error& e) {
      EXPECT_EQ(e.where(), "--shard") << bad;
    }
  }
  EXPECT_EQ(recon_phases_from_string("all", "--phase"),
            (std::vector<ReconPhase>{ReconPhase::simulate, ReconPhase::train, ReconPhase::test, ReconPhase::report}));
  EXPECT_EQ(recon_phases_from_string("test", "--phase"), std::vector<ReconPhase>{ReconPhase::test});
  EXPECT_THROW(recon_phases_from_string("tests", "--phase"), Error);
  EXPECT_EQ(parts_from_string("all", "--parts"), sim::part_names());
  EXPECT_EQ(parts_from_string("Gear,Zigzag", "--parts"), (std::vector<std::string>{"Gear", "Zigzag"}));
  try {
    parts_from_string("Gear,Cog", "--parts Gear,Cog");
    ADD_FAILURE();
  } catch (const Error& e) {
    EXPECT_EQ(e.where(), "--parts Gear,Cog");
    EXPECT_NE(e.problem().find("'Cog'"), std::string::npos);
  }
}

TEST(ReconBenchmark, ValidateNamesTheField) {
  const auto where = [](auto change) {
    ReconBenchmarkConfig c = paper_config();
    change(c);
    try {
      c.validate();
    } catch (const Error& e) {
      return e.where();
    }
    return std::string("valid");
  };
  EXPECT_EQ(where([](ReconBenchmarkConfig&) {}), "valid");
  EXPECT_EQ(where([](ReconBenchmarkConfig& c) { c.full_bins = c.low_bins = 0; }), "full_bins / low_bins");
  EXPECT_EQ(where([](ReconBenchmarkConfig& c) { c.train_per_bin = 0; }), "train_per_bin");
  EXPECT_EQ(where([](ReconBenchmarkConfig& c) { c.jobs = 0; }), "jobs");
  EXPECT_EQ(where([](ReconBenchmarkConfig& c) { c.views_per_scene = -1; }), "views_per_scene");
  EXPECT_EQ(where([](ReconBenchmarkConfig& c) { c.shard_index = 2; c.shard_count = 2; }), "shard_index / shard_count");
  EXPECT_EQ(where([](ReconBenchmarkConfig& c) { c.parts = {"Cog"}; }), "parts");
  EXPECT_EQ(where([](ReconBenchmarkConfig& c) { c.fusion.grid.voxel_size_mm = 0; }), "voxel_size_mm");
  // The train sweep's grid (checked only when the train phase sweeps).
  EXPECT_EQ(where([](ReconBenchmarkConfig& c) { c.sweep_kappas = {5, -1}; }), "GateSweepConfig::kappas");
  EXPECT_EQ(where([](ReconBenchmarkConfig& c) { c.sweep_sigma_thresholds_mm = {0}; }), "GateSweepConfig::sigma_thresholds_mm");
  EXPECT_EQ(where([](ReconBenchmarkConfig& c) { c.sweep_inlier_thresholds = {1.0}; }), "GateSweepConfig::inlier_thresholds");
  EXPECT_EQ(where([](ReconBenchmarkConfig& c) { c.sweep_kappas = {}; }), "GateSweepConfig");
  EXPECT_EQ(where([](ReconBenchmarkConfig& c) { c.sweep_kappas = {}, c.sweep = false; }), "valid");
  EXPECT_EQ(where([](ReconBenchmarkConfig& c) { c.sweep_inlier_thresholds = {0.3, 0.4, 0.5, 0.6, 0.7}, c.sweep_kappas = {5, 10, 20, 40}; }), "valid");
  // F5 (docs/reliability.md): the image scale and a train split larger than a bin type.
  for (const double scale : {0.0, -0.5, 3.0, std::nan("")})
    EXPECT_EQ(where([scale](ReconBenchmarkConfig& c) { c.image_scale = scale; }), "image_scale") << scale;
  EXPECT_EQ(where([](ReconBenchmarkConfig& c) { c.image_scale = 0.25; }), "valid");
  EXPECT_EQ(where([](ReconBenchmarkConfig& c) { c.train_per_bin = 5; }), "train_per_bin");  // 3 full, 2 low
  EXPECT_EQ(where([](ReconBenchmarkConfig& c) { c.train_per_bin = 3; }), "train_per_bin");  // more than the 2 low
  EXPECT_EQ(where([](ReconBenchmarkConfig& c) { c.train_per_bin = 2; }), "valid");
  // A bin type that is not simulated does not bound the split.
  EXPECT_EQ(where([](ReconBenchmarkConfig& c) { c.low_bins = 0, c.train_per_bin = 3; }), "valid");
  EXPECT_EQ(where([](ReconBenchmarkConfig& c) { c.full_bins = 0, c.train_per_bin = 2; }), "valid");
  EXPECT_EQ(where([](ReconBenchmarkConfig& c) { c.full_bins = 0, c.train_per_bin = 3; }), "train_per_bin");
}

// F5: an invalid configuration is refused before the work folder is touched; it used to be recorded
// in <work>/bench.json, which then refused the good configuration.
TEST(ReconBenchmark, AnInvalidConfigurationLeavesTheWorkFolderAlone) {
  test::TempDir tmp;
  for (const auto& change : std::vector<std::function<void(ReconBenchmarkConfig&)>>{
           [](ReconBenchmarkConfig& c) { c.image_scale = 0.0; }, [](ReconBenchmarkConfig& c) { c.image_scale = 3.0; },
           [](ReconBenchmarkConfig& c) { c.train_per_bin = 5; }}) {
    ReconBenchmarkConfig c = paper_config();
    c.work_dir = tmp / "work";
    c.out_dir = tmp / "out";
    change(c);
    std::ostringstream log, warnings;
    EXPECT_THROW(run_recon_benchmark(c, {ReconPhase::report}, log, warnings), Error);
    EXPECT_FALSE(std::filesystem::exists(tmp / "work"));
    EXPECT_FALSE(std::filesystem::exists(tmp / "out"));
  }
  // The good configuration is then recorded in that folder and accepted.
  ReconBenchmarkConfig c = paper_config();
  c.work_dir = tmp / "work";
  EXPECT_NO_THROW(check_work_folder(c));
  EXPECT_EQ(io::read_json_file(tmp / "work" / "bench.json")["scale"].get<double>(), 1.0);
}

// bench.json of the paper-scale defaults, byte for byte as `binfuse bench-recon` wrote it before
// issue 14 (out/bench-recon of the long benchmark run), when the paper preset still fused with the
// projective distance.
constexpr const char* kOldBenchJson = R"({
  "full_bins": 3,
  "low_bins": 2,
  "parts": [
    "Zigzag",
    "Chrome_screw",
    "Gear",
    "Eye_bolt",
    "Tube_fitting",
    "DIN_connector",
    "DSub_connector"
  ],
  "preset": "paper",
  "scale": 1.0,
  "sdf_distance": "projective",
  "seed": 7000,
  "train_per_bin": 1,
  "truncation_mm": 1.5,
  "views": 0,
  "voxel_size_mm": 0.5
})";

TEST(ReconWorkFolder, AFolderOfTheOldProgramResumesAndAnotherConfigurationIsRefused) {
  test::TempDir dir;
  ReconBenchmarkConfig c = paper_config();
  c.work_dir = dir.path() / "work";
  std::filesystem::create_directories(c.work_dir);
  { std::ofstream(c.work_dir / "bench.json") << kOldBenchJson; }
  // The paper preset's distance is now incidence: the old folder resumes only with --sdf-distance
  // projective, and the refusal names the field.
  try {
    check_work_folder(c);
    ADD_FAILURE() << "a projective folder was resumed with the incidence distance";
  } catch (const Error& e) {
    EXPECT_NE(e.problem().find(R"(sdf_distance "projective" (this run: "incidence"))"), std::string::npos) << e.what();
  }
  c.fusion.integration.distance = fusion::SdfDistance::projective;
  EXPECT_NO_THROW(check_work_folder(c));
  c.preset = "quick";  // only the values it fills count
  EXPECT_NO_THROW(check_work_folder(c));
  c.fusion.grid.voxel_size_mm = 1.0;
  c.seed = 1;
  try {
    check_work_folder(c);
    ADD_FAILURE() << "another configuration was accepted";
  } catch (const Error& e) {
    EXPECT_NE(e.problem().find("another configuration"), std::string::npos) << e.what();
    EXPECT_NE(e.problem().find("seed 7000 (this run: 1)"), std::string::npos) << e.what();
    EXPECT_NE(e.problem().find("voxel_size_mm 0.5 (this run: 1.0)"), std::string::npos) << e.what();
    EXPECT_EQ(e.where(), (c.work_dir / "bench.json").string());
  }
}

// The tau floor changes every PSDF result: a folder made with one is not resumed without it, nor
// with another, nor a folder made without it with one; a folder of the old program (no key) still
// resumes without it.
TEST(ReconWorkFolder, ATauFloorIsPartOfTheConfiguration) {
  test::TempDir dir;
  ReconBenchmarkConfig c = paper_config();
  c.work_dir = dir.path() / "work";
  std::filesystem::create_directories(c.work_dir);
  { std::ofstream(c.work_dir / "bench.json") << kOldBenchJson; }
  c.fusion.integration.distance = fusion::SdfDistance::projective;
  EXPECT_NO_THROW(check_work_folder(c));
  auto refusal = [&c] {
    try {
      check_work_folder(c);
    } catch (const Error& e) {
      return e.problem();
    }
    return std::string("accepted");
  };
  c.fusion.psdf.min_tau_mm = 0.2;
  EXPECT_NE(refusal().find("min_tau_mm unset (this run: 0.2)"), std::string::npos) << refusal();
  std::filesystem::remove_all(c.work_dir);
  EXPECT_NO_THROW(check_work_folder(c));  // a new folder records it
  EXPECT_EQ(io::read_json_file(c.work_dir / "bench.json")["min_tau_mm"].get<double>(), 0.2);
  EXPECT_NO_THROW(check_work_folder(c));
  c.fusion.psdf.min_tau_mm = 0.3;
  EXPECT_NE(refusal().find("min_tau_mm 0.2 (this run: 0.3)"), std::string::npos) << refusal();
  c.fusion.psdf.min_tau_mm = 0.0;
  EXPECT_NE(refusal().find("min_tau_mm 0.2 (this run: unset)"), std::string::npos) << refusal();
}

TEST(ReconWorkFolder, ANewFolderRecordsTheConfiguration) {
  test::TempDir dir;
  ReconBenchmarkConfig c = paper_config();
  c.work_dir = dir.path() / "new" / "work";
  check_work_folder(c);
  nlohmann::json expected = nlohmann::json::parse(kOldBenchJson);
  expected["sdf_distance"] = "incidence";
  EXPECT_EQ(io::read_json_file(c.work_dir / "bench.json"), expected);
  nlohmann::json without_seed = expected;
  without_seed.erase("seed");
  io::write_json_file(c.work_dir / "bench.json", without_seed, 2);
  try {
    check_work_folder(c);
    ADD_FAILURE() << "a bench.json without the seed was accepted";
  } catch (const Error& e) {
    EXPECT_NE(e.problem().find("seed unset (this run: 7000)"), std::string::npos) << e.what();
  }
}

TEST(ReconWorkFolder, PhaseSecondsAddUpOverResumedRuns) {
  test::TempDir tmp;
  ReconBenchmarkConfig c;
  c.work_dir = tmp / "work";
  record_phase_seconds(c, "simulate", 1.5);
  record_phase_seconds(c, "test", 10.0);
  record_phase_seconds(c, "simulate", 2.25);  // resumed after a kill
  const nlohmann::json j = io::read_json_file(tmp / "work" / "phase_seconds.json");
  EXPECT_DOUBLE_EQ(j["simulate"]["seconds"].get<double>(), 3.75);
  EXPECT_EQ(j["simulate"]["runs"], 2);
  EXPECT_DOUBLE_EQ(j["test"]["seconds"].get<double>(), 10.0);
  EXPECT_FALSE(j.contains("train"));
}

}  // namespace
}  // namespace binfuse::bench
