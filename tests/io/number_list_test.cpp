// parse_numbers / parse_counts against lists worked out by hand, and their errors: the problem,
// the flag with the list as given, and the caller's fix.
#include "binfuse/io/number_list.h"

#include <gtest/gtest.h>

#include "binfuse/core/error.h"

namespace binfuse::io {
namespace {

// The Error thrown by f, or a failure.
template <typename F>
Error error_of(F f) {
  try {
    f();
  } catch (const Error& e) {
    return e;
  }
  ADD_FAILURE() << "no error";
  return Error("", "", "");
}

TEST(NumberList, NumbersInOrder) {
  EXPECT_EQ(parse_numbers("0,-1.5,2e1,3", 4, "--f", "fix"), (std::vector<double>{0.0, -1.5, 20.0, 3.0}));
  EXPECT_EQ(parse_numbers("7", 1, "--f", "fix"), (std::vector<double>{7.0}));
  EXPECT_EQ(parse_numbers("1,2,", 2, "--f", "fix"), (std::vector<double>{1.0, 2.0}));  // trailing comma
  EXPECT_EQ(parse_numbers("5,6,7", 0, "--f", "fix"), (std::vector<double>{5.0, 6.0, 7.0}));  // any count
  EXPECT_TRUE(parse_numbers("", 0, "--f", "fix").empty());
}

TEST(NumberList, BadNumbersNameTheItemAndTheFlag) {
  for (const auto& [spec, item] : std::vector<std::pair<std::string, std::string>>{
           {"1,x,3", "x"}, {"1,2x,3", "2x"}, {"1,,3", ""}, {",1", ""}, {"1;2", "1;2"}}) {
    const Error e = error_of([&] { parse_numbers(spec, 3, "--roi-mm", "give x,y,z"); });
    EXPECT_EQ(e.problem(), "'" + item + "' is not a number") << spec;
    EXPECT_EQ(e.where(), "--roi-mm " + spec);
    EXPECT_EQ(e.fix(), "give x,y,z");
  }
}

TEST(NumberList, WrongCountSaysHowMany) {
  const Error e = error_of([] { parse_numbers("1,2,3,4,5", 6, "--crop", "give six"); });
  EXPECT_EQ(e.problem(), "expected 6 comma-separated numbers, got 5");
  EXPECT_EQ(e.where(), "--crop 1,2,3,4,5");
  EXPECT_EQ(error_of([] { parse_numbers("1,2,3,4", 3, "--viewpoint", "f"); }).problem(),
            "expected 3 comma-separated numbers, got 4");
}

TEST(NumberList, Counts) {
  EXPECT_EQ(parse_counts("10,30,88", true, "--snapshots", "fix"), (std::vector<size_t>{10, 30, 88}));
  EXPECT_EQ(parse_counts("0,2,", false, "--checkpoints", "fix"), (std::vector<size_t>{0, 2}));
  EXPECT_TRUE(parse_counts("", true, "--snapshots", "fix").empty());
  for (const std::string spec : {"1,-2", "1,+2", "1,2.5", "1,,2", "1,a", "1, 2", "99999999999999999999999"}) {
    const Error e = error_of([&] { parse_counts(spec, false, "--checkpoints", "give counts"); });
    EXPECT_EQ(e.where(), "--checkpoints " + spec);
    EXPECT_EQ(e.fix(), "give counts");
    EXPECT_NE(e.problem().find("' is not a view count"), std::string::npos) << spec << ": " << e.problem();
  }
  EXPECT_EQ(error_of([] { parse_counts("3,0", true, "--snapshots", "f"); }).problem(), "'0' is not a positive view count");
  EXPECT_EQ(error_of([] { parse_counts("3,x", false, "--checkpoints", "f"); }).problem(), "'x' is not a view count");
}

}  // namespace
}  // namespace binfuse::io
