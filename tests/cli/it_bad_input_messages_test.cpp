// The bad-input catalogue's findings F7, F12 and F14 (docs/reliability.md) end to end: raw library
// messages replaced by ones that name the path and what to do, misleading messages corrected, and
// output paths checked before the work. On a ROBI-layout depth scene written here by hand.
#include <gtest/gtest.h>

#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <string>
#include <utility>
#include <vector>

#include "cli_runner.h"
#include "ensenso_eighth_scale.h"
#include "test_support.h"

namespace {

namespace fs = std::filesystem;
using binfuse::test::run_binfuse;
using binfuse::test::write_ensenso_eighth_scale_cameras;
using binfuse::test::write_text;

class CliMessages : public ::testing::Test {
 protected:
  void SetUp() override {
    write_ensenso_eighth_scale_cameras(dir_);
    write_text(scene() / "Ensenso/list.txt", "view_0\n");
    fs::create_directories(scene() / "Ensenso/Depth");
    cv::imwrite((scene() / "Ensenso/Depth/DEPTH_view_0.png").string(), cv::Mat_<uint16_t>(128, 160, uint16_t{14400}));
    write_text(scene() / "Ensenso/Depth/DEPTH_view_0.json", "{\"cam_pose\": [1,0,0,0, 0,-1,0,0, 0,0,-1,450, 0,0,0,1]}");
    write_text(dir_ / "file", "a file, not a folder");
    write_text(dir_ / "frames.json", "{}");
  }
  fs::path scene() const { return dir_ / "Obj/Scene_1"; }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  // The run printed one error line and nothing before it (no work was done first).
  static void expect_only_the_error(const binfuse::test::CliResult& r, const std::string& error) {
    EXPECT_EQ(r.status, 2) << r.output;
    EXPECT_EQ(r.output.rfind("error: " + error, 0), 0u) << r.output;
    EXPECT_EQ(r.output.find('\n'), r.output.size() - 1) << r.output;
    EXPECT_EQ(r.output.find("filesystem error"), std::string::npos) << r.output;
    EXPECT_EQ(r.output.find("basic_filebuf"), std::string::npos) << r.output;
  }
  binfuse::test::TempDir tmp_;
  fs::path dir_ = tmp_.path();
};

// F7: a folder given as a file, and output folders that cannot be created.
TEST_F(CliMessages, FoldersInTheWayAreNamedWithWhatToDo) {
  const std::string s = scene().string();
  const std::string grid = " --voxel-mm 4 --truncation-mm 12";
  expect_only_the_error(run_binfuse("fuse " + s + grid + " --config " + dir_.string() + " --out " + path("m.ply")),
                        dir_.string() + ": the --config file is a folder, not a file (give the path of a file)");
  // Library folders that the commands create themselves (the CLI's last resort names the path).
  expect_only_the_error(run_binfuse("uncertainty " + s + " --out " + path("file")),
                        path("file") + ": the output folder is a file, not a folder (give the path of a folder");
  const auto proc = run_binfuse("fuse " + s + grid + " --out /proc/binfuse_x/y/m.ply");
  EXPECT_EQ(proc.status, 2) << proc.output;
  EXPECT_NE(proc.output.find("error: /proc/binfuse_x/y: cannot create the output folder: No such file or directory "
                             "(choose a folder on a writable disk"),
            std::string::npos)
      << proc.output;
  EXPECT_EQ(proc.output.find("filesystem error"), std::string::npos) << proc.output;
  expect_only_the_error(
      run_binfuse("bench-recon --work " + path("file") + " --phase report --out " + path("docs")),
      "--work " + path("file") + ": the output folder is a file, not a folder");
  expect_only_the_error(run_binfuse("bench-recon --work " + path("file") + "/w --phase report --out " + path("docs")),
                        "--work " + path("file") + "/w: cannot create the output folder: " + path("file") +
                            " is a file, not a folder (give a path whose folders are folders");
  const auto nbv = run_binfuse("bench-nbv --data " + dir_.string() + " --scenes Obj/Scene_1 --work " + path("file") +
                               " --out-json " + path("n.json"));
  EXPECT_EQ(nbv.status, 2) << nbv.output;
  EXPECT_NE(nbv.output.find("error: " + path("file") + ": the output folder is a file, not a folder"), std::string::npos)
      << nbv.output;
  expect_only_the_error(run_binfuse("eval " + s + " --methods tsdf" + grid + " --mesh-dir " + path("file")),
                        "--mesh-dir " + path("file") + ": the output folder is a file, not a folder");
  EXPECT_FALSE(fs::exists(path("m.ply")));
  EXPECT_FALSE(fs::exists(path("n.json")));
}

// F12: a manifest where a scene folder is expected, and a manifest camera with fx < 0.
TEST_F(CliMessages, AManifestIsNamedAsAFileAndItsCameraInItsOwnTerms) {
  for (const std::string& command : {std::string("uncertainty ") + path("frames.json") + " --out " + path("u"),
                                     std::string("eval ") + path("frames.json") + " --mesh " + path("m.ply"),
                                     std::string("nbv ") + path("frames.json") + " --budget 2 --out " + path("p.json")})
    expect_only_the_error(run_binfuse(command),
                          path("frames.json") + ": is a file (a frame manifest?), not a ROBI scene folder (this command "
                                                "needs a ROBI scene folder <root>/<Object>/Scene_<n>; a frame manifest is "
                                                "read by binfuse info and binfuse fuse");
  write_text(dir_ / "fx.json",
             "{\"camera\": {\"width\": 160, \"height\": 128, \"fx\": -135, \"fy\": 135, \"cx\": 80, \"cy\": 64},"
             " \"depth_scale_mm_per_unit\": 1, \"frames\": []}");
  const auto fx = run_binfuse("info " + path("fx.json"));
  EXPECT_EQ(fx.status, 2) << fx.output;
  EXPECT_NE(fx.output.find("(camera): fx must be positive (it is -135) (give the focal length fx in pixels, > 0, in "
                           "the manifest's \"camera\" object)"),
            std::string::npos)
      << fx.output;
  // <root>/cam without Ensenso_LEFT.yml but with the other two: the missing file is named.
  fs::remove(dir_ / "cam/Ensenso_LEFT.yml");
  expect_only_the_error(run_binfuse("uncertainty " + scene().string() + " --out " + path("u")),
                        path("cam/Ensenso_LEFT.yml") +
                            ": Ensenso_LEFT.yml is missing, though Ensenso_RIGHT.yml and Ensenso_DEPTH.yml are there");
  EXPECT_FALSE(fs::exists(path("u")));
}

// F14: the output paths of eval and report are checked before the work. The scene has no ground
// truth, so an evaluation that ran first would fail with another message; the report's results
// folder is empty, so a report that was built first would say so on stdout.
TEST_F(CliMessages, OutputPathsAreCheckedBeforeTheWork) {
  const std::string grid = " --voxel-mm 4 --truncation-mm 12";
  for (const std::string& json : {path("file") + "/e.json", dir_.string()})
    expect_only_the_error(run_binfuse("eval " + scene().string() + " --methods tsdf" + grid + " --json " + json),
                          "--json " + json + ": ");
  fs::create_directories(dir_ / "results");
  expect_only_the_error(run_binfuse("report " + path("results") + " --out " + path("file") + "/r.html"),
                        "--out " + path("file") + "/r.html: cannot create the output folder: " + path("file") +
                            " is a file, not a folder");
  fs::create_directories(dir_ / "r.html");
  expect_only_the_error(run_binfuse("report " + path("results") + " --out " + path("r.html")),
                        "--out " + path("r.html") + ": the output path is a folder");
  expect_only_the_error(
      run_binfuse("bench-detect --data " + path("no_data") + " --scenes all --out-json " + path("file") + "/t.json"),
      "--out-json " + path("file") + "/t.json: ");
  expect_only_the_error(run_binfuse("bench-detect --data " + path("no_data") + " --scenes all --out-json " +
                                    path("t.json") + " --cache-dir " + path("file")),
                        "--cache-dir " + path("file") + ": the output folder is a file, not a folder");
  EXPECT_FALSE(fs::exists(path("t.json")));
  EXPECT_TRUE(fs::is_empty(dir_ / "results"));
}

// F10: the messages of confidence, train-inlier-model and the fusion commands name the flag the user
// typed, not the library's field (window_size_px, mlm_sigma, shift_margin_px, cost curve pixel,
// shift range, depth_min_mm / depth_max_mm). Each is the only line printed.
TEST_F(CliMessages, ConfidenceAndFusionMessagesNameTheFlag) {
  cv::Mat_<uint8_t> grey(60, 100);
  cv::randu(grey, 0, 256);
  cv::imwrite(path("L.png"), grey);
  cv::imwrite(path("R.png"), grey);
  cv::imwrite(path("D.png"), cv::Mat_<uint16_t>(60, 100, uint16_t{20}));
  const std::string pair = "confidence --left " + path("L.png") + " --right " + path("R.png") + " --disparity " +
                           path("D.png") + " --disparity-scale 0.25 --out " + path("c.tiff");
  const std::vector<std::pair<std::string, std::string>> confidence = {
      {" --window 6", "--window: window size 6 px is not an odd number in 3..101"},
      {" --window 1001", "--window: window size 1001 px is not an odd number in 3..101"},
      {" --window 81", "--window: window size 81 px is larger than the image (100x60)"},
      {" --sigma 0", "--sigma: MLM sigma 0.000000 is outside 0.01..100 (use a sigma in cost units, e.g. 0.2"},
      {" --shift-margin -5", "--shift-margin: shift margin must be in 0..1024 px"},
      {" --cost-curve 9999,1", "--cost-curve: pixel (9999, 1) is outside the 100x60 image"},
      {" --shift-sign 5", "--shift-sign: shift sign must be +1 or -1"},
      {" --min-shift 9 --max-shift 3",
       "--min-shift/--max-shift: the shift range [9, 3] is empty (give --min-shift <= --max-shift"},
      {" --min-shift 0 --max-shift 100000", "--min-shift/--max-shift: shift range is wider than 4096 shifts (narrow"},
  };
  for (const auto& [flags, error] : confidence) {
    const auto r = run_binfuse(pair + flags);
    expect_only_the_error(r, error);
    for (const char* field : {"window_size_px", "mlm_sigma", "shift_margin_px", "cost curve pixel", "shift_sign"})
      EXPECT_EQ(r.output.find(field), std::string::npos) << flags << ": " << r.output;
  }
  expect_only_the_error(run_binfuse(pair.substr(0, pair.find(" --disparity-scale")) + " --disparity-scale 0 --out " +
                                    path("c.tiff")),
                        "--disparity-scale: disparity scale must be positive");
  EXPECT_FALSE(fs::exists(path("c.tiff")));
  // train-inlier-model takes the same flags, here on a Middlebury-like folder of the pair.
  fs::create_directories(dir_ / "mb");
  for (const auto& [from, to] : std::vector<std::pair<std::string, std::string>>{
           {"L.png", "mb/im2.png"}, {"R.png", "mb/im6.png"}, {"D.png", "mb/disp2.png"}})
    fs::copy_file(dir_ / from, dir_ / to);
  for (const auto& [flags, error] : std::vector<std::pair<std::string, std::string>>{
           {" --window 6", "--window: window size 6 px is not an odd number in 3..101"},
           {" --sigma 0", "--sigma: MLM sigma 0.000000 is outside 0.01..100"},
           {" --shift-margin -5", "--shift-margin: shift margin must be in 0..1024 px"}})
    expect_only_the_error(run_binfuse("train-inlier-model " + path("mb") + flags + " --out " + path("m.json")), error);
  EXPECT_FALSE(fs::exists(path("m.json")));
  // The depth range of the fusion flags, given as flags or in fuse's --config.
  const std::string range = "--depth-min-mm / --depth-max-mm: the depth range must satisfy 0 <= minimum < maximum (it is ";
  const std::string grid = " --voxel-mm 4 --truncation-mm 12";
  write_text(dir_ / "range.json", "{\"depth_min_mm\": -1}");
  for (const std::string& args :
       {"fuse " + scene().string() + grid + " --depth-min-mm 500 --depth-max-mm 100 --out " + path("m.ply"),
        "fuse " + scene().string() + grid + " --depth-min-mm -1 --out " + path("m.ply"),
        "fuse " + scene().string() + grid + " --config " + path("range.json") + " --out " + path("m.ply"),
        "eval " + scene().string() + " --methods tsdf" + grid + " --depth-min-mm -1",
        "nbv " + scene().string() + grid + " --depth-min-mm -1 --out " + path("plan.json")})
    expect_only_the_error(run_binfuse(args), range);
  // The values given are in the text.
  expect_only_the_error(run_binfuse("fuse " + scene().string() + grid + " --depth-min-mm 500 --depth-max-mm 100 --out " +
                                    path("m.ply")),
                        range + "500 to 100 mm)");
  EXPECT_FALSE(fs::exists(path("m.ply")));
}

// The run failed with exit status 2 and the only error line, `error: <error>...`, names none of
// `fields` (the library's names of the settings the user gave as flags).
void expect_the_error_without_fields(const binfuse::test::CliResult& r, const std::string& error,
                                     const std::vector<std::string>& fields, const std::string& args) {
  EXPECT_EQ(r.status, 2) << args << ": " << r.output;
  const size_t at = r.output.find("error: ");
  ASSERT_NE(at, std::string::npos) << args << ": " << r.output;
  const std::string line = r.output.substr(at, r.output.find('\n', at) - at);
  EXPECT_EQ(line.rfind("error: " + error, 0), 0u) << args << ": " << line;
  EXPECT_EQ(r.output.find("error: ", at + 1), std::string::npos) << args << ": " << r.output;
  for (const std::string& field : fields) EXPECT_EQ(line.find(field), std::string::npos) << args << ": " << line;
}

// F10: the messages of detect, eval, train-inlier-model, train-match-model, simulate, bench-detect
// and bench-nbv name the flag the user typed, not the library's field or config path (PPF
// config.crop_box, scale_to_mm, <model>.stl.sampling_ratio, inlier_distance_mm, match model bin_deg,
// InlierTrainingConfig::middlebury_max_shift, matcher mode, oracle_tolerance_mm, ...), and the
// settings are checked before any input is read (the inputs here need not be valid, apart from the
// scene --model-scale and train-inlier-model's inputs reach).
TEST_F(CliMessages, DetectionTrainingAndBenchmarkMessagesNameTheFlag) {
  write_text(dir_ / "part.ply",
             "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\n"
             "element face 4\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n40 0 0\n0 30 0\n0 0 20\n"
             "3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n");
  write_text(dir_ / "cloud.ply", "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
                                 "property float z\nend_header\n0 0 0\n100 0 0\n0 100 0\n");
  const std::vector<std::string> ppf_fields = {"PPF config", "crop_box", "sampling_ratio", "reference_point_step",
                                               "scale_to_mm", "max_pair_table_mb"};
  const std::string detect = "detect --model " + path("part.ply") + " --out " + path("d.json") + " --scene ";
  const std::vector<std::pair<std::string, std::string>> detect_cases = {
      {" --crop 1,1,1,0,0,0", "--crop: the crop box is empty (min > max) (give min <= max on every axis)"},
      {" --viewpoint nan,0,0", "--viewpoint: the viewpoint must be finite"},
      {" --sampling-ratio 0", "--sampling-ratio: the PPF sampling ratio tau_d / d must be in [0.005, 0.5]"},
      {" --sampling-ratio 2", "--sampling-ratio: the PPF sampling ratio tau_d / d must be in [0.005, 0.5]"},
      {" --max-pair-table-mb 0", "--max-pair-table-mb: the pair table's memory limit must be a positive number of MB"},
      {" --max-pair-table-mb nan", "--max-pair-table-mb: the pair table's memory limit must be a positive number of MB"},
      {" --reference-step 0", "--reference-step: the reference point step must be >= 1"},
      {" --reference-step -1", "--reference-step: the reference point step must be >= 1"},
      {" --model-scale 0", "--model-scale: the model scale must be positive (use 1 for mm, 1000 for a model in metres)"},
      {" --model-scale nan", "--model-scale: the model scale must be positive"},
  };
  for (const std::string& scene_arg : {path("cloud.ply"), scene().string()})
    for (const auto& [flags, error] : detect_cases)
      if (scene_arg == path("cloud.ply") || flags.find("--viewpoint") == std::string::npos)
        expect_the_error_without_fields(run_binfuse(detect + scene_arg + flags), error, ppf_fields, scene_arg + flags);
  // The same settings are refused before the model or the scene is read: with neither on disk.
  const std::string detect_nothing =
      "detect --model " + path("missing.ply") + " --out " + path("d.json") + " --scene " + path("missing_cloud.ply");
  for (const auto& [flags, error] : detect_cases)
    if (flags.find("--model-scale") == std::string::npos)
      expect_the_error_without_fields(run_binfuse(detect_nothing + flags), error, ppf_fields, "missing inputs" + flags);
  // A --sampling-ratio inside the range the message names but finer than the ICP's default (0.01)
  // takes the ICP's along; it was refused as PPF config.model.icp_sampling_ratio, which no flag sets.
  // A needle (100 x 2 x 2 mm) has few samples at 0.005 (tau_d = 0.5 mm): it trains.
  write_text(dir_ / "needle.ply",
             "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\n"
             "element face 4\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n100 0 0\n0 2 0\n0 0 2\n"
             "3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n");
  const std::string detect_needle = "detect --model " + path("needle.ply") + " --out " + path("d.json") + " --scene ";
  const auto fine = run_binfuse(detect_needle + path("cloud.ply") + " --sampling-ratio 0.005");
  EXPECT_EQ(fine.output.find("icp_sampling_ratio"), std::string::npos) << fine.output;
  EXPECT_EQ(fine.status, 0) << fine.output;
  fs::remove(path("d.json"));
  // The compact part at 0.005 has 38 795 samples, whose pair table (24 GB) was built until the
  // process was killed for memory: refused before, naming the flag and a ratio that fits.
  const auto dense = run_binfuse(detect + path("cloud.ply") + " --sampling-ratio 0.005");
  EXPECT_EQ(dense.status, 2) << dense.output;
  EXPECT_NE(dense.output.find("--sampling-ratio: the model "), std::string::npos) << dense.output;
  EXPECT_NE(dense.output.find("above the limit of 4096 MB"), std::string::npos) << dense.output;
  EXPECT_NE(dense.output.find("use a sampling ratio of at least 0.0"), std::string::npos) << dense.output;
  EXPECT_EQ(dense.output.find("PPF config"), std::string::npos) << dense.output;
  EXPECT_FALSE(fs::exists(path("d.json")));
  // The limit is the user's: at the default ratio (0.05: a few hundred samples, about 1 MB of pairs)
  // a 0.01 MB limit refuses the model and names a coarser ratio whose own samples fit it.
  const auto tight = run_binfuse(detect + path("cloud.ply") + " --max-pair-table-mb 0.01");
  EXPECT_EQ(tight.status, 2) << tight.output;
  EXPECT_NE(tight.output.find("--sampling-ratio: the model "), std::string::npos) << tight.output;
  EXPECT_NE(tight.output.find("above the limit of 0.01 MB"), std::string::npos) << tight.output;
  EXPECT_NE(tight.output.find("use a sampling ratio of at least 0."), std::string::npos) << tight.output;
  EXPECT_FALSE(fs::exists(path("d.json")));
  // A folder that is no ROBI scene is named as such, not as a ROBI scene folder given a viewpoint.
  fs::create_directories(dir_ / "not_robi");
  const auto not_robi = run_binfuse(detect + path("not_robi") + " --viewpoint 0,0,500");
  EXPECT_EQ(not_robi.status, 2) << not_robi.output;
  EXPECT_EQ(not_robi.output.find("cannot be given with a ROBI scene folder"), std::string::npos) << not_robi.output;
  // A ROBI view's normals point to its camera centre: --viewpoint with a scene folder was dropped
  // without a word; it is refused before the scene is read (the model is not read either).
  expect_only_the_error(run_binfuse(detect_nothing.substr(0, detect_nothing.find(" --scene ")) + " --scene " +
                                    scene().string() + " --viewpoint 0,0,500"),
                        "--viewpoint: a viewpoint cannot be given with a ROBI scene folder: the view's estimated "
                        "normals point to its camera centre, taken from the view's pose (leave the viewpoint out for "
                        "a ROBI scene folder, or give it with a PLY cloud of the view)");
  expect_only_the_error(run_binfuse(detect + scene().string() + " --viewpoint 0,0,500"),
                        "--viewpoint: a viewpoint cannot be given with a ROBI scene folder: the view's estimated "
                        "normals point to its camera centre, taken from the view's pose (leave the viewpoint out for "
                        "a ROBI scene folder, or give it with a PLY cloud of the view)");
  EXPECT_FALSE(fs::exists(path("d.json")));

  // eval: checked before the scene is read (it has no ground truth, which was reported first).
  const std::string eval = "eval " + scene().string() + " --methods tsdf --voxel-mm 4 --truncation-mm 12";
  for (const auto& [flags, error] : std::vector<std::pair<std::string, std::string>>{
           {" --inlier-distance-mm 0", "--inlier-distance-mm: the inlier distance must be a positive number of mm (use 2"},
           {" --inlier-distance-mm -2", "--inlier-distance-mm: the inlier distance must be a positive number of mm"},
           {" --sample-spacing-mm 0", "--sample-spacing-mm: the truth sample spacing must be a positive number of mm, "
                                      "got 0.000000 (use 0.25 (SPEC §9)"},
           {" --sample-spacing-mm -1", "--sample-spacing-mm: the truth sample spacing must be a positive number of mm"}})
    expect_the_error_without_fields(run_binfuse(eval + flags), error, {"inlier_distance_mm", "sample_spacing_mm"},
                                    flags);

  // train-inlier-model: the settings, and inputs without ground truth (after a warning per input).
  const std::string inlier = "train-inlier-model " + scene().string() + " --out " + path("t.json");
  for (const auto& [flags, error] : std::vector<std::pair<std::string, std::string>>{
           {" --middlebury-max-shift -1", "--middlebury-max-shift: the Middlebury shift range [0, -1] is unusable"},
           {" --middlebury-max-shift 0", "--middlebury-max-shift: the Middlebury shift range [0, 0] is unusable"},
           {" --bins 0", "--bins: histogram bins must be in 2..4096"},
           {" --inlier-threshold-px 0", "--inlier-threshold-px: inlier threshold must be positive"},
           {"", "inputs: no view with ground truth among the inputs (pass scenes with GT_Depth_Raw"}})
    expect_the_error_without_fields(run_binfuse(inlier + flags), error,
                                    {"InlierTrainingConfig", "inlier_threshold_px"}, flags);
  EXPECT_FALSE(fs::exists(path("t.json")));

  // train-match-model.
  const std::string match = "train-match-model " + scene().string() + " --out " + path("mm.json");
  for (const auto& [flags, error] : std::vector<std::pair<std::string, std::string>>{
           {" --pixel-stride 0", "--pixel-stride: the pixel stride must be 1..64 (use e.g. 4)"},
           {" --view-stride 0", "--view-stride: the view stride must be >= 1"},
           {" --bin-deg 0", "--bin-deg: the angle bin must be in [1, 90] degrees"},
           {" --bin-deg 200", "--bin-deg: the angle bin must be in [1, 90] degrees"},
           {" --bin-deg nan", "--bin-deg: the angle bin must be in [1, 90] degrees"},
           {" --good-tolerance-mm -1", "--good-tolerance-mm: the good-match tolerance must be > 0 mm"}})
    expect_the_error_without_fields(run_binfuse(match + flags), error,
                                    {"match model", "pixel_stride", "view_stride", "bin_deg", "good_tolerance_mm"}, flags);
  EXPECT_FALSE(fs::exists(path("mm.json")));

  // simulate, before the dataset folder is made.
  expect_the_error_without_fields(run_binfuse("simulate --out " + path("sim") + " --matcher bm"),
                                  "--matcher: unknown matcher mode 'bm' (use sgbm, hh or 3way)", {"error: matcher"},
                                  "--matcher bm");
  EXPECT_FALSE(fs::exists(path("sim")));

  // bench-detect and bench-nbv, before the data folder (which does not exist) is looked at.
  const std::string bench_detect = "bench-detect --data " + path("no_data") + " --scenes all --out-json " +
                                   path("t2.json") + " --cache-dir " + path("models");
  for (const auto& [flags, error] : std::vector<std::pair<std::string, std::string>>{
           {" --inputs mesh", "--inputs: unknown detection input 'mesh' (use some of single-view, tsdf"},
           {" --inputs ''", "--inputs: no detection input given"},
           {" --floor-margin-mm -1", "--floor-margin-mm: the floor margin must be >= 0 mm"},
           {" --floor-margin-mm nan", "--floor-margin-mm: the floor margin must be >= 0 mm"},
           {" --reference-step 0", "--reference-step: the reference point step must be >= 1"},
           {" --sampling-ratio 0.6", "--sampling-ratio: the PPF sampling ratio tau_d / d must be in [0.005, 0.5]"},
           {" --sampling-ratio nan", "--sampling-ratio: the PPF sampling ratio tau_d / d must be in [0.005, 0.5]"},
           {" --max-pair-table-mb 0", "--max-pair-table-mb: the pair table's memory limit must be a positive number of MB"}})
    expect_the_error_without_fields(run_binfuse(bench_detect + flags), error,
                                    {"DetectionBenchmarkConfig", "floor_margin_mm", "reference_point_step",
                                     "sampling_ratio", "max_pair_table_mb"},
                                    flags);
  const std::string bench_nbv =
      "bench-nbv --data " + path("no_data") + " --work " + path("w") + " --out-json " + path("nbv.json");
  for (const auto& [flags, error] : std::vector<std::pair<std::string, std::string>>{
           {" --checkpoints 3,2", "--checkpoints: checkpoints must be an increasing list of view counts >= 1"},
           {" --checkpoints 0", "--checkpoints: checkpoints must be an increasing list of view counts >= 1"},
           {" --oracle-tolerance-mm -1", "--oracle-tolerance-mm: the oracle tolerance must be > 0 mm (use e.g. 1)"},
           {" --oracle-tolerance-mm nan", "--oracle-tolerance-mm: the oracle tolerance must be > 0 mm"},
           {" --ray-stride-px 0", "--ray-stride-px: the candidate ray stride must be 1..256 pixels"}})
    expect_the_error_without_fields(run_binfuse(bench_nbv + flags), error,
                                    {"error: checkpoints", "oracle_tolerance_mm", "ray_stride_px"}, flags);
  EXPECT_FALSE(fs::exists(path("t2.json")));
  EXPECT_FALSE(fs::exists(path("nbv.json")));
  EXPECT_FALSE(fs::exists(path("w")));
}

// F10: the memory budget's fix text named the fields (use a larger voxel_size_mm, raise
// max_memory_mb); it names the flags, also when the budget comes from --config. A fix text that
// lists the config keys (an unknown key in --config) keeps them.
TEST_F(CliMessages, TheMemoryBudgetsFixNamesTheFlags) {
  const std::string error =
      "--max-memory-mb: fusing this view would take the volume to 1.9 MB (0 + 490 new blocks of 4140 bytes at 4 mm "
      "voxels), over the memory budget of 0.0 MB (use a larger --voxel-mm (a surface's memory grows with 1 / voxel^2), "
      "raise --max-memory-mb, or fuse fewer views)";
  const std::string fuse = "fuse " + scene().string() + " --voxel-mm 4 --truncation-mm 12 --out " + path("m.ply");
  write_text(dir_ / "budget.json", "{\"max_memory_mb\": 0.001}");
  for (const std::string& args : {fuse + " --max-memory-mb 0.001", fuse + " --config " + path("budget.json")})
    expect_the_error_without_fields(run_binfuse(args), error, {"voxel_size_mm", "max_memory_mb"}, args);
  EXPECT_FALSE(fs::exists(path("m.ply")));
  write_text(dir_ / "unknown.json", "{\"voxel\": 4}");
  const auto unknown = run_binfuse(fuse + " --config " + path("unknown.json"));
  EXPECT_EQ(unknown.status, 2) << unknown.output;
  EXPECT_NE(unknown.output.find(path("unknown.json") + ": unknown key 'voxel' (known keys: method, voxel_size_mm, "
                                                        "block_size, truncation_mm"),
            std::string::npos)
      << unknown.output;
  // A config file named like an option (`--config views`, from its folder) is still a file: the
  // error names it and its list of known keys stays as keys (it became "--voxel-mm, --block-size").
  write_text(dir_ / "views", "{\"voxel\": 4}");
  const auto bare = binfuse::test::run_shell("cd " + dir_.string() + " && " + BINFUSE_BINARY_PATH + " fuse " + scene().string() +
                              " --voxel-mm 4 --truncation-mm 12 --out m.ply --config views 2>&1");
  EXPECT_EQ(bare.status, 2) << bare.output;
  EXPECT_NE(bare.output.find("error: views: unknown key 'voxel' (known keys: method, voxel_size_mm, block_size"),
            std::string::npos)
      << bare.output;
  EXPECT_EQ(bare.output.find("--voxel-mm, --block-size"), std::string::npos) << bare.output;
}

// F11: a truncation thinner than one voxel (2 mm with 20 mm voxels gave a mesh of holes) is refused
// by every command that takes the fusion flags, naming both flags and what to give instead, before
// any input is read (the scene, the data folder and the work folder need not exist).
TEST_F(CliMessages, ATruncationThinnerThanAVoxelIsRefusedByEveryFusionCommand) {
  const std::string error =
      "--truncation-mm / --voxel-mm: the truncation 2 mm is thinner than one voxel of 20 mm (0.1 voxels): most voxels "
      "next to the surface then get no distance and the mesh is full of holes (give a truncation of at least one voxel "
      "(20 mm here); the paper uses 3 voxels (1.5 mm with 0.5 mm voxels), 60 mm here)";
  const std::string bad = " --voxel-mm 20 --truncation-mm 2";
  write_text(dir_ / "thin.json", "{\"voxel_size_mm\": 20, \"truncation_mm\": 2}");
  for (const std::string& args :
       {"fuse " + scene().string() + bad + " --out " + path("m.ply"),
        "fuse " + scene().string() + " --config " + path("thin.json") + " --out " + path("m.ply"),
        "eval " + scene().string() + " --methods tsdf,psdf" + bad,
        "nbv " + scene().string() + bad + " --out " + path("plan.json"),
        "bench-recon --work " + path("w") + " --phase test" + bad,
        "bench-nbv --data " + path("no_data") + " --out-json " + path("nbv.json") + bad})
    expect_only_the_error(run_binfuse(args), error);
  EXPECT_FALSE(fs::exists(path("m.ply")));
  EXPECT_FALSE(fs::exists(path("w")));
  // One voxel is the least accepted; the default voxel (0.5 mm) with 0.3 mm is refused too.
  expect_only_the_error(run_binfuse("fuse " + scene().string() + " --truncation-mm 0.3 --out " + path("m.ply")),
                        "--truncation-mm / --voxel-mm: the truncation 0.3 mm is thinner than one voxel of 0.5 mm (0.6 "
                        "voxels)");
  const auto one_voxel = run_binfuse("fuse " + scene().string() + " --voxel-mm 4 --truncation-mm 4 --out " + path("m.ply"));
  EXPECT_EQ(one_voxel.status, 0) << one_voxel.output;
}

// bench-recon's sweep grid: a bad list names its flag (not GateSweepConfig's field) before the work
// folder is made.
TEST_F(CliMessages, BenchReconSweepGridNamesItsFlag) {
  const std::string bench = "bench-recon --work " + path("w") + " --phase report --out " + path("docs");
  for (const auto& [flags, error] : std::vector<std::pair<std::string, std::string>>{
           {" --sweep-kappas 5,-1", "--sweep-kappas: every kappa must be a positive number (use e.g. 5, 10, 20)"},
           {" --sweep-sigma-thresholds-mm 0", "--sweep-sigma-thresholds-mm: every sigma threshold must be a positive number of mm"},
           {" --sweep-inlier-thresholds 0.3,1", "--sweep-inlier-thresholds: every inlier threshold must lie in [0, 1)"},
           {" --sweep-sigma-thresholds-mm 1,2,3,4,5,6,7,8,9 --sweep-inlier-thresholds 0,0.1,0.2,0.3,0.4,0.5,0.6,0.7",
            "--sweep-sigma-thresholds-mm x --sweep-inlier-thresholds: at most 64 gates per kappa"},
           {" --sweep-inlier-thresholds 0.3,x",
            "--sweep-inlier-thresholds 0.3,x: 'x' is not a number (give a list in [0, 1) such as 0.3,0.4,0.5,0.6,0.7)"}})
    expect_the_error_without_fields(run_binfuse(bench + flags), error, {"GateSweepConfig"}, flags);
  EXPECT_FALSE(fs::exists(path("w")));
  // With --no-sweep the train phase does not sweep: a grid beside it was ignored without a word.
  for (const std::string flag : {"--sweep-kappas 5,10", "--sweep-sigma-thresholds-mm 1", "--sweep-inlier-thresholds 0.4"})
    expect_only_the_error(run_binfuse(bench + " --no-sweep " + flag),
                          flag.substr(0, flag.find(' ')) + ": a sweep grid was given with --no-sweep, which does not sweep "
                          "(drop --no-sweep to sweep this grid, or drop " + flag.substr(0, flag.find(' ')) +
                          " to use the given kappa and gate)");
  expect_only_the_error(run_binfuse(bench + " --scene-views -1"),
                        "--scene-views: the number of views per scene must be >= 0 (0 = the whole dome) (use 0)");
  EXPECT_FALSE(fs::exists(path("w")));
}

// F11: analytic-scene --outlier-range-mm -20 was accepted; refused naming the flag, before the
// scene folder is made.
TEST_F(CliMessages, ANegativeOutlierRangeIsRefused) {
  for (const std::string range : {"-20", "nan"})
    expect_only_the_error(run_binfuse("analytic-scene --out " + path("analytic") + " --outlier-range-mm " + range),
                          "--outlier-range-mm: the outlier range must be a number of mm >= 0 (it is " + range +
                              ") (outliers lie uniformly within +- this of the true depth; use e.g. 20)");
  EXPECT_FALSE(fs::exists(path("analytic")));
}

// F11: report --view 99 on a folder whose scenes have fewer views gave a report without pictures
// (listed as "no view 99 (it has 2): no pictures") and exit 0. Refused naming --view and the most
// views a scene has, before the report is built; an existing report is kept.
TEST_F(CliMessages, AReportViewThatNoSceneHasIsRefused) {
  const fs::path results = dir_ / "results";
  fs::create_directories(results / "data/Obj");
  fs::copy(dir_ / "cam", results / "data/cam", fs::copy_options::recursive);
  fs::copy(scene(), results / "data/Obj/Scene_1", fs::copy_options::recursive);
  write_text(dir_ / "r.html", "precious");
  const std::string report = "report " + results.string() + " --out " + path("r.html");
  for (const char* view : {"1", "99"})
    expect_only_the_error(run_binfuse(report + " --view " + view),
                          std::string("--view: no scene has a view ") + view +
                              ": the most views a scene has is 1 (Obj/Scene_1) (give a view index below 1 (0: the "
                              "top-centre view of simulated scenes))");
  std::ifstream kept(dir_ / "r.html");
  EXPECT_EQ(std::string((std::istreambuf_iterator<char>(kept)), std::istreambuf_iterator<char>()), "precious");
  // The view it has; and without pictures any view is fine.
  for (const std::string flags : {" --view 0", " --view 99 --figure-scenes 0"}) {
    const auto r = run_binfuse(report + flags);
    EXPECT_EQ(r.status, 0) << flags << ": " << r.output;
  }
}

// F12, F14: detect's --out and --model-cache are checked before the model or the scene is read.
// The model does not exist, so a check after the model was read would fail with another message.
TEST_F(CliMessages, DetectOutputPathsAreCheckedBeforeTheModelIsRead) {
  const std::string args = "detect --model " + path("no_model.stl") + " --scene " + scene().string();
  expect_only_the_error(run_binfuse(args + " --out " + path("file") + "/d.json"),
                        "--out " + path("file") + "/d.json: cannot create the output folder: " + path("file") +
                            " is a file, not a folder");
  expect_only_the_error(run_binfuse(args + " --out " + dir_.string()),
                        "--out " + dir_.string() + ": the output path is a folder (give a file name)");
  expect_only_the_error(run_binfuse(args + " --out " + path("d.json") + " --model-cache " + dir_.string()),
                        "--model-cache " + dir_.string() + ": the output path is a folder (give a file name)");
  expect_only_the_error(run_binfuse(args + " --out " + path("d.json") + " --model-cache " + path("file") + "/m.ppf"),
                        "--model-cache " + path("file") + "/m.ppf: cannot create the output folder: " + path("file") +
                            " is a file, not a folder");
  EXPECT_FALSE(fs::exists(path("d.json")));
  // A good --out and --model-cache get past the checks to the model.
  const auto r = run_binfuse(args + " --out " + path("d.json") + " --model-cache " + path("m.ppf"));
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("no_model.stl"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(path("d.json")));
  EXPECT_FALSE(fs::exists(path("m.ppf")));
}

}  // namespace
