// Numeric option checks shared by every tool. CLI11's own checks let bad numbers through:
// CLI::Range and CLI::PositiveNumber compare with < and >, so NaN passes every one of them and inf
// passes the open-ended ones; integers are read with strtoll(.., 0), so "010" is 8 and "0x10" 16
// while the provenance records 10 and a string; an unsigned seed "-1" wraps to 2^64 - 1. The checks
// here refuse all of these as usage errors (exit 2) with a plain message that prints the bounds
// with %g ("--d-large: 1e300 is not in [0.001, 1000]"), never 300 digits.
//
//   app.add_option("--mu", mu, "friction")->check(gran::cli::Real(0, 1e6));
//   app.add_option("--p0", p0, "mean stress")->check(gran::cli::Real(0, 1e6, gran::cli::kOpenLow));
//   app.add_option("-n,--count", n, "disks")->check(gran::cli::Integer(2, 100'000'000));
//   app.add_option("--seed", seed, "seed")->check(gran::cli::Seed());
//
// The same checks for values the tools parse themselves (comma lists, ranges) throw UsageError:
// parse_real, parse_index_list.
#pragma once
#include <CLI/CLI.hpp>

#include <cstddef>
#include <string>
#include <vector>

namespace gran::cli {

// Which ends of [lo, hi] are excluded.
enum Openness : unsigned { kClosed = 0, kOpenLow = 1, kOpenHigh = 2, kOpen = 3 };

// The largest seed accepted: seeds are recorded as JSON integers, read back as signed 64-bit.
inline constexpr long long kMaxSeed = 9223372036854775807LL;  // 2^63 - 1

// A number as %g (6 significant digits): 1.8e+308, 0.001, 30.
std::string format_number(double x);

// "" if `text` is a finite real number within the bounds, else what is wrong with it.
std::string real_problem(const std::string& text, double lo, double hi, unsigned open = kClosed);
// "" if `text` is a decimal integer within [lo, hi], else what is wrong with it.
std::string integer_problem(const std::string& text, long long lo, long long hi);

// CLI11 validators (applied to each element of a list option).
CLI::Validator Real(double lo, double hi, unsigned open = kClosed);
// A decimal integer in [lo, hi] without leading zeros (CLI11 would read "010" as octal 8 and
// "0x10" as 16, while the provenance records the text as 10 and a string).
CLI::Validator Integer(long long lo, long long hi);
// A random seed: decimal integer in 0 .. kMaxSeed.
CLI::Validator Seed();

// The same for text a tool splits itself; `option` names it in the message. Throws UsageError.
double parse_real(const std::string& option, const std::string& text, double lo, double hi,
                  unsigned open = kClosed);
// Frame indices "3", "0,2,5", "4-9" (inclusive A-B, A <= B) below `count`, in the order given.
// Refuses empty items, reversed ranges, negative or out-of-range indices.
std::vector<std::size_t> parse_index_list(const std::string& option, const std::string& text,
                                          std::size_t count);

}  // namespace gran::cli
