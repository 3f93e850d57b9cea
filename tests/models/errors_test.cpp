// The library's messages (models/errors.hpp): one bounded line without
// control bytes, cut at a character, whatever the input they quote.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <string>

#include "formtune/models/errors.hpp"

namespace formtune {
namespace {

using ::testing::HasSubstr;

TEST(Messages, AreOneBoundedLineWithoutControlBytes) {
  const std::string huge(5'000'000, 'a');
  EXPECT_LE(one_line(huge).size(), 410u);
  EXPECT_EQ(one_line("a\nb\x1b[31m"), "a\\x0Ab\\x1B[31m");
  EXPECT_EQ(one_line("\xEF\xBB\xBFt,u"), "\\xEF\\xBB\\xBFt,u");
  // Cut at a character, not inside one: "é" is two bytes.
  EXPECT_EQ(one_line("éééé", 2), "éé…");
}

TEST(Messages, ErrorMessagesAreOneBoundedLineWhateverTheyQuote) {
  // Messages quote input (names, scalars, paths); the error itself keeps
  // them on one line, bounded, so a library caller never gets raw control bytes.
  std::string quoted = "x.yaml: scenario: got 'pa\npe";
  quoted.push_back('\0');
  quoted += "r" + std::string(10000, 'y') + "'";
  const InputError e(quoted);
  const std::string what = e.what();
  EXPECT_EQ(what.find('\n'), std::string::npos);
  EXPECT_EQ(what.find('\0'), std::string::npos);
  EXPECT_THAT(what, HasSubstr("pa\\x0Ape\\x00r"));
  EXPECT_LT(what.size(), kMaxErrorMessageChars + 10);
  EXPECT_EQ(one_line(what), one_line(one_line(what)));
}

}  // namespace
}  // namespace formtune
