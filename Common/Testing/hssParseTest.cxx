// hssParse.h: the numbers and CSV fields every reader shares, against values
// written out by hand.
#include "hssParse.h"

#include <gtest/gtest.h>

#include <cfloat>
#include <climits>
#include <fstream>

TEST(ParseFiniteNumber, TheWholeTextAsAFiniteNumber)
{
  double v = 0;
  EXPECT_TRUE(hss::ParseFiniteNumber("1.5", v));
  EXPECT_EQ(v, 1.5);
  EXPECT_TRUE(hss::ParseFiniteNumber("-2e-3", v));
  EXPECT_EQ(v, -0.002);
  EXPECT_TRUE(hss::ParseFiniteNumber("0x1p-2", v)); // hexadecimal: 1 * 2^-2
  EXPECT_EQ(v, 0.25);
  EXPECT_TRUE(hss::ParseFiniteNumber("+7", v));
  EXPECT_EQ(v, 7.0);
  // Too small for a normal double: the subnormal it rounds to.
  EXPECT_TRUE(hss::ParseFiniteNumber("1e-320", v));
  EXPECT_GT(v, 0.0);
  EXPECT_LT(v, DBL_MIN);
  for (const char* bad :
    { "", " 1", "1 ", "\t1", "1,", "nan", "inf", "-inf", "1e999", "abc", "1.5x", "--1" })
  {
    EXPECT_FALSE(hss::ParseFiniteNumber(bad, v)) << "'" << bad << "'";
  }
  const std::string nul("1\0"
                        "2",
    3); // a NUL inside is not the end
  EXPECT_FALSE(hss::ParseFiniteNumber(nul, v));
  // A range inside a longer buffer: only [begin, end) counts.
  const char* text = "12,34";
  EXPECT_TRUE(hss::ParseFiniteNumber(text, text + 2, v));
  EXPECT_EQ(v, 12.0);
  EXPECT_FALSE(hss::ParseFiniteNumber(text, text, v));
}

TEST(ParseInteger, TheWholeTextAsADecimalInteger)
{
  long long v = 0;
  EXPECT_TRUE(hss::ParseInteger("42", v));
  EXPECT_EQ(v, 42);
  EXPECT_TRUE(hss::ParseInteger("-7", v));
  EXPECT_EQ(v, -7);
  EXPECT_TRUE(hss::ParseInteger("9223372036854775807", v));
  EXPECT_EQ(v, LLONG_MAX);
  for (const char* bad : { "", " 1", "1 ", "1.0", "1e3", "0x10", "9223372036854775808", "x" })
  {
    EXPECT_FALSE(hss::ParseInteger(bad, v)) << "'" << bad << "'";
  }
  EXPECT_FALSE(hss::ParseInteger(std::string("1\0"
                                             "2",
                                   3),
    v));
}

TEST(Csv, FieldsTrimmedAndATrailingCommaIsAnEmptyField)
{
  EXPECT_EQ(hss::TrimBlanks(" \t a b \r"), "a b");
  EXPECT_EQ(hss::TrimBlanks(" \t\r"), "");
  const std::vector<std::string> want = { "t", "x", "y z", "" };
  EXPECT_EQ(hss::SplitCsvLine(" t, x ,\ty z\r,"), want);
  EXPECT_EQ(hss::SplitCsvLine("a"), std::vector<std::string>{ "a" });
  EXPECT_TRUE(hss::SplitCsvLine("").empty());
}

TEST(ReadTextFile, ContentsOrANamedError)
{
  const std::string path = testing::TempDir() + "hss-parse-test.txt";
  std::ofstream(path, std::ios::binary) << "a\nb";
  std::string text, error;
  ASSERT_TRUE(hss::ReadTextFile(path, text, error)) << error;
  EXPECT_EQ(text, "a\nb");
  EXPECT_FALSE(hss::ReadTextFile(path + ".missing", text, error));
  EXPECT_EQ(error, "cannot open '" + path + ".missing'");
}
