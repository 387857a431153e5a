#include "tools/common/cli_parse.h"

#include <climits>
#include <cstdint>
#include <string>
#include <vector>

#include <gtest/gtest.h>

namespace ariadne::tools {
namespace {

// The suite links GoogleTest without GoogleMock, so no HasSubstr matcher.
::testing::AssertionResult Contains(const std::string& text, const std::string& part) {
  if (text.find(part) != std::string::npos) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "'" << text << "' does not contain '" << part << "'";
}

TEST(CliParseTest, ActionListAcceptsDigitsCommasAndSpaces) {
  std::vector<int> actions;
  std::string error;
  ASSERT_TRUE(ParseActionList("12,40,7", &actions, &error)) << error;
  EXPECT_EQ(actions, (std::vector<int>{12, 40, 7}));
  ASSERT_TRUE(ParseActionList(" 3 ,\t0,  007 ", &actions, &error)) << error;
  EXPECT_EQ(actions, (std::vector<int>{3, 0, 7}));
  ASSERT_TRUE(ParseActionList("5", &actions, &error)) << error;
  EXPECT_EQ(actions, (std::vector<int>{5}));
  ASSERT_TRUE(ParseActionList(std::to_string(INT_MAX), &actions, &error)) << error;
  EXPECT_EQ(actions, (std::vector<int>{INT_MAX}));
}

struct BadList {
  const char* text;
  const char* message_part;
};

class CliParseBadActionListTest : public ::testing::TestWithParam<BadList> {};

TEST_P(CliParseBadActionListTest, RejectsWithMessageAndKeepsOutput) {
  std::vector<int> actions = {42};
  std::string error;
  EXPECT_FALSE(ParseActionList(GetParam().text, &actions, &error));
  EXPECT_TRUE(Contains(error, GetParam().message_part)) << "for '" << GetParam().text << "'";
  EXPECT_EQ(actions, (std::vector<int>{42}));
}

INSTANTIATE_TEST_SUITE_P(
    Lists, CliParseBadActionListTest,
    ::testing::Values(BadList{"", "empty"}, BadList{"   ", "empty"},
                      BadList{"1,,2", "item 2 is empty"}, BadList{",1", "item 1 is empty"},
                      BadList{"1,2,", "item 3 is empty (trailing comma)"},
                      BadList{"1,x7", "item 2 ('x7')"}, BadList{"1,2,3a", "item 3 ('3a')"},
                      BadList{"4,-4", "item 2 ('-4') is negative"}, BadList{"+4", "item 1 ('+4')"},
                      BadList{"1 2", "item 1 ('1 2')"}, BadList{"1.5", "item 1 ('1.5')"},
                      BadList{"1,99999999999", "item 2 ('99999999999') is too large"},
                      BadList{"1;2", "item 1 ('1;2')"}));

TEST(CliParseTest, IntIsStrict) {
  int value = 9;
  std::string error;
  ASSERT_TRUE(ParseInt("-12", &value, &error)) << error;
  EXPECT_EQ(value, -12);
  ASSERT_TRUE(ParseInt("0", &value, &error)) << error;
  EXPECT_EQ(value, 0);
  for (const char* bad : {"", " 1", "1 ", "+1", "1.0", "0x10", "abc", "12abc"}) {
    value = 9;
    EXPECT_FALSE(ParseInt(bad, &value, &error)) << "'" << bad << "'";
    EXPECT_EQ(value, 9);
    EXPECT_FALSE(error.empty());
  }
  EXPECT_FALSE(ParseInt("2147483648", &value, &error));
  EXPECT_TRUE(Contains(error, "out of range"));
}

TEST(CliParseTest, Uint64TakesDigitsOnly) {
  uint64_t value = 9;
  std::string error;
  ASSERT_TRUE(ParseUint64("18446744073709551615", &value, &error)) << error;
  EXPECT_EQ(value, UINT64_MAX);
  for (const char* bad : {"", "-1", "+1", " 1", "1e3", "seed"}) {
    value = 9;
    EXPECT_FALSE(ParseUint64(bad, &value, &error)) << "'" << bad << "'";
    EXPECT_EQ(value, 9u);
  }
  EXPECT_FALSE(ParseUint64("18446744073709551616", &value, &error));
  EXPECT_TRUE(Contains(error, "out of range"));
}

TEST(CliParseTest, DoubleIsFiniteAndWhole) {
  double value = 9.0;
  std::string error;
  ASSERT_TRUE(ParseDouble("-0.5", &value, &error)) << error;
  EXPECT_EQ(value, -0.5);
  ASSERT_TRUE(ParseDouble("2e-3", &value, &error)) << error;
  EXPECT_DOUBLE_EQ(value, 0.002);
  ASSERT_TRUE(ParseDouble("7", &value, &error)) << error;
  EXPECT_EQ(value, 7.0);
  for (const char* bad : {"", "inf", "nan", "-inf", "1.5x", " 1", "1,5", "1e999"}) {
    value = 9.0;
    EXPECT_FALSE(ParseDouble(bad, &value, &error)) << "'" << bad << "'";
    EXPECT_EQ(value, 9.0);
  }
}

}  // namespace
}  // namespace ariadne::tools
