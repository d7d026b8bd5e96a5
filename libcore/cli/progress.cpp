#include "cli/progress.hpp"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>

namespace gran::cli {

ProgressOptions progress_options_from_environment(bool enabled) {
  ProgressOptions o;
  o.enabled = enabled;
  o.terminal = ::isatty(2) == 1;
  if (const char* s = std::getenv("GRAN_PROGRESS_INTERVAL")) {
    char* end = nullptr;
    const double v = std::strtod(s, &end);
    if (end != s && *end == '\0' && std::isfinite(v) && v > 0) o.interval_s = v;
  }
  return o;
}

std::string format_duration(double s) {
  char b[32];
  if (!std::isfinite(s) || s < 0) return "--";
  if (s < 10) {
    std::snprintf(b, sizeof b, "%.1fs", s);
    return b;
  }
  const long t = std::lround(s);
  if (t < 60) std::snprintf(b, sizeof b, "%lds", t);
  else if (t < 3600) std::snprintf(b, sizeof b, "%ldm%02lds", t / 60, t % 60);
  else std::snprintf(b, sizeof b, "%ldh%02ldm", t / 3600, t / 60 % 60);
  return b;
}

namespace {
std::string fixed(double v, int decimals) {
  char b[48];
  std::snprintf(b, sizeof b, "%.*f", std::clamp(decimals, 0, 6), v);
  return b;
}
}  // namespace

Progress::Progress(std::string tool, std::ostream& out, ProgressOptions opt)
    : tool_(std::move(tool)), prefix_(tool_), out_(out), opt_(std::move(opt)) {}

Progress::~Progress() {
  if (drawn_) out_ << "\n" << std::flush;
}

double Progress::now() const {
  if (opt_.clock) return opt_.clock();
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

void Progress::stage(const std::string& name, double total, const std::string& unit, int decimals, double start) {
  finish();
  open_ = true;
  name_ = name;
  unit_ = unit;
  detail_.clear();
  total_ = total;
  decimals_ = decimals;
  done_ = start_done_ = start;
  t_stage_ = t_rate_ = now();
  if (opt_.terminal) {
    t_line_ = -1e300;
    update(start);  // shows the stage and its total at once
  } else {
    t_line_ = t_stage_;  // the first periodic line comes one interval into the stage
  }
}

std::string Progress::line() const {
  const double t = now(), elapsed = t - t_stage_;
  std::string s = name_ + ": ";
  const bool known = total_ > 0;
  const bool percent_only = unit_.empty();
  if (!percent_only) {
    s += fixed(done_, decimals_);
    if (known) s += "/" + fixed(total_, decimals_);
    s += " " + unit_;
  }
  if (known) {
    const double pct = 100 * std::clamp(done_ / total_, 0.0, 1.0);
    s += percent_only ? fixed(pct, 0) + "%" : " (" + fixed(pct, 0) + "%)";
  }
  s += ", elapsed " + format_duration(elapsed) + ", ETA ";
  const double rate = t > t_rate_ ? (done_ - start_done_) / (t - t_rate_) : 0;
  s += known && rate > 0 ? format_duration(std::max(0.0, total_ - done_) / rate) : "--";
  if (!detail_.empty()) s += ", " + detail_;
  return s;
}

// Every line goes out in one write: stderr is unbuffered, and runs sharing a log (make -j,
// Slurm steps) would otherwise interleave inside a line.
void Progress::emit(const std::string& text, bool final) {
  std::string s;
  if (opt_.terminal) {
    s = "\r" + prefix_ + ": " + text + "\033[K";
    if (final) s += "\n";
    drawn_ = !final;
    drawn_text_ = final ? std::string() : text;
  } else {
    s = prefix_ + ": " + text + "\n";
  }
  out_ << s << std::flush;
}

void Progress::update(double done, const std::string& detail) {
  if (!open_) return;
  done_ = done;
  detail_ = detail;
  if (!opt_.enabled) return;
  const double t = now();
  if (t - t_line_ < (opt_.terminal ? opt_.redraw_s : opt_.interval_s)) return;
  t_line_ = t;
  emit(line(), false);
}

void Progress::restart_rate(double done) {
  start_done_ = done;
  t_rate_ = now();
}

void Progress::finish(const std::string& summary) {
  if (!open_) return;
  open_ = false;
  if (total_ > 0) done_ = total_;  // a finished stage is complete
  if (!opt_.enabled) return;
  std::string s = name_ + ": done";
  if (!unit_.empty()) {
    s += " " + fixed(done_, decimals_);
    if (total_ > 0) s += "/" + fixed(total_, decimals_);
    s += " " + unit_;
  }
  s += " in " + format_duration(now() - t_stage_);
  const std::string& tail = summary.empty() ? detail_ : summary;
  if (!tail.empty()) s += ", " + tail;
  t_line_ = now();
  emit(s, true);
}

void Progress::message(const std::string& line) {
  const bool names_subject = !subject_.empty() && line.find(subject_) != std::string::npos;
  std::string s = drawn_ ? "\r\033[K" : "";
  s += (names_subject ? tool_ : prefix_) + ": " + line + "\n";
  if (drawn_) s += prefix_ + ": " + drawn_text_ + "\033[K";
  out_ << s << std::flush;
}

}  // namespace gran::cli
