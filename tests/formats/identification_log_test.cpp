// The log CSV (docs/formats.md §4, formats/identification_log.hpp): every
// bad-log category refused with file, line and column; round trips exact.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "fixtures/temp_files.hpp"
#include "formtune/formats/identification_log.hpp"
#include "formtune/models/errors.hpp"

namespace formtune {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

using testing::TempFiles;

std::string rows(int n, double dt = 0.02) {
  std::ostringstream s;
  for (int k = 0; k < n; ++k) s << k * dt << ",0.1,0.2,0.05,0.1\n";
  return s.str();
}

using LogReader = TempFiles;

TEST_F(LogReader, ReadsColumnsInAnyOrderWithCommentsAndExtraColumns) {
  const auto path = write("ok.csv",
                          "# a comment\nw,extra,t,u,u_ref,w_ref\n# another\n\n"
                          "0.5,x,0.0,0.25,1,2\n" +
                              std::string() +
                              "0.6,y,0.1,0.35,1,2\n0.6,y,0.2,0.35,1,2\n0.6,y,0.3,0.35,1,2\n"
                              "0.6,y,0.4,0.35,1,2\n0.6,y,0.5,0.35,1,2\n0.6,y,0.6,0.35,1,2\n"
                              "0.6,y,0.7,0.35,1,2\n0.6,y,0.8,0.35,1,2\n0.7,y,0.9,0.45,1,3\r\n");
  const IdentificationLog log = read_identification_log(path);
  ASSERT_EQ(log.size(), 10u);
  EXPECT_EQ(log.t[1], 0.1);
  EXPECT_EQ(log.w[0], 0.5);
  EXPECT_EQ(log.u[9], 0.45);
  EXPECT_EQ(log.w_ref[9], 3.0);
}

TEST_F(LogReader, RefusesEveryBadLogCategoryNamingFileLineAndColumn) {
  const std::string header = "t,u_ref,w_ref,u,w\n";
  struct Case {
    std::string name, text;
    std::vector<std::string> expect;
  };
  const std::vector<Case> cases = {
      {"missing-column.csv", "t,u_ref,u,w\n" + rows(12), {"line 1", "missing column 'w_ref'"}},
      {"non-numeric.csv",
       header + rows(3) + "0.06,0.1,abc,0.05,0.1\n" + rows(8),
       {"line 5, column 3 (w_ref)", "expected a number, got 'abc'"}},
      {"empty-cell.csv",
       header + rows(3) + "0.06,0.1,0.2,,0.1\n",
       {"line 5, column 4 (u)", "expected a number"}},
      {"non-finite.csv",
       header + rows(2) + "0.04,0.1,0.2,nan,0.1\n" + rows(9),
       {"line 4, column 4 (u)", "finite"}},
      {"infinite.csv",
       header + rows(2) + "0.04,0.1,0.2,0.1,inf\n",
       {"line 4, column 5 (w)", "finite"}},
      {"non-increasing.csv",
       header + "0,0,0,0,0\n0.02,0,0,0,0\n0.02,0,0,0,0\n" + rows(10),
       {"line 4, column 1 (t)", "strictly increasing"}},
      {"decreasing.csv",
       header + "0,0,0,0,0\n0.5,0,0,0,0\n0.1,0,0,0,0\n",
       {"line 4, column 1 (t)", "strictly increasing"}},
      {"too-few.csv", header + rows(4), {"too few samples", "4 rows", "at least 10"}},
      {"short-row.csv",
       header + rows(2) + "0.04,0.1,0.2\n",
       {"line 4, column 4 (u)", "missing cell"}},
      {"duplicate.csv", "t,u_ref,w_ref,u,w,u\n" + rows(12), {"line 1, column 6", "appears twice"}},
      {"empty.csv", "# only a comment\n", {"no header row"}},
  };
  for (const auto& c : cases) {
    const auto path = write(c.name, c.text);
    try {
      read_identification_log(path);
      ADD_FAILURE() << c.name << " was accepted";
    } catch (const InputError& e) {
      EXPECT_THAT(e.what(), HasSubstr(path)) << c.name;
      for (const auto& s : c.expect) EXPECT_THAT(e.what(), HasSubstr(s)) << c.name;
    }
  }
  EXPECT_THAT([] { read_identification_log("/nonexistent/log.csv"); },
              ThrowsMessage<InputError>(HasSubstr("cannot open")));
}

TEST_F(LogReader, WriteThenReadIsExact) {
  IdentificationLog log;
  for (int k = 0; k < 20; ++k) {
    log.t.push_back(0.1 * k + 1e-13 * k);
    log.u_ref.push_back(std::sin(k) / 3.0);
    log.w_ref.push_back(-1.0 / (k + 1));
    log.u.push_back(std::exp(-k / 7.0));
    log.w.push_back(1e-300 * k);
  }
  std::ostringstream out;
  write_identification_log(out, log, {"first", "second"});
  EXPECT_THAT(out.str(), HasSubstr("# first\n# second\nt,u_ref,w_ref,u,w\n"));
  const IdentificationLog back = read_identification_log(write("round.csv", out.str()));
  EXPECT_EQ(back.t, log.t);
  EXPECT_EQ(back.u_ref, log.u_ref);
  EXPECT_EQ(back.w_ref, log.w_ref);
  EXPECT_EQ(back.u, log.u);
  EXPECT_EQ(back.w, log.w);
}

// A comment is one line whatever it holds (a path with a newline, a user's
// text): the file written reads back.
TEST_F(LogReader, CommentsWithLineBreaksStayOneLineAndTheLogReadsBack) {
  IdentificationLog log;
  for (int k = 0; k < 20; ++k) {
    log.t.push_back(0.1 * k);
    log.u_ref.push_back(0.1);
    log.w_ref.push_back(0.2);
    log.u.push_back(0.3);
    log.w.push_back(0.4);
  }
  std::ostringstream out;
  write_identification_log(out, log, {"replay of cm\nd.csv\r", "a\\b\tc"});
  EXPECT_THAT(out.str(), HasSubstr("# replay of cm\\nd.csv\\r\n# a\\\\b\\x09c\nt,u_ref"));
  const IdentificationLog back = read_identification_log(write("comments.csv", out.str()));
  EXPECT_EQ(back.t, log.t);
  EXPECT_EQ(back.w, log.w);
}

TEST_F(LogReader, CommandFilesNeedOnlyTimeAndCommands) {
  const CommandLog c =
      read_command_log(std::string(FORMTUNE_DATA_DIR) + "/mrclam-robot1-commands.csv");
  EXPECT_GT(c.size(), 30000u);
  EXPECT_EQ(c.t.front(), 0.0);
}

}  // namespace
}  // namespace formtune
