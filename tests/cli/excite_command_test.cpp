// `formtune excite` (src/cli/excite_command.cpp): a log of a model robot under a
// generated excitation, the same for the same seed, and its refusals. The
// pipeline excite → log from-poses → identify is in identify_command_test.cpp.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdio>
#include <string>

#include "cli_helpers.hpp"
#include "fixtures/test_files.hpp"

namespace {

using formtune::testing::ProgramRun;
using ::testing::HasSubstr;

ProgramRun run(const std::string& args) { return formtune::testing::run_formtune(args); }

TEST(ExciteCli, SameSeedSameFileToStdoutOrAFile) {
  const ProgramRun a =
      run("excite --phi pioneer3dx --duration 10 --noise-u 0.01 --noise-w 0.01 --seed 4");
  const ProgramRun b =
      run("excite --phi pioneer3dx --duration 10 --noise-u 0.01 --noise-w 0.01 --seed 4");
  const ProgramRun c =
      run("excite --phi pioneer3dx --duration 10 --noise-u 0.01 --noise-w 0.01 --seed 5");
  ASSERT_EQ(a.exit_status, 0) << a.err;
  EXPECT_EQ(a.out, b.out);
  EXPECT_NE(a.out, c.out);
  EXPECT_THAT(a.out, HasSubstr("\nt,u_ref,w_ref,u,w\n"));
  const std::string path =
      (formtune::testing::fresh_dir("excite_cli", "same_seed") / "excite.csv").string();
  ASSERT_EQ(
      run("excite --phi pioneer3dx --duration 10 --noise-u 0.01 --noise-w 0.01 --seed 4 --out " +
          path)
          .exit_status,
      0);
  EXPECT_EQ(formtune::testing::read_text(path), a.out);
  std::remove(path.c_str());
}

TEST(ExciteCli, RefusesBadPhi) {
  const ProgramRun r = run("excite --phi 1,2,3");
  EXPECT_EQ(r.exit_status, 2);
  EXPECT_THAT(r.err, HasSubstr("--phi: expected 6 numbers"));
  // A name that is not a set lists the sets (docs/model.md §1.3).
  const ProgramRun n = run("excite --phi pioneer");
  EXPECT_EQ(n.exit_status, 2);
  EXPECT_THAT(n.err, HasSubstr("--phi: expected 6 numbers or the name of a parameter set (paper, "
                               "pioneer3dx-laser, pioneer3dx, pioneer2-pc), got 'pioneer'"));
  const ProgramRun s = run("excite --phi -1,1,0,1,0,1");
  EXPECT_EQ(s.exit_status, 2);
  EXPECT_THAT(s.err, HasSubstr("phi1 and phi2 must be > 0"));
}

}  // namespace

namespace {

// A path with a line break, copied into the log's comments, stays one
// comment line: the log written reads back (identify accepts it).
TEST(ExciteCli, APathWithALineBreakStaysInOneCommentLine) {
  const auto dir = formtune::testing::fresh_dir("excite_cli", "newline");
  const std::string odd = formtune::testing::shell_word(dir / "cm\nd.csv");
  const std::string replayed = formtune::testing::shell_word(dir / "replayed.csv");
  ASSERT_EQ(run("excite --duration 10 --out " + odd).exit_status, 0);
  const ProgramRun r = run("excite --replay " + odd + " --duration 5 --out " + replayed);
  ASSERT_EQ(r.exit_status, 0) << r.err;
  EXPECT_THAT(formtune::testing::read_text(dir / "replayed.csv"), HasSubstr("cm\\nd.csv\n"));
  const ProgramRun id = run("identify " + replayed);
  EXPECT_EQ(id.exit_status, 0) << id.err;
}

}  // namespace
