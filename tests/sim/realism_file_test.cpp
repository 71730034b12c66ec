// sim/realism_file: Sim/realism.json read back as the table of `binfuse info`; a real scene has
// none; a broken file is an error naming it.
#include "binfuse/sim/realism_file.h"

#include <gtest/gtest.h>

#include <fstream>

#include "binfuse/core/error.h"
#include "test_support.h"

namespace binfuse::sim {
namespace {

TEST(RealismFile, TableOfTheStoredReportOrNoneOrAnError) {
  test::TempDir tmp;
  EXPECT_FALSE(read_realism_table(tmp.path()).has_value());  // no Sim/realism.json: a real scene
  std::filesystem::create_directories(tmp / "Sim");
  // One material, written by hand: 200 pixels, 10 % missing, 5 % of the matchable ones, 20 % above
  // 1 mm, 7.5 % above 2 mm, median 0.25 mm; sprayed 1 % missing, no median.
  {
    std::ofstream out(tmp / "Sim" / "realism.json");
    out << R"({"views": 3, "by_material": {"steel": {
      "raw": {"pixels": 200, "missing_share": 0.1, "missing_of_matchable_share": 0.05,
              "error_above_1mm_share": 0.2, "error_above_2mm_share": 0.075, "median_error_mm": 0.25},
      "sprayed": {"pixels": 200, "missing_share": 0.01, "missing_of_matchable_share": 0.0,
                  "error_above_1mm_share": 0.0, "error_above_2mm_share": 0.0, "median_error_mm": null}}}})";
  }
  const auto table = read_realism_table(tmp.path());
  ASSERT_TRUE(table.has_value());
  EXPECT_NE(table->find("realism over 3 views"), std::string::npos) << *table;
  EXPECT_NE(table->find("steel"), std::string::npos) << *table;
  EXPECT_NE(table->find("200     10.0%      5.0%     20.0%      7.5%   0.250 mm |      1.0%"), std::string::npos)
      << *table;
  { std::ofstream(tmp / "Sim" / "realism.json") << "{\"views\": 3, "; }  // cut short
  try {
    read_realism_table(tmp.path());
    ADD_FAILURE() << "a broken realism.json was accepted";
  } catch (const Error& e) {
    EXPECT_EQ(e.where(), (tmp / "Sim" / "realism.json").string());
    EXPECT_NE(e.problem().find("invalid JSON"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace binfuse::sim
