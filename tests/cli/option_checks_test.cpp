// The command-line options' checks (src/cli/option_checks.hpp) through the
// program: range errors are one short line and integers are never clamped;
// contradictions and empty list items are refused.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>

#include "fixtures/cli_prelude.hpp"
#include "cli_helpers.hpp"
#include "fixtures/cli_checks.hpp"
#include "fixtures/test_files.hpp"
#include "fixtures/test_scenarios.hpp"

namespace formtune {
namespace {

using namespace formtune::cli_test;  // fixtures/cli_prelude.hpp

TEST(Options, RangeErrorsAreShortAndIntegersAreNeverClamped) {
  const fs::path dir = fresh_dir("options");
  struct Case {
    std::string args, expected;
  };
  const std::vector<Case> cases = {
      {"simulate paper-exp1 --trace-interval 0",
       "--trace-interval: expected a number > 0, got '0'"},
      {"tune t.yaml --threads 0", "--threads: expected a whole number >= 1, got '0'"},
      {"tune t.yaml --threads -1", "--threads: expected a whole number >= 1, got '-1'"},
      {"tune t.yaml --threads 1.5", "--threads: expected a whole number >= 1, got '1.5'"},
      {"tune t.yaml --max-evaluations 0",
       "--max-evaluations: expected a whole number >= 1, got '0'"},
      {"tune t.yaml --max-evaluations 99999999999",
       "--max-evaluations: expected a whole number in [1, 2147483647]"},
      {"sweep w.yaml --threads 0", "--threads: expected a whole number >= 1, got '0'"},
      {"gradient t.yaml --threads 0", "--threads: expected a whole number >= 1, got '0'"},
      {"gradient t.yaml --threads 2.5", "--threads: expected a whole number >= 1, got '2.5'"},
      {"identify run.csv --max-iterations 0",
       "--max-iterations: expected a whole number >= 1, got '0'"},
      {"identify run.csv --loss-scale 0", "--loss-scale: expected a number > 0, got '0'"},
      {"excite --noise-u -1", "--noise-u: expected a number >= 0, got '-1'"},
      {"excite --noise-ar 1", "--noise-ar: expected a number in [0, 1), got '1'"},
      {"excite --rate nan", "--rate: expected a number > 0, got 'nan'"},
      {"log from-poses p.csv --commands c.csv --out l.csv --degree 6",
       "--degree: expected a whole number in [1, 5]"},
      {"excite --seed -1",
       "--seed: expected a whole number in [0, 18446744073709551615], got '-1'"},
      {"excite --seed 18446744073709551616", "got '18446744073709551616'"},
      {"excite --seed 99999999999999999999999", "got '99999999999999999999999'"},
  };
  for (const Case& c : cases) {
    const auto r = run_formtune(c.args, dir);
    expect_refused(r, c.args, c.expected);
    EXPECT_THAT(r.err, ::testing::Not(HasSubstr("1797693134862315"))) << c.args;
  }
  const auto top = run_formtune("excite --duration 1 --seed 18446744073709551615", dir);
  ASSERT_EQ(top.exit_status, 0) << top.err;
  EXPECT_THAT(top.out, HasSubstr("seed 18446744073709551615;"));
}

TEST(Options, ContradictionsAndEmptyListItemsAreRefused) {
  const fs::path dir = fresh_dir("contra");
  write_file(dir / "ctl.yaml",
             "cascade: pd\na: 0.2\nphi_model: [0.4072, 0.2937, -0.0287, 0.9979, -0.0004, 0.9865]\n"
             "gains: {k1: 1, lambda_pF: 1, lambda_iF: 1, QD: 7, lambda_pV: 1, lambda_iV: 1}\n");
  ASSERT_EQ(run_formtune("excite --duration 20 --out " + q(dir / "run.csv"), dir).exit_status, 0);
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"simulate paper-exp1 --controller pd --controller-file " + q(dir / "ctl.yaml"),
       "--controller and --controller-file: give one"},
      {"simulate paper-exp1 --controller pd,,smc",
       "--controller: expected a comma-separated list without empty items"},
      {"excite --phi 1,,2,3,4,5,6", "--phi: expected a comma-separated list without empty items"},
      {"identify " + q(dir / "run.csv") + " --fix phi3=0 --fix phi3=1",
       "phi3 is already held by --fix phi3=0"},
  };
  for (const auto& [args, expected] : cases)
    expect_refused(run_formtune(args, dir), args, expected);
}

}  // namespace
}  // namespace formtune
