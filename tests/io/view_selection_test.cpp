// select_views against selections written out by hand: all, a count, indices, ranges and names in
// the order given, and the errors naming the caller's `where` (a view selected twice among them);
// parse_view_count against counts.
#include "binfuse/io/view_selection.h"

#include <gtest/gtest.h>

#include "binfuse/core/error.h"
#include "binfuse/io/robi.h"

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

// F11 (docs/reliability.md): a view selected twice, by index, range or name, is refused.
TEST(ViewSelection, AViewSelectedTwiceIsAnErrorNamingWhere) {
  for (const std::string spec : {"0,0", "0-2,1", "view_0,0", "top,5", "1,0-3"}) {
    try {
      select(spec);
      ADD_FAILURE() << spec;
    } catch (const Error& e) {
      EXPECT_EQ(e.where(), "--views " + spec);
      EXPECT_NE(e.problem().find("is selected twice"), std::string::npos) << e.problem();
      EXPECT_EQ(e.fix(), "list each view once");
    }
  }
  try {
    select("2,view_2");
    ADD_FAILURE();
  } catch (const Error& e) {
    EXPECT_EQ(e.problem(), "view 'view_2' (index 2) is selected twice");
  }
  try {
    select_views("1,1", 3, "here");
    ADD_FAILURE();
  } catch (const Error& e) {
    EXPECT_EQ(e.problem(), "view index 1 is selected twice");
    EXPECT_EQ(e.where(), "here");
  }
}

TEST(ViewSelection, SceneViewsByTheirNames) {
  RobiScene scene;
  for (const auto& name : kNames) {
    RobiView view;
    view.name = name;
    scene.views.push_back(view);
  }
  EXPECT_EQ(select_views("4,1-3,top", scene, "here"), (std::vector<size_t>{4, 1, 2, 3, 5}));
  EXPECT_EQ(select_views("2", scene, "here"), (std::vector<size_t>{0, 1}));
  EXPECT_THROW(select_views("nope", scene, "here"), Error);
  EXPECT_THROW(select_views("all", RobiScene{}, "here"), Error);
}

TEST(ViewSelection, UnnamedViewsByCountIndexAndRange) {
  EXPECT_EQ(select_views("all", 3, "here"), (std::vector<size_t>{0, 1, 2}));
  EXPECT_EQ(select_views("2", 3, "here"), (std::vector<size_t>{0, 1}));
  EXPECT_EQ(select_views("2,0-1,,", 3, "here"), (std::vector<size_t>{2, 0, 1}));
  for (const std::string spec : {"3-3", "view_0", "4", "2,0-1,,1"}) {
    try {
      select_views(spec, 3, "--views " + spec);
      ADD_FAILURE() << spec;
    } catch (const Error& e) {
      EXPECT_EQ(e.where(), "--views " + spec);
    }
  }
  EXPECT_THROW(select_views("all", size_t{0}, "here"), Error);
}

TEST(ViewSelection, AViewCountIsAllOrAPositiveNumber) {
  EXPECT_EQ(parse_view_count("all", "views"), 0u);
  EXPECT_EQ(parse_view_count("1", "views"), 1u);
  EXPECT_EQ(parse_view_count("88", "views"), 88u);
  for (const std::string spec : {"0", "", "-3", "12x", "1.5", "0-3", "ALL", " 4"}) {
    try {
      parse_view_count(spec, "views");
      ADD_FAILURE() << "'" << spec << "' was taken for a count";
    } catch (const Error& e) {
      EXPECT_EQ(e.where(), "views");
      EXPECT_NE(e.problem().find("'" + spec + "'"), std::string::npos) << e.problem();
    }
  }
}

}  // namespace
}  // namespace binfuse::io
