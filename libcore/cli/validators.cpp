#include "cli/validators.hpp"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "base/errors.hpp"

namespace gran::cli {
namespace {

// "in [lo, hi]", "> 0", ">= 0" (infinite bounds are open ends: the value itself must be finite)
std::string bounds_text(double lo, double hi, unsigned open) {
  const bool has_lo = std::isfinite(lo), has_hi = std::isfinite(hi);
  if (has_lo && has_hi)
    return std::string("in ") + ((open & kOpenLow) ? "(" : "[") + format_number(lo) + ", " + format_number(hi) +
           ((open & kOpenHigh) ? ")" : "]");
  if (has_lo) return ((open & kOpenLow) ? "> " : ">= ") + format_number(lo);
  if (has_hi) return ((open & kOpenHigh) ? "< " : "<= ") + format_number(hi);
  return "";
}

std::string trimmed(const std::string& s) {
  const auto a = s.find_first_not_of(" \t");
  if (a == std::string::npos) return "";
  const auto b = s.find_last_not_of(" \t");
  return s.substr(a, b - a + 1);
}

// Decimal text of an integer (optional sign, digits, no leading zero: CLI11 converts with base 0,
// which reads "010" as octal 8 and "0x10" as 16), or "" if `t` is not one.
std::string decimal_integer(const std::string& t) {
  std::size_t k = 0;
  if (k < t.size() && (t[k] == '+' || t[k] == '-')) ++k;
  if (k == t.size()) return "";
  for (std::size_t i = k; i < t.size(); ++i)
    if (t[i] < '0' || t[i] > '9') return "";
  if (t[k] == '0' && t.size() > k + 1) return "";
  return t;
}

}  // namespace

std::string format_number(double x) {
  char b[64];
  std::snprintf(b, sizeof b, "%g", x);
  return b;
}

std::string real_problem(const std::string& text, double lo, double hi, unsigned open) {
  const std::string want = "must be a finite number" + std::string(bounds_text(lo, hi, open).empty() ? "" : " ") +
                           bounds_text(lo, hi, open);
  const std::string t = trimmed(text);
  if (t.empty()) return want + ", got an empty value";
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(t.c_str(), &end);
  if (end != t.c_str() + t.size()) return want + ", got '" + text + "'";
  if (!std::isfinite(v)) return want + ", got " + t;  // nan, inf, or beyond the double range
  const bool low_ok = (open & kOpenLow) ? v > lo : v >= lo;
  const bool high_ok = (open & kOpenHigh) ? v < hi : v <= hi;
  if (!low_ok || !high_ok) return want + ", got " + format_number(v);
  return "";
}

std::string integer_problem(const std::string& text, long long lo, long long hi) {
  const std::string want = "must be an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
  const std::string t = trimmed(text);
  if (t.empty()) return want + ", got an empty value";
  const std::string c = decimal_integer(t);
  if (c.empty()) return want + " (decimal, no leading zero), got '" + text + "'";
  errno = 0;
  const long long v = std::strtoll(c.c_str(), nullptr, 10);
  if (errno == ERANGE || v < lo || v > hi) return want + ", got " + t;
  return "";
}

CLI::Validator Real(double lo, double hi, unsigned open) {
  return CLI::Validator([lo, hi, open](std::string& s) { return real_problem(s, lo, hi, open); },
                        bounds_text(lo, hi, open));
}

CLI::Validator Integer(long long lo, long long hi) {
  return CLI::Validator([lo, hi](std::string& s) { return integer_problem(s, lo, hi); },
                        "in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
}

CLI::Validator Seed() { return Integer(0, kMaxSeed); }

double parse_real(const std::string& option, const std::string& text, double lo, double hi, unsigned open) {
  const std::string why = real_problem(text, lo, hi, open);
  if (!why.empty()) throw UsageError(option + ": " + why);
  return std::strtod(trimmed(text).c_str(), nullptr);
}

std::vector<std::size_t> parse_index_list(const std::string& option, const std::string& text, std::size_t count) {
  std::vector<std::size_t> out;
  const std::string range = count ? "0.." + std::to_string(count - 1) : "none";
  auto index = [&](const std::string& item, const std::string& t) -> unsigned long long {
    const std::string c = decimal_integer(trimmed(t));
    if (c.empty() || c[0] == '-')
      throw UsageError(option + ": '" + item + "' is not a frame index or A-B range of indices (>= 0)");
    errno = 0;
    const unsigned long long v = std::strtoull(c.c_str(), nullptr, 10);
    return errno == ERANGE ? ~0ULL : v;
  };
  auto existing = [&](unsigned long long v, const std::string& t) {
    if (v >= count) throw UsageError(option + ": frame " + trimmed(t) + " does not exist (frames " + range + ")");
    return static_cast<std::size_t>(v);
  };
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = text.find(',', start);
    const std::string item = text.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    if (trimmed(item).empty()) throw UsageError(option + ": empty item in '" + text + "'");
    const std::size_t dash = item.find('-', item.find_first_not_of(" \t") + 1);  // a leading '-' is a sign
    if (dash == std::string::npos) {
      out.push_back(existing(index(item, item), item));
    } else {
      const std::string ta = item.substr(0, dash), tb = item.substr(dash + 1);
      const unsigned long long a = index(item, ta), b = index(item, tb);
      if (a > b) throw UsageError(option + ": range " + trimmed(item) + " runs backwards (write the smaller index first)");
      existing(b, tb);
      for (std::size_t k = static_cast<std::size_t>(a); k <= static_cast<std::size_t>(b); ++k) out.push_back(k);
    }
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return out;
}

}  // namespace gran::cli
