// PPF model: sampling and table contents against brute force, save / load, damaged files, a
// model cloud without normals.
#include "binfuse/pose/ppf_model.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

#include "binfuse/core/error.h"
#include "binfuse/pose/sampling.h"
#include "binfuse/sim/parts.h"
#include "test_support.h"

namespace binfuse::pose {
namespace {

const PpfModel& gear_model() {
  static const PpfModel m = train_ppf_model(sim::make_part("Gear").mesh);
  return m;
}

TEST(PpfModel, DiameterStepAndSamples) {
  const sim::PartModel gear = sim::make_part("Gear");
  const PpfModel& m = gear_model();
  EXPECT_NEAR(m.diameter_mm, gear.diameter_mm, 1e-6);  // the simulator's own vertex diameter
  EXPECT_NEAR(m.quantisation.distance_step_mm, 0.05 * m.diameter_mm, 1e-9);
  EXPECT_EQ(m.quantisation.distance_bins, 21);
  EXPECT_EQ(m.quantisation.angle_bins, 30);
  ASSERT_GT(m.points.size(), 100u);
  ASSERT_EQ(m.points.size(), m.normals.size());
  for (const auto& n : m.normals) EXPECT_NEAR(n.norm(), 1.0f, 1e-4f);
}

// The pairs the table keeps: closer than the last distance bin, not coplanar (skip_coplanar_pairs)
// and with normals at most max_pair_normal_angle_deg apart.
bool kept(const PpfModel& m, size_t i, size_t j, QuantisedFeature& qf) {
  if (!quantise(compute_ppf(m.points[i], m.normals[i], m.points[j], m.normals[j]), m.quantisation, qf)) return false;
  if (m.config.skip_coplanar_pairs && is_coplanar(qf, m.quantisation)) return false;
  return m.config.max_pair_normal_angle_deg >= 180.0 ||
         m.normals[i].dot(m.normals[j]) >= static_cast<float>(std::cos(m.config.max_pair_normal_angle_deg * M_PI / 180.0));
}

TEST(PpfModel, TableHoldsEveryKeptPairOnceUnderItsKey) {
  const PpfModel& m = gear_model();
  size_t expected = 0;
  const size_t n = m.points.size();
  // Brute force over a few reference points: each pair's entry is in its key's bucket.
  for (size_t i = 0; i < n; i += n / 7) {
    for (size_t j = 0; j < n; ++j) {
      if (j == i) continue;
      QuantisedFeature qf;
      if (!kept(m, i, j, qf)) continue;
      const float alpha = planar_angle(canonical_transform(m.points[i], m.normals[i]), m.points[j]);
      bool found = false;
      for (const PpfEntry& e : m.bucket(feature_key(qf, m.quantisation.feature_angle_bins())))
        found |= e.model_point == i && e.alpha == alpha;
      EXPECT_TRUE(found) << i << " " << j;
    }
  }
  QuantisedFeature qf;
  for (size_t i = 0; i < n; ++i)
    for (size_t j = 0; j < n; ++j)
      if (j != i && kept(m, i, j, qf)) ++expected;
  EXPECT_EQ(m.pair_count(), expected);
  // Without the two prunings the table holds every pair closer than 21 distance steps (~ d).
  PpfModelConfig all;
  all.skip_coplanar_pairs = false;
  all.max_pair_normal_angle_deg = 180.0;
  const PpfModel full = train_ppf_model(sim::make_part("Gear").mesh, all);
  size_t close = 0;
  for (size_t i = 0; i < full.points.size(); ++i)
    for (size_t j = 0; j < full.points.size(); ++j)
      if (j != i && quantise(compute_ppf(full.points[i], full.normals[i], full.points[j], full.normals[j]),
                             full.quantisation, qf))
        ++close;
  EXPECT_EQ(full.pair_count(), close);
  EXPECT_LT(m.pair_count(), full.pair_count());
}

TEST(PpfModel, SaveLoadRoundTrip) {
  test::TempDir tmp;
  save_ppf_model(tmp / "gear.ppf", gear_model());
  const PpfModel back = load_ppf_model(tmp / "gear.ppf");
  EXPECT_EQ(back.diameter_mm, gear_model().diameter_mm);
  EXPECT_EQ(back.points, gear_model().points);
  EXPECT_EQ(back.offsets, gear_model().offsets);
  ASSERT_EQ(back.entries.size(), gear_model().entries.size());
  EXPECT_EQ(back.entries.back().alpha, gear_model().entries.back().alpha);
}

TEST(PpfModel, RefusesTruncatedCorruptAndForeignFiles) {
  test::TempDir tmp;
  save_ppf_model(tmp / "m.ppf", gear_model());
  std::string bytes;
  {
    std::ifstream in(tmp / "m.ppf", std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), {});
  }
  auto write = [&](const std::string& name, const std::string& b) {
    std::ofstream(tmp / name, std::ios::binary) << b;
    return tmp / name;
  };
  auto message = [](const std::filesystem::path& p) {
    try {
      load_ppf_model(p);
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message(write("trunc.ppf", bytes.substr(0, bytes.size() / 2))).find("checksum"), std::string::npos);
  std::string corrupt = bytes;
  corrupt[corrupt.size() / 3] ^= 0x55;
  EXPECT_NE(message(write("corrupt.ppf", corrupt)).find("corrupt"), std::string::npos);
  EXPECT_NE(message(write("foreign.ppf", "hello world, not a model file")).find("not a binfuse PPF"),
            std::string::npos);
  std::string other_version = bytes;
  other_version[8] = 9;
  EXPECT_NE(message(write("v9.ppf", other_version)).find("version 9"), std::string::npos);
  EXPECT_NE(message(tmp / "missing.ppf").find("missing.ppf"), std::string::npos);
  // A table whose bucket offsets decrease (a bucket would start past its end: the detector read
  // past the entries), in a file with a valid checksum: refused.
  PpfModel crafted = gear_model();
  size_t k = 1;
  while (k + 1 < crafted.offsets.size() && crafted.offsets[k] == 0) ++k;
  ASSERT_GT(crafted.offsets[k], 0u);
  crafted.offsets[k - 1] = crafted.offsets[k] + 1;  // offsets.back() still equals the entry count
  save_ppf_model(tmp / "crafted.ppf", crafted);
  EXPECT_NE(message(tmp / "crafted.ppf").find("the PPF model file"), std::string::npos) << message(tmp / "crafted.ppf");
  EXPECT_NE(message(tmp / "crafted.ppf"), "no error");
}

TEST(PpfModel, CloudWithoutNormalsGetsOutwardPcaNormals) {
  // A sphere of radius 20 as a bare cloud: estimated normals point away from the centre.
  PointCloud sphere;
  for (int i = 0; i < 4000; ++i) {
    const double z = -1.0 + 2.0 * (i + 0.5) / 4000.0, phi = i * 2.399963229728653;
    const double r = std::sqrt(1.0 - z * z);
    sphere.points.emplace_back(static_cast<float>(20 * r * std::cos(phi)), static_cast<float>(20 * r * std::sin(phi)),
                               static_cast<float>(20 * z));
  }
  const PpfModel m = train_ppf_model(sphere);
  EXPECT_NEAR(m.diameter_mm, 40.0, 0.1);
  ASSERT_GT(m.points.size(), 50u);
  for (size_t i = 0; i < m.points.size(); ++i) EXPECT_GT(m.normals[i].dot(m.points[i].normalized()), 0.95f);
}

TEST(PpfModel, BadInput) {
  EXPECT_THROW(train_ppf_model(Mesh{}), Error);
  EXPECT_THROW(train_ppf_model(PointCloud{}), Error);
  PpfModelConfig c;
  c.sampling_ratio = 0.0;
  EXPECT_THROW(train_ppf_model(sim::make_part("Gear").mesh, c), Error);
}

// The pair table's memory (16 bytes per ordered pair of the n voting samples, n (n - 1) pairs) is
// checked against max_pair_table_mb before it is allocated: at the gear's own sample count the
// limit one byte under its table refuses it, naming the config's sampling ratio and a ratio that
// fits, and the limit at its exact size trains the same model. A mesh and a cloud alike.
TEST(PpfModel, RefusesAPairTableOverTheMemoryLimitBeforeBuildingIt) {
  const PpfModel& m = gear_model();
  const size_t n = m.points.size();
  const double bytes = static_cast<double>(n) * static_cast<double>(n - 1) * 16.0;
  EXPECT_EQ(pair_table_bytes(n), bytes);
  EXPECT_EQ(pair_table_bytes(0), 0.0);
  EXPECT_EQ(pair_table_bytes(1), 0.0);
  const Mesh gear = sim::make_part("Gear").mesh;
  PpfModelConfig tight;
  tight.max_pair_table_mb = (bytes - 1.0) / 1e6;
  try {
    train_ppf_model(gear, tight, "gear.stl", "detect config");
    ADD_FAILURE() << "a " << bytes << "-byte table was built under a " << tight.max_pair_table_mb << " MB limit";
  } catch (const Error& e) {
    EXPECT_EQ(e.where(), "detect config.sampling_ratio");
    const std::string what = e.what();
    EXPECT_NE(what.find("gear.stl"), std::string::npos) << what;
    EXPECT_NE(what.find(std::to_string(n) + " voting samples"), std::string::npos) << what;
    // The ratio it names trains a table within the limit.
    const size_t at = what.find("at least ");
    ASSERT_NE(at, std::string::npos) << what;
    PpfModelConfig suggested = tight;
    suggested.set_sampling_ratio(std::stod(what.substr(at + 9)));
    EXPECT_GT(suggested.sampling_ratio, 0.05);
    EXPECT_LE(pair_table_bytes(train_ppf_model(gear, suggested).points.size()), bytes - 1.0);
  }
  // A limit below any ratio's table (16 bytes): no ratio up to 0.5 is named, the limit is.
  PpfModelConfig tiny;
  tiny.max_pair_table_mb = 16e-6;
  try {
    train_ppf_model(gear, tiny, "gear.stl", "detect config");
    ADD_FAILURE() << "a table was built under a 16-byte limit";
  } catch (const Error& e) {
    EXPECT_EQ(e.where(), "detect config.sampling_ratio");
    EXPECT_EQ(std::string(e.what()).find("at least "), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("no ratio up to 0.5 fits it; raise the pair table's limit (max_pair_table_mb)"),
              std::string::npos)
        << e.what();
  }
  PpfModelConfig exact;
  exact.max_pair_table_mb = bytes / 1e6;
  const PpfModel same = train_ppf_model(gear, exact);
  EXPECT_EQ(same.points.size(), n);
  EXPECT_EQ(same.entries.size(), m.entries.size());
  // The cloud path: the gear's samples as a cloud, refused under a limit below their table.
  PointCloud cloud;
  cloud.points = m.points;
  cloud.normals = m.normals;
  const size_t cloud_samples = train_ppf_model(cloud).points.size();
  PpfModelConfig cloud_tight;
  cloud_tight.max_pair_table_mb = (pair_table_bytes(cloud_samples) - 1.0) / 1e6;
  EXPECT_THROW(train_ppf_model(cloud, cloud_tight), Error);
  cloud_tight.max_pair_table_mb = pair_table_bytes(cloud_samples) / 1e6;
  EXPECT_EQ(train_ppf_model(cloud, cloud_tight).points.size(), cloud_samples);
  // A sixteenth of the table: the ratio the error names fits it, and one a fifth finer does not
  // (the table grows as 1 / ratio^4).
  PpfModelConfig sixteenth;
  sixteenth.max_pair_table_mb = bytes / 16.0 / 1e6;
  try {
    train_ppf_model(gear, sixteenth);
    ADD_FAILURE() << "a table 16 times the limit was built";
  } catch (const Error& e) {
    EXPECT_EQ(e.where(), "PPF config.model.sampling_ratio");  // the default name
    const std::string what = e.what();
    const size_t at = what.find("at least ");
    ASSERT_NE(at, std::string::npos) << what;
    const double ratio = std::stod(what.substr(at + 9));
    EXPECT_GT(ratio, 0.05 * std::pow(16.0, 0.25) * 0.9) << what;
    PpfModelConfig suggested;
    suggested.set_sampling_ratio(ratio);
    EXPECT_LE(pair_table_bytes(train_ppf_model(gear, suggested).points.size()) / 1e6, sixteenth.max_pair_table_mb);
    PpfModelConfig finer;
    finer.set_sampling_ratio(ratio / 1.2);
    finer.max_pair_table_mb = 1e9;
    EXPECT_GT(pair_table_bytes(train_ppf_model(gear, finer).points.size()) / 1e6,
              sixteenth.max_pair_table_mb);
  }
  PpfModelConfig bad;
  for (const double mb : {0.0, -1.0, std::nan("")}) {
    bad.max_pair_table_mb = mb;
    EXPECT_THROW(bad.validate("PpfModel"), Error) << mb;
  }
}

// More than 2^32 - 1 ordered pairs do not fit the table's uint32 offsets, whatever the memory
// limit: a 50 mm cube at 0.005 has ~80 000 samples (6.4e9 pairs); refused before the table exists.
TEST(PpfModel, RefusesMorePairsThanTheOffsetsHold) {
  Mesh cube;
  for (int i = 0; i < 8; ++i)
    cube.vertices.emplace_back(static_cast<float>(50 * (i & 1)), static_cast<float>(50 * ((i >> 1) & 1)),
                               static_cast<float>(50 * ((i >> 2) & 1)));
  cube.triangles = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6}, {0, 1, 4}, {1, 5, 4},
                    {2, 6, 3}, {3, 6, 7}, {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};
  PpfModelConfig c;
  c.set_sampling_ratio(0.005);
  c.max_pair_table_mb = 1e9;  // 1 PB: only the offsets bind
  try {
    train_ppf_model(cube, c, "cube");
    ADD_FAILURE() << "a cube at 0.005 was trained";
  } catch (const Error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("uint32 offsets hold at most 2^32 - 1 pairs"), std::string::npos) << what;
    EXPECT_NE(what.find("above the limit of 68719 MB"), std::string::npos) << what;
  }
}

// set_sampling_ratio: a voting ratio under the ICP's 0.01 takes the ICP's with it, so every ratio
// validate accepts for the voting ([0.005, 0.5]) can be set alone; above 0.01 the ICP's stays.
TEST(PpfModel, SettingTheSamplingRatioKeepsTheIcpSamplesAtLeastAsDense) {
  for (const double r : {0.005, 0.008, 0.0099}) {
    PpfModelConfig c;
    c.set_sampling_ratio(r);
    EXPECT_EQ(c.sampling_ratio, r);
    EXPECT_EQ(c.icp_sampling_ratio, r);
    EXPECT_NO_THROW(c.validate("PpfModel"));
    PpfModelConfig plain;  // the same ratio set as a field is refused, naming the ICP's
    plain.sampling_ratio = r;
    try {
      plain.validate("PpfModel");
      ADD_FAILURE() << r << " with the ICP's 0.01 was accepted";
    } catch (const Error& e) {
      EXPECT_EQ(e.where(), "PpfModel.icp_sampling_ratio");
    }
  }
  for (const double r : {0.01, 0.05, 0.5}) {
    PpfModelConfig c;
    c.set_sampling_ratio(r);
    EXPECT_EQ(c.icp_sampling_ratio, 0.01);
    EXPECT_NO_THROW(c.validate("PpfModel"));
  }
  // A ratio validate refuses is refused naming the voting ratio, not the ICP's.
  for (const double r : {0.004, 0.0, -1.0, std::nan(""), 0.6}) {
    PpfModelConfig c;
    c.set_sampling_ratio(r);
    try {
      c.validate("PpfModel");
      ADD_FAILURE() << r << " was accepted";
    } catch (const Error& e) {
      EXPECT_EQ(e.where(), "PpfModel.sampling_ratio") << r;
    }
  }
}

}  // namespace
}  // namespace binfuse::pose
