// Numeric option checks (libcore/cli/validators.hpp): NaN, inf, out-of-range and malformed
// numbers are refused with %g-formatted bounds; integers are decimal; seeds are 0 .. 2^63-1.
#include <catch2/catch.hpp>

#include <cmath>

#include "base/errors.hpp"
#include "cli/validators.hpp"

using namespace gran::cli;
using gran::UsageError;

namespace {
// Parses `args` into one option checked by `v`; returns "" or the CLI11 error text.
template <class T>
std::string parse(const CLI::Validator& v, std::vector<std::string> args, T& value) {
  CLI::App app;
  app.add_option("--x", value)->check(v);
  std::vector<std::string> reversed(args.rbegin(), args.rend());  // CLI11 parse(vector) takes them reversed
  try {
    app.parse(reversed);
  } catch (const CLI::ParseError& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST_CASE("format_number prints %g") {
  CHECK(format_number(1.7976931348623157e308) == "1.79769e+308");
  CHECK(format_number(0.001) == "0.001");
  CHECK(format_number(30) == "30");
  CHECK(format_number(1e-7) == "1e-07");
}

TEST_CASE("real_problem refuses non-finite, malformed and out-of-range numbers") {
  CHECK(real_problem("0.5", 0, 1) == "");
  CHECK(real_problem("1", 0, 1) == "");
  CHECK(real_problem("0", 0, 1) == "");
  CHECK(real_problem("nan", 0, 1) == "must be a finite number in [0, 1], got nan");
  CHECK(real_problem("NaN", -INFINITY, INFINITY) == "must be a finite number, got NaN");
  CHECK(real_problem("inf", 0, INFINITY, kOpenLow) == "must be a finite number > 0, got inf");
  CHECK(real_problem("-inf", -INFINITY, INFINITY) == "must be a finite number, got -inf");
  CHECK(real_problem("1e999", 0, INFINITY) == "must be a finite number >= 0, got 1e999");
  CHECK(real_problem("1.8e308", 0.001, 90) == "must be a finite number in [0.001, 90], got 1.8e308");  // > DBL_MAX
  CHECK(real_problem("1.5e308", 0.001, 90) == "must be a finite number in [0.001, 90], got 1.5e+308");
  CHECK(real_problem("0", 0, 1e6, kOpenLow) == "must be a finite number in (0, 1e+06], got 0");
  CHECK(real_problem("0.5", 0, 0.5, kOpen) == "must be a finite number in (0, 0.5), got 0.5");
  CHECK(real_problem("1x", 0, 1) == "must be a finite number in [0, 1], got '1x'");
  CHECK(real_problem("", 0, 1) == "must be a finite number in [0, 1], got an empty value");
  CHECK(real_problem("-1e-300", 0, 1) != "");
}

TEST_CASE("integer_problem accepts decimal integers in range only") {
  CHECK(integer_problem("5", 2, 10) == "");
  CHECK(integer_problem("010", 2, 10) == "must be an integer in [2, 10] (decimal, no leading zero), got '010'");
  CHECK(integer_problem("0", 0, 10) == "");
  CHECK(integer_problem("-3", -5, 10) == "");
  CHECK(integer_problem("+3", -5, 10) == "");
  CHECK(integer_problem("1", 2, 10) == "must be an integer in [2, 10], got 1");
  CHECK(integer_problem("1e3", 0, 10000) == "must be an integer in [0, 10000] (decimal, no leading zero), got '1e3'");
  CHECK(integer_problem("0x10", 0, 100) == "must be an integer in [0, 100] (decimal, no leading zero), got '0x10'");
  CHECK(integer_problem("2.5", 0, 10) != "");
  CHECK(integer_problem("nan", 0, 10) != "");
  CHECK(integer_problem("99999999999999999999", 0, kMaxSeed) ==
        "must be an integer in [0, 9223372036854775807], got 99999999999999999999");
}

TEST_CASE("CLI11 options: Real refuses what CLI::Range lets through") {
  double x = 0;
  CHECK(parse(Real(0.5, 0.999), {"--x", "0.9"}, x) == "");
  CHECK(x == 0.9);
  const std::string e = parse(Real(0.5, 0.999), {"--x", "nan"}, x);
  CHECK(e == "--x: must be a finite number in [0.5, 0.999], got nan");
  // CLI::Range accepts NaN (every comparison with NaN is false): the reason for these checks
  double y = 0;
  CHECK(parse(CLI::Range(0.5, 0.999), {"--x", "nan"}, y) == "");
  CHECK(std::isnan(y));
}

TEST_CASE("CLI11 options: list elements are each checked") {
  CLI::App app;
  std::vector<double> v;
  app.add_option("--x", v)->delimiter(',')->check(Real(0, 90));
  app.parse(std::vector<std::string>{"0,1,2", "--x"});
  CHECK(v == std::vector<double>{0, 1, 2});
  CLI::App bad;
  bad.add_option("--x", v)->delimiter(',')->check(Real(0, 90));
  CHECK_THROWS_WITH(bad.parse(std::vector<std::string>{"0,nan,2", "--x"}),
                    "--x: must be a finite number in [0, 90], got nan");
}

TEST_CASE("CLI11 options: Integer refuses octal-looking text, Seed negative and oversized seeds") {
  int n = 0;
  CHECK(parse(Integer(2, 100), {"--x", "10"}, n) == "");
  CHECK(n == 10);
  CHECK(parse(Integer(2, 100), {"--x", "010"}, n) != "");
  int octal = 0;
  CHECK(parse(CLI::Validator(), {"--x", "010"}, octal) == "");
  CHECK(octal == 8);  // what CLI11 alone does
  unsigned long long seed = 7;
  CHECK(parse(Seed(), {"--x", "-1"}, seed) == "--x: must be an integer in [0, 9223372036854775807], got -1");
  CHECK(parse(Seed(), {"--x", "18446744073709551616"}, seed) != "");
  CHECK(parse(Seed(), {"--x", "9223372036854775808"}, seed) != "");
  CHECK(parse(Seed(), {"--x", "9223372036854775807"}, seed) == "");
  CHECK(seed == 9223372036854775807ULL);
  unsigned long long wrapped = 0;
  CHECK(parse(CLI::Validator(), {"--x", "-1"}, wrapped) == "");  // what CLI11 alone does
  CHECK(wrapped == 18446744073709551615ULL);
}

TEST_CASE("parse_real and parse_index_list throw usage errors") {
  CHECK(parse_real("--w", "0.5", 0, 1, kOpenLow) == 0.5);
  CHECK_THROWS_AS(parse_real("--w", "nan", 0, 1), UsageError);
  CHECK_THROWS_WITH(parse_real("--w", "inf", 0, 1), "--w: must be a finite number in [0, 1], got inf");
  CHECK(parse_index_list("--snapshots", "0,2-4,1", 5) == std::vector<std::size_t>{0, 2, 3, 4, 1});
  CHECK(parse_index_list("--snapshots", "3", 5) == std::vector<std::size_t>{3});
  CHECK_THROWS_WITH(parse_index_list("--snapshots", "5-2", 10),
                    "--snapshots: range 5-2 runs backwards (write the smaller index first)");
  CHECK_THROWS_WITH(parse_index_list("--snapshots", "7", 5), "--snapshots: frame 7 does not exist (frames 0..4)");
  CHECK_THROWS_WITH(parse_index_list("--snapshots", "3-7", 5), "--snapshots: frame 7 does not exist (frames 0..4)");
  CHECK_THROWS_WITH(parse_index_list("--snapshots", "9-7", 5),  // backwards is said first
                    "--snapshots: range 9-7 runs backwards (write the smaller index first)");
  CHECK_THROWS_WITH(parse_index_list("--snapshots", "-1", 5),
                    "--snapshots: '-1' is not a frame index or A-B range of indices (>= 0)");
  CHECK_THROWS_WITH(parse_index_list("--snapshots", "1,,2", 5), "--snapshots: empty item in '1,,2'");
  CHECK_THROWS_AS(parse_index_list("--snapshots", "a-b", 5), UsageError);
  CHECK_THROWS_AS(parse_index_list("--snapshots", "1.5", 5), UsageError);
  CHECK_THROWS_AS(parse_index_list("--snapshots", "0-99999999999999999999", 5), UsageError);
}
