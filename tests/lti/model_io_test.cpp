// SPDX-License-Identifier: BSD-3-Clause
// Saving and loading a StateSpaceModel: bit-exact round trips of random models (random bit patterns
// over the whole exponent range, ±0, subnormals, ±inf), a file on disk, and every kind of malformed
// file failing with the line it is on.
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <random>
#include <string>

#include <gtest/gtest.h>
#include <Eigen/Core>

#include <ctrlkit/lti/model_io.hpp>
#include <data/subspace/sys4.hpp>

namespace {

namespace lti = ctrlkit::lti;

// Same shape and the same 64 bits in every entry (so -0 differs from 0, and NaN equals NaN).
bool same_bits(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  if (a.rows() != b.rows() || a.cols() != b.cols()) return false;
  for (Eigen::Index i = 0; i < a.size(); ++i)
    if (std::bit_cast<std::uint64_t>(a.data()[i]) != std::bit_cast<std::uint64_t>(b.data()[i])) return false;
  return true;
}

bool same_model(const lti::StateSpaceModel& a, const lti::StateSpaceModel& b) {
  return same_bits(a.A, b.A) && same_bits(a.B, b.B) && same_bits(a.C, b.C) && same_bits(a.D, b.D) &&
         same_bits(a.K, b.K) && same_bits(a.Q, b.Q) && same_bits(a.S, b.S) && same_bits(a.Rv, b.Rv) &&
         same_bits(a.R, b.R) && same_bits(a.x0, b.x0) &&
         std::bit_cast<std::uint64_t>(a.sample_time) == std::bit_cast<std::uint64_t>(b.sample_time);
}

// Any double but NaN: a uniformly random bit pattern (so every exponent, subnormals included), or one
// of the edge values in one draw out of four.
double any_double(std::mt19937_64& gen) {
  constexpr double special[] = {0.0,
                                -0.0,
                                std::numeric_limits<double>::denorm_min(),
                                -std::numeric_limits<double>::denorm_min(),
                                2.2250738585072009e-308,  // the largest subnormal
                                std::numeric_limits<double>::min(),
                                std::numeric_limits<double>::max(),
                                -std::numeric_limits<double>::max(),
                                std::numeric_limits<double>::infinity(),
                                -std::numeric_limits<double>::infinity(),
                                0.1,
                                1.0 / 3.0};
  if (gen() % 4 == 0) return special[gen() % std::size(special)];
  for (;;) {
    const double v = std::bit_cast<double>(gen());
    if (!std::isnan(v)) return v;
  }
}

Eigen::MatrixXd any_matrix(std::mt19937_64& gen, Eigen::Index rows, Eigen::Index cols) {
  Eigen::MatrixXd m(rows, cols);
  for (Eigen::Index i = 0; i < m.size(); ++i) m.data()[i] = any_double(gen);
  return m;
}

lti::StateSpaceModel any_model(std::mt19937_64& gen) {
  const auto n = static_cast<Eigen::Index>(gen() % 5), m = static_cast<Eigen::Index>(gen() % 3),
             p = static_cast<Eigen::Index>(1 + gen() % 3);
  lti::StateSpaceModel s;
  s.A = any_matrix(gen, n, n);
  s.B = any_matrix(gen, n, m);
  s.C = any_matrix(gen, p, n);
  s.D = any_matrix(gen, p, m);
  if (gen() % 2 == 0) {  // the noise model, estimated or not
    s.K = any_matrix(gen, n, p);
    s.Q = any_matrix(gen, n, n);
    s.S = any_matrix(gen, n, p);
    s.Rv = any_matrix(gen, p, p);
    s.R = any_matrix(gen, p, p);
  }
  if (gen() % 3 != 0) s.x0 = any_matrix(gen, n, 1);
  const double ts[] = {0.0, 1.0, 0.1, std::numeric_limits<double>::denorm_min(), 1e300};
  s.sample_time = ts[gen() % std::size(ts)];
  return s;
}

TEST(StateSpaceModelIo, RandomModelsRoundTripBitExactly) {
  std::mt19937_64 gen{20261217};
  for (int trial = 0; trial < 300; ++trial) {
    const lti::StateSpaceModel m = any_model(gen);
    const std::string text = lti::write_state_space(m);
    const lti::StateSpaceModel back = lti::parse_state_space(text);
    ASSERT_TRUE(same_model(m, back)) << "trial " << trial << ":\n" << text;
    EXPECT_EQ(lti::write_state_space(back), text);  // and the text is a fixed point
  }
}

TEST(StateSpaceModelIo, NanIsKeptAsNan) {
  lti::StateSpaceModel m = ctrlkit::testing::sys4();
  m.A(1, 2) = std::numeric_limits<double>::quiet_NaN();
  const lti::StateSpaceModel back = lti::parse_state_space(lti::write_state_space(m));
  EXPECT_TRUE(std::isnan(back.A(1, 2)));
  EXPECT_EQ(back.A(0, 0), m.A(0, 0));
}

TEST(StateSpaceModelIo, SavedFileLoadsBack) {
  const lti::StateSpaceModel m = ctrlkit::testing::sys4();
  const std::string path = "ctrlkit_lti_model_io_test.txt";  // in the working directory (the build tree)
  lti::save_state_space(path, m);
  const lti::StateSpaceModel back = lti::load_state_space(path);
  std::remove(path.c_str());
  EXPECT_TRUE(same_model(m, back));
  // The shortest round-trip form: sys4's A(0, 0) is written with its 17 significant digits, 0 as "0".
  const std::string text = lti::write_state_space(m);
  EXPECT_NE(text.find("A 4 4\n2.1338888276554067 "), std::string::npos) << text;
  EXPECT_NE(text.find("sample_time 1\n"), std::string::npos);
  try {
    (void)lti::load_state_space(path);
    ADD_FAILURE() << "a removed file loaded";
  } catch (const ctrlkit::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("ctrlkit::lti::load_state_space: cannot open '" + path),
              std::string::npos)
        << e.what();
  }
}

void expect_parse_error(const std::string& text, const std::string& what) {
  try {
    (void)lti::parse_state_space(text, "model.txt");
    ADD_FAILURE() << "no exception, expected: " << what << "\n" << text;
  } catch (const ctrlkit::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
  }
}

// A small valid file (line numbers in the comments), altered one way at a time.
const std::string valid =
    "ctrlkit_state_space 1\n"  // 1
    "sample_time 0.5\n"        // 2
    "A 1 1\n"                  // 3
    "0.9\n"                    // 4
    "B 1 1\n"                  // 5
    "1\n"                      // 6
    "C 1 1\n"                  // 7
    "2\n"                      // 8
    "D 1 1\n"                  // 9
    "0\n"                      // 10
    "K 0 0\nQ 0 0\nS 0 0\nRv 0 0\nR 0 0\n"
    "x0 0 1\n"  // 16
    "end\n";    // 17

std::string replaced(std::string s, const std::string& from, const std::string& to) {
  s.replace(s.find(from), from.size(), to);
  return s;
}

TEST(StateSpaceModelIo, MalformedFilesNameTheLine) {
  const lti::StateSpaceModel ok = lti::parse_state_space(valid);
  EXPECT_EQ(ok.sample_time, 0.5);
  EXPECT_EQ(ok.C(0, 0), 2.0);
  EXPECT_EQ(ok.x0.size(), 0);
  // Comments and blank lines are skipped (and counted).
  EXPECT_TRUE(same_model(lti::parse_state_space("# saved by hand\n\n" + valid), ok));
  const std::string p = "ctrlkit::lti::parse_state_space: 'model.txt' line ";
  expect_parse_error(replaced(valid, "ctrlkit_state_space 1", "ctrlkit_state_space 2"),
                     p + "1: format version 2 is not supported (this ctrlkit reads version 1)");
  expect_parse_error(replaced(valid, "ctrlkit_state_space 1", "ctrlkit_sindy_model 1"),
                     p + "1: expected 'ctrlkit_state_space 1'");
  expect_parse_error("", "the file is empty");
  expect_parse_error(replaced(valid, "0.9\n", "0.9x\n"), p + "4: '0.9x' is not a number");
  expect_parse_error(replaced(valid, "2\n", "two\n"), p + "8: 'two' is not a number");
  expect_parse_error(replaced(valid, "0.9\n", "1e999\n"), p + "4: '1e999' is out of double's range");
  expect_parse_error(replaced(valid, "0.9\n", "0.9 1\n"), p + "4: A row 1: expected 1 numbers, got 2");
  expect_parse_error(replaced(valid, "C 1 1\n2\n", "C 1 2\n2 3\n"), p + "8: C: expected 1x1, got 1x2");
  expect_parse_error(replaced(valid, "Q 0 0", "Q 1 2\n7 8"), p + "13: Q: expected 1x1 (or 0x0), got 1x2");
  expect_parse_error(replaced(valid, "K 0 0", "K 2 1\n7\n8"), p + "13: K: expected 1x1 (or 0x0), got 2x1");
  expect_parse_error(replaced(valid, "x0 0 1", "x0 2 1\n1\n2"), p + "18: x0: expected 1x1 (or 0x1), got 2x1");
  expect_parse_error(replaced(valid, "sample_time 0.5", "sample_time -1"), p + "2: sample_time: expected 0");
  expect_parse_error(replaced(valid, "sample_time 0.5", "Ts 0.5"), p + "2: expected 'sample_time', got 'Ts'");
  expect_parse_error(replaced(valid, "B 1 1", "B -1 1"), p + "5: '-1' is not a count");
  expect_parse_error(replaced(valid, "B 1 1", "B 99999999 1"),
                     p + "5: B: 99999999x1 is larger than the file");
  expect_parse_error(valid + "A 1 1\n", p + "18: unexpected content after 'end'");
  // Truncated anywhere before the final "end": an error naming the end of the file, never a model.
  for (std::size_t cut = 0; cut + 4 < valid.size(); ++cut) {
    try {
      (void)lti::parse_state_space(valid.substr(0, cut), "model.txt");
      ADD_FAILURE() << "a file cut at " << cut << " loaded";
    } catch (const ctrlkit::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("ctrlkit::lti::parse_state_space: 'model.txt'"),
                std::string::npos);
    }
  }
  expect_parse_error(valid.substr(0, valid.find("D 1 1")),
                     p + "8: the file ends early (truncated?): expected 'D rows cols'");
}

}  // namespace
