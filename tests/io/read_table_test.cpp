// SPDX-License-Identifier: BSD-3-Clause
// ctrlkit::io::read_table against hand-written tables (tests/io/data/README.md): every value is
// compared exactly (a decimal text has one nearest double, which std::from_chars must return), and
// every refused input is checked for the line, the column and the reason in its message.

#include <cfloat>
#include <cmath>
#include <limits>
#include <string>

#include <gtest/gtest.h>

#include <ctrlkit/io.hpp>

namespace {

using ctrlkit::io::parse_table;
using ctrlkit::io::read_table;
using ctrlkit::io::Separator;
using ctrlkit::io::TableOptions;

std::string data(const std::string& name) { return std::string(CTRLKIT_IO_TEST_DATA) + "/" + name; }

// The message of the ctrlkit::invalid_argument that `f` throws ("" if it throws none).
template <class F>
std::string error_of(F&& f) {
  try {
    (void)f();
  } catch (const ctrlkit::invalid_argument& e) {
    return e.what();
  }
  return "";
}

TEST(ReadTable, WhitespaceRecordWithCommentsAndBlankLines) {
  const auto t = read_table(data("whitespace.dat"), {.comment = "#%"});
  ASSERT_EQ(t.values.rows(), 2);
  ASSERT_EQ(t.values.cols(), 3);
  EXPECT_EQ(t.values(0, 0), 1.5);
  EXPECT_EQ(t.values(0, 1), -2.0);
  EXPECT_EQ(t.values(0, 2), 300.0);
  EXPECT_EQ(t.values(1, 0), -0.25);
  EXPECT_EQ(t.values(1, 1), 4.0);  // "+4"
  EXPECT_EQ(t.values(1, 2), 5.0);
  EXPECT_TRUE(t.columns.empty());
  EXPECT_FALSE(t.had_bom);
}

TEST(ReadTable, CommentCharactersAreOnlyThoseAsked) {
  // '%' is not a comment by default: the line is text, and the message says where.
  const std::string e = error_of([] { return read_table(data("whitespace.dat")); });
  EXPECT_NE(e.find("line 1, column 1"), std::string::npos) << e;
  EXPECT_NE(e.find("'%' is not a number"), std::string::npos) << e;
}

TEST(ReadTable, BomHeaderCrlfAndSubnormals) {
  const auto t = read_table(data("bom_header_crlf.csv"), {.header = true});
  EXPECT_TRUE(t.had_bom);
  ASSERT_EQ(t.columns.size(), 2u);
  EXPECT_EQ(t.columns[0], "t");  // no BOM bytes left in the first name
  EXPECT_EQ(t.columns[1], "x");  // no '\r' left in the last one
  ASSERT_EQ(t.values.rows(), 2);
  EXPECT_EQ(t.values(0, 1), std::numeric_limits<double>::denorm_min());  // 4.9e-324 rounds to it
  EXPECT_EQ(t.values(1, 1), -2.5e-310);
  EXPECT_EQ(std::fpclassify(t.values(1, 1)), FP_SUBNORMAL);
}

TEST(ReadTable, HeaderIsNeverGuessed) {
  const std::string e = error_of([] { return read_table(data("header_unannounced.csv")); });
  EXPECT_NE(e.find("ctrlkit::io::read_table"), std::string::npos) << e;
  EXPECT_NE(e.find("header_unannounced.csv' line 1, column 1"), std::string::npos) << e;
  EXPECT_NE(e.find("'t' is not a number"), std::string::npos) << e;
  EXPECT_NE(e.find("TableOptions::header = true"), std::string::npos) << e;
  const auto t = read_table(data("header_unannounced.csv"), {.header = true});
  EXPECT_EQ(t.columns, (std::vector<std::string>{"t", "x", "y"}));
  EXPECT_EQ(t.values.rows(), 1);
}

TEST(ReadTable, EmptyCellIsAnError) {
  const std::string e = error_of([] { return read_table(data("empty_cell.csv")); });
  EXPECT_NE(e.find("line 2, column 2 (character 5)"), std::string::npos) << e;
  EXPECT_NE(e.find("empty cell"), std::string::npos) << e;
}

TEST(ReadTable, TextCellIsAnError) {
  const std::string e = error_of([] { return read_table(data("text_cell.csv")); });
  EXPECT_NE(e.find("line 2, column 2"), std::string::npos) << e;
  EXPECT_NE(e.find("'abc' is not a number"), std::string::npos) << e;
  EXPECT_EQ(e.find("header"), std::string::npos) << "no header hint past the first row: " << e;
}

TEST(ReadTable, NonFiniteOnlyWhenAsked) {
  const std::string e = error_of([] { return read_table(data("nan_row.csv")); });
  EXPECT_NE(e.find("line 1, column 1"), std::string::npos) << e;
  EXPECT_NE(e.find("not a finite number"), std::string::npos) << e;
  const auto t = read_table(data("nan_row.csv"), {.allow_non_finite = true});
  ASSERT_EQ(t.values.rows(), 4);  // the nan row is kept, not dropped
  EXPECT_TRUE(std::isnan(t.values(0, 0)));
  EXPECT_EQ(t.values(3, 2), 5.0);
}

TEST(ReadTable, RaggedRowsAreAnError) {
  const std::string e = error_of([] { return read_table(data("ragged.csv")); });
  EXPECT_NE(e.find("line 2: expected 2 cells (as line 1), got 3"), std::string::npos) << e;
}

TEST(ReadTable, OutOfRangeIsAnError) {
  const std::string e = error_of([] { return read_table(data("overflow.csv")); });
  EXPECT_NE(e.find("line 1, column 2"), std::string::npos) << e;
  EXPECT_NE(e.find("'1e400' is out of the range of double"), std::string::npos) << e;
  // Below the smallest subnormal is out of range too (it is not silently zero).
  EXPECT_NE(error_of([] { return parse_table("1e-400\n"); }).find("out of the range"), std::string::npos);
}

TEST(ReadTable, OneRowIsATable) {
  const auto t = read_table(data("one_row.csv"));
  ASSERT_EQ(t.values.rows(), 1);
  EXPECT_EQ(t.values(0, 1), 1.0);
}

TEST(ReadTable, MissingFileIsNamed) {
  const std::string e = error_of([] { return read_table(data("no_such_file.csv")); });
  EXPECT_NE(e.find("cannot open"), std::string::npos) << e;
  EXPECT_NE(e.find("no_such_file.csv"), std::string::npos) << e;
}

TEST(ParseTable, NumbersAreReadWhole) {
  for (const char* bad : {"1e\n", "0x10\n", "1.5.2\n", "--1\n", "+\n", "1 e5\n", "inf\n", "1,2 3\n"}) {
    const std::string e = error_of([bad] { return parse_table(bad, {.separator = Separator::comma}); });
    EXPECT_NE(e.find("line 1"), std::string::npos) << "accepted '" << bad << "': " << e;
  }
  // Shortest round-trip texts give back the same double exactly.
  const auto t = parse_table("0.1,2.2250738585072014e-308,1.7976931348623157e308,-0\n");
  EXPECT_EQ(t.values(0, 0), 0.1);
  EXPECT_EQ(t.values(0, 1), DBL_MIN);
  EXPECT_EQ(t.values(0, 2), DBL_MAX);
  EXPECT_TRUE(std::signbit(t.values(0, 3)));
}

TEST(ParseTable, SeparatorsAndLineEnds) {
  const auto semi = parse_table("1; 2\n3 ;4", {.separator = Separator::semicolon});  // no final newline
  ASSERT_EQ(semi.values.rows(), 2);
  EXPECT_EQ(semi.values(1, 1), 4.0);
  // Automatic: commas when the first data line has one; spaces around cells are trimmed.
  const auto comma = parse_table("# c\n 1 ,\t2\r\n3,4\r\n");
  EXPECT_EQ(comma.values(0, 1), 2.0);
  EXPECT_EQ(comma.values(1, 0), 3.0);
  // A trailing comma is an empty last cell.
  EXPECT_NE(error_of([] { return parse_table("1,2,\n"); }).find("line 1, column 3"), std::string::npos);
  // Whitespace mode does not split at commas.
  EXPECT_NE(error_of([] {
              return parse_table("1,2 3\n", {.separator = Separator::whitespace});
            }).find("'1,2' is not a number"),
            std::string::npos);
}

TEST(ParseTable, EncodingAndEmptyInput) {
  EXPECT_NE(error_of([] {
              return parse_table(
                  "\xFF\xFE"
                  "1\n");
            }).find("UTF-16"),
            std::string::npos);
  EXPECT_NE(error_of([] { return parse_table(""); }).find("holds no data rows"), std::string::npos);
  EXPECT_NE(error_of([] { return parse_table("# only\n\n  \n"); }).find("holds no data rows"),
            std::string::npos);
  EXPECT_NE(error_of([] { return parse_table("t,x\n", {.header = true}); }).find("holds no data rows"),
            std::string::npos);
  EXPECT_NE(error_of([] { return parse_table("t,,x\n1,2,3\n", {.header = true}); }).find("empty column name"),
            std::string::npos);
  EXPECT_NE(error_of([] {
              return parse_table("t,x\n1,2,3\n", {.header = true});
            }).find("line 2: expected 2 cells (as the header), got 3"),
            std::string::npos);
  // A BOM anywhere but the start is just a bad cell.
  EXPECT_NE(error_of([] {
              return parse_table(
                  "1\n\xEF\xBB\xBF"
                  "2\n");
            }).find("line 2, column 1"),
            std::string::npos);
  const std::string nul("1\n\0\n", 4);
  EXPECT_NE(error_of([&nul] { return parse_table(nul); }).find("NUL"), std::string::npos);
}

}  // namespace
