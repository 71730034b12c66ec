// Integration: binfuse train-inlier-model is a thin wrapper over stereo::train_inlier_model: on a
// small simulated scene the model file it writes is the library's model, byte for byte, and its
// summary line reports the library's counts.
#include <gtest/gtest.h>

#include <fmt/format.h>

#include "binfuse/io/atomic_file.h"
#include "binfuse/stereo/inlier_training.h"
#include "cli_runner.h"
#include "test_support.h"

namespace binfuse {
namespace {

TEST(CliTrainInlierModel, WritesTheLibrarysModel) {
  test::TempDir dir;
  auto r = test::run_binfuse("simulate --out " + (dir / "sim").string() +
                             " --object Gear --bin low --views 2 --scale 0.25 --seed 4");
  ASSERT_EQ(r.status, 0) << r.output;
  const auto scene = dir / "sim" / "Gear" / "Scene_1";
  const auto file = dir / "model.json";
  r = test::run_binfuse("train-inlier-model " + scene.string() + " --bins 16 --out " + file.string());
  ASSERT_EQ(r.status, 0) << r.output;

  stereo::InlierTrainingConfig c;
  c.inputs = {scene};
  c.model.bins = 16;
  const stereo::InlierTraining t = stereo::train_inlier_model(c);
  EXPECT_EQ(t.views, 2u);
  EXPECT_EQ(t.model.bins(), 16);
  EXPECT_EQ(io::read_file_bytes(file, "model"), t.model.to_json());
  EXPECT_NE(r.output.find(fmt::format("2 views, {} labelled pixels, inlier prior {:.4f}", t.labelled_pixels,
                                      t.model.prior_inlier())),
            std::string::npos)
      << r.output;
  // The simulated glossy parts give false matches: both classes are present.
  EXPECT_GT(t.model.prior_inlier(), 0.5);
  EXPECT_LT(t.model.prior_inlier(), 0.999);
}

}  // namespace
}  // namespace binfuse
