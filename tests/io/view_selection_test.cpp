// select_views against selections written out by hand: all, a count, indices, ranges and names in
// the order given, and the errors naming the caller's `where`.
#include "binfuse/io/view_selection.h"

#include <gtest/gtest.h>

#include "binfuse/core/error.h"

namespace binfuse::io {
namespace {

const std::vector<std::string> kNames = {"view_0", "view_1", "view_2", "view_3", "view_4", "top"};

std::vector<size_t> select(const std::string& spec) { return select_views(spec, kNames, "--views " + spec); }

TEST(ViewSelection, AllCountsIndicesRangesAndNames) {
  EXPECT_EQ(select("all"), (std::vector<size_t>{0, 1, 2, 3, 4, 5}));
  EXPECT_EQ(select(""), (std::vector<size_t>{0, 1, 2, 3, 4, 5}));
  EXPECT_EQ(select("2"), (std::vector<size_t>{0, 1}));
  EXPECT_EQ(select("6"), (std::vector<size_t>{0, 1, 2, 3, 4, 5}));
  EXPECT_EQ(select("0-0"), (std::vector<size_t>{0}));
  EXPECT_EQ(select("4,1-3,top"), (std::vector<size_t>{4, 1, 2, 3, 5}));
  EXPECT_EQ(select("view_2,,0"), (std::vector<size_t>{2, 0}));
}

TEST(ViewSelection, NonsenseIsAnErrorNamingWhere) {
  for (const std::string spec : {"0", "7", "3-1", "2-9", "nope", ","}) {
    try {
      select(spec);
      ADD_FAILURE() << spec;
    } catch (const Error& e) {
      EXPECT_EQ(e.where(), "--views " + spec);
    }
  }
  EXPECT_THROW(select_views("all", {}, "here"), Error);
}

}  // namespace
}  // namespace binfuse::io
