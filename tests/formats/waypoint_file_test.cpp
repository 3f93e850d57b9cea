// Waypoint files (docs/formats.md §1, `reference: {type: waypoints}`): what
// is read, and every category of bad input refused with one line naming the
// file, line and column.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <string>

#include "fixtures/temp_files.hpp"
#include "formtune/formats/waypoint_file.hpp"
#include "formtune/models/errors.hpp"

namespace formtune {
namespace {

using ::testing::HasSubstr;

class WaypointFileTest : public formtune::testing::TempFiles {
 protected:
  std::string error_of(const std::string& text, std::optional<double> speed = std::nullopt,
                       std::size_t max_rows = kMaxWaypointRows) {
    const std::string path = write("path.csv", text);
    try {
      make_waypoint_path(read_waypoint_file(path, max_rows), speed);
    } catch (const InputError& e) {
      const std::string message = e.what();
      EXPECT_EQ(message.find('\n'), std::string::npos) << message;
      EXPECT_EQ(message.rfind(path, 0), 0u) << "names the file first: " << message;
      return message.substr(path.size());
    }
    return "(accepted)";
  }
};

/// n rows "t,x,y" of the line x = t, y = 2t (from t = 0, one a second).
std::string line_rows(int n, const std::string& header = "t,x,y") {
  std::string text = header + "\n";
  for (int i = 0; i < n; ++i)
    text += std::to_string(i) + "," + std::to_string(i) + "," + std::to_string(2 * i) + "\n";
  return text;
}

TEST_F(WaypointFileTest, ReadsColumnsByNameWithCommentsAndOtherColumns) {
  const std::string path =
      write("named.csv",
            "\xEF\xBB\xBF# from a planner\nlabel,y,t,x\n\na,0,0,0\nb,2,1,1\n# mid\n"
            "c,4,2,2\nd,6,3,3\ne,8,4,4\nf,10,5,5\n");
  const WaypointRows rows = read_waypoint_file(path);
  EXPECT_EQ(rows.t, (std::vector<double>{0, 1, 2, 3, 4, 5}));
  EXPECT_EQ(rows.x, rows.t);
  EXPECT_EQ(rows.y, (std::vector<double>{0, 2, 4, 6, 8, 10}));
  EXPECT_TRUE(rows.theta.empty());
  EXPECT_EQ(rows.lines, (std::vector<std::size_t>{4, 5, 7, 8, 9, 10}));
  // A straight line is a polynomial: reproduced exactly, speed sqrt(5).
  const auto wp = make_waypoint_path(rows, std::nullopt);
  const PathDerivatives p = wp->derivatives(2.5);
  EXPECT_NEAR(p.x[0], 2.5, 1e-12);
  EXPECT_NEAR(p.y[1], 2.0, 1e-12);
  EXPECT_FALSE(wp->has_theta());
}

TEST_F(WaypointFileTest, ATimelessPathIsTimedByItsArcLength) {
  // Six points on a straight line 1 m apart: the arc length is the chord,
  // so at 0.5 m/s the rows are 2 s apart and the path ends at t = 10 s.
  const std::string path =
      write("timeless.csv", "x,y\n0,0\n0.6,0.8\n1.2,1.6\n1.8,2.4\n2.4,3.2\n3,4\n");
  const auto wp = make_waypoint_path(read_waypoint_file(path), 0.5);
  EXPECT_NEAR(wp->t_end_s(), 10.0, 1e-12);
  const PathDerivatives p = wp->derivatives(4.0);
  EXPECT_NEAR(std::hypot(p.x[1], p.y[1]), 0.5, 1e-12);
}

TEST_F(WaypointFileTest, RefusesEachCategoryOfBadInputNamingLineAndColumn) {
  EXPECT_EQ(error_of("t,x\n0,0\n"),
            ": line 1: missing column 'y' in the header: expected the columns x, y (in any order, "
            "others ignored), got 2 columns: t, x");
  EXPECT_EQ(error_of("t,x,y\n0,0,0\n1,a,0\n"),
            ": line 3, column 2 (x): expected a number, got 'a'");
  EXPECT_EQ(error_of("t,x,y\n0,0,0\n1,1,inf\n"),
            ": line 3, column 3 (y): expected a finite number, got 'inf'");
  EXPECT_THAT(error_of("t,x,y\n0,0,0\n1,1,1\n1,2,2\n"),
              HasSubstr(": line 4, column 1 (t): time must be strictly increasing, got 1 after 1"));
  EXPECT_THAT(error_of("x,y,t\n0,0,0\n1,1,2\n2,2,1\n"),
              HasSubstr(": line 4, column 3 (t): time must be strictly increasing, got 1 after 2"));
  EXPECT_THAT(error_of(line_rows(5)), HasSubstr(": line 7, column 1: too few samples: 5 rows, "
                                                "need at least 6"));
  EXPECT_EQ(error_of(line_rows(9), std::nullopt, 8),
            ": line 10: more than 8 rows (the limit of a waypoint path)");
  EXPECT_EQ(error_of("t,x,y,theta\n0,0,0,0\n1,1,0,3\n2,2,0,-0.2\n3,3,0,0\n4,4,0,0\n5,5,0,0\n"),
            ": line 4, column 4 (theta): theta jumps by -3.2 rad from the row before, more than "
            "pi: a wrap or a fast turn is ambiguous (unwrap the column or add rows)");
  EXPECT_EQ(error_of(line_rows(6, "t,x,y"), 1.0),
            ": has a t column and the scenario gives reference.speed: expected one of them (the "
            "times, or the speed that makes them)");
  EXPECT_EQ(error_of("x,y\n0,0\n1,0\n2,0\n3,0\n4,0\n5,0\n"),
            ": no t column: expected one, or reference.speed to time the path by its arc length");
  EXPECT_EQ(error_of("x,y\n0,0\n1,0\n1,0\n3,0\n4,0\n5,0\n", 1.0),
            ": line 4: the same point as the row before; timing by the arc length needs distinct "
            "consecutive points (give a t column to stop on a point)");
  EXPECT_THAT(error_of("t,x,y\n0,0,0\n1,1,0\n2,2,0,7\n"),
              HasSubstr(": line 4: expected 3 cells (as in the header), got 4"));
}

TEST_F(WaypointFileTest, AMissingFileOrADirectoryIsRefusedByName) {
  for (const std::string& path : {std::string("/nonexistent/formtune/path.csv"),
                                  std::filesystem::temp_directory_path().string()}) {
    try {
      read_waypoint_file(path);
      ADD_FAILURE() << "accepted " << path;
    } catch (const InputError& e) {
      EXPECT_THAT(e.what(), HasSubstr(path)) << e.what();
    }
  }
}

TEST_F(WaypointFileTest, InlineRowsAreNamedByTheirSourceAndRow) {
  WaypointRows rows;
  rows.source = "scenario.yaml: reference";
  rows.t = {0, 1, 2, 3, 4, 5};
  rows.x = {0, 1, 2, 3, 4, 5};
  rows.y = {0, 0, 0, 0, 0, 0};
  rows.theta = {0, 0, 0, 4, 4, 4};
  try {
    make_waypoint_path(rows, std::nullopt);
    ADD_FAILURE() << "accepted a theta jump of 4 rad";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("scenario.yaml: reference: row 3 (theta): theta jumps by 4"));
  }
  rows.theta = {0, 0.5, 1, 1.5, 2, 2.5};
  const auto wp = make_waypoint_path(rows, std::nullopt);
  ASSERT_TRUE(wp->has_theta());
  EXPECT_NEAR(wp->heading(2.5).theta[0], 1.25, 1e-12);  // a line: reproduced exactly
  EXPECT_NEAR(wp->heading(2.5).theta[1], 0.5, 1e-12);
}

}  // namespace
}  // namespace formtune
