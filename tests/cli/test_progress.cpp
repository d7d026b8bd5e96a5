// The progress meter (cli/progress.hpp) on a fake clock: ETA arithmetic, the per-interval
// throttling of non-terminal output, the terminal line, -q.
#include "cli/progress.hpp"

#include <catch2/catch.hpp>

#include <algorithm>
#include <sstream>
#include <string>
#include <vector>

using gran::cli::format_duration;
using gran::cli::Progress;
using gran::cli::ProgressOptions;

namespace {
struct Fake {
  double t = 0;
  std::ostringstream out;
  ProgressOptions opt(bool terminal, double interval = 60) {
    ProgressOptions o;
    o.terminal = terminal;
    o.interval_s = interval;
    o.clock = [this] { return t; };
    return o;
  }
};
std::vector<std::string> lines(const std::string& s) {
  std::vector<std::string> v;
  std::istringstream is(s);
  for (std::string l; std::getline(is, l);) v.push_back(l);
  return v;
}
bool has(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }
}  // namespace

TEST_CASE("progress: durations are printed in the largest fitting units", "[progress]") {
  CHECK(format_duration(0.42) == "0.4s");
  CHECK(format_duration(9.94) == "9.9s");
  CHECK(format_duration(42.4) == "42s");
  CHECK(format_duration(187) == "3m07s");   // 3*60 + 7
  CHECK(format_duration(7500) == "2h05m");  // 2*3600 + 5*60
  CHECK(format_duration(-1) == "--");
}

TEST_CASE("progress: ETA is the remaining work at the stage's mean rate so far", "[progress]") {
  Fake f;
  Progress p("tool", f.out, f.opt(false));
  f.t = 100;  // the clock's origin is arbitrary
  p.stage("estimates", 100, "estimates");
  CHECK(p.line() == "estimates: 0/100 estimates (0%), elapsed 0.0s, ETA --");  // no rate yet
  f.t = 110;
  p.update(25, "q/p frame 3");
  // 25 in 10 s: 2.5/s, 75 left -> 30 s
  CHECK(p.line() == "estimates: 25/100 estimates (25%), elapsed 10s, ETA 30s, q/p frame 3");
  f.t = 190;
  p.update(30);  // 30 in 90 s: 70 left / (30/90 per s) = 210 s
  CHECK(p.line() == "estimates: 30/100 estimates (30%), elapsed 1m30s, ETA 3m30s");

  SECTION("a resumed stage does not count what was done before it in the rate") {
    p.stage("forward loading", 30, "% strain", 2, 10);  // resumed at 10 % of 30 %
    f.t = 210;
    p.update(20);  // 10 % in 20 s: 10 % left -> 20 s
    CHECK(p.line() == "forward loading: 20.00/30.00 % strain (67%), elapsed 20s, ETA 20s");
  }
  SECTION("restart_rate counts the rate from a reset measure") {
    p.stage("seizing", 1);
    f.t = 290;  // 100 s of a criterion moving away, then reset
    p.restart_rate(0);
    f.t = 300;
    p.update(0.5);  // half in 10 s since the reset -> 10 s left; elapsed counts the stage
    CHECK(p.line() == "seizing: 50%, elapsed 1m50s, ETA 10s");
    f.t = 390;
    p.update(0.5);  // half in 100 s since the reset -> 100 s
    CHECK(p.line() == "seizing: 50%, elapsed 3m20s, ETA 1m40s");
  }
  SECTION("an unknown total has no percent and no ETA") {
    p.stage("steps", 0, "steps");
    f.t = 200;
    p.update(1000);
    CHECK(p.line() == "steps: 1000 steps, elapsed 10s, ETA --");
  }
}

TEST_CASE("progress: not a terminal, at most one line per interval and the stage's final line", "[progress]") {
  Fake f;
  Progress p("entropy-estimate", f.out, f.opt(false, 60));
  p.stage("estimates", 150, "estimates");
  CHECK(f.out.str().empty());  // nothing until an interval has passed
  for (int k = 1; k <= 150; ++k) {  // one estimate a second for 2.5 minutes
    f.t = k;
    p.update(k, "frame " + std::to_string(k));
  }
  p.finish("150 records");
  const auto v = lines(f.out.str());
  REQUIRE(v.size() == 3);  // at 60 s, at 120 s, the end
  CHECK(v[0] == "entropy-estimate: estimates: 60/150 estimates (40%), elapsed 1m00s, ETA 1m30s, frame 60");
  CHECK(v[1] == "entropy-estimate: estimates: 120/150 estimates (80%), elapsed 2m00s, ETA 30s, frame 120");
  CHECK(v[2] == "entropy-estimate: estimates: done 150/150 estimates in 2m30s, 150 records");
  CHECK(!has(f.out.str(), "\r"));
  CHECK(!has(f.out.str(), "\033"));

  SECTION("short stages give one line each; the throttle restarts with each stage") {
    f.out.str("");
    for (const char* name : {"compaction", "seizing", "relaxation"}) {
      p.stage(name, 1);
      for (int k = 1; k <= 50; ++k) {  // 50 s each: below the interval
        f.t += 1;
        p.update(k / 50.0);
      }
    }
    p.finish();
    const auto w = lines(f.out.str());
    REQUIRE(w.size() == 3);
    CHECK(w[0] == "entropy-estimate: compaction: done in 50s");
    CHECK(w[2] == "entropy-estimate: relaxation: done in 50s");
  }
  SECTION("a message is a plain line, not throttled") {
    f.out.str("");
    p.stage("estimates", 10, "estimates");
    p.message("warning: something");
    CHECK(f.out.str() == "entropy-estimate: warning: something\n");
  }
  SECTION("with a subject (the tool's output) every line names it after the tool") {
    f.out.str("");
    p.set_subject("results/dense/entropy.json");
    p.stage("estimates", 4, "estimates");
    p.message("warning: something");
    f.t += 2;
    p.finish();
    const auto w = lines(f.out.str());
    REQUIRE(w.size() == 2);
    CHECK(w[0] == "entropy-estimate: results/dense/entropy.json: warning: something");
    CHECK(w[1] == "entropy-estimate: results/dense/entropy.json: estimates: done 4/4 estimates in 2.0s");
    f.out.str("");
    p.message("wrote results/dense/entropy.json (20 quantities)");  // names it already
    CHECK(f.out.str() == "entropy-estimate: wrote results/dense/entropy.json (20 quantities)\n");
  }
}

TEST_CASE("progress: on a terminal one line is rewritten in place", "[progress]") {
  Fake f;
  Progress p("topo-voids", f.out, f.opt(true));
  p.stage("voids", 10, "frames");
  for (int k = 1; k <= 10; ++k) {  // a frame every 0.1 s, redrawn at most every 0.25 s
    f.t = 0.1 * k;
    p.update(k);
  }
  const std::string s = f.out.str();
  const auto draws = std::count(s.begin(), s.end(), '\r');
  CHECK(draws >= 4);  // the stage's first line, then about every 0.25 s
  CHECK(draws <= 5);
  CHECK(std::count(s.begin(), s.end(), '\n') == 0);  // one line, never terminated while running
  CHECK(has(s, "\rtopo-voids: voids: 0/10 frames (0%), elapsed 0.0s, ETA --\033[K"));
  p.message("note");  // clears the line, prints, redraws it
  const std::string m = f.out.str().substr(s.size());
  CHECK(m.rfind("\r\033[Ktopo-voids: note\ntopo-voids: voids: ", 0) == 0);
  f.t = 1.5;
  p.finish();
  const std::string e = f.out.str();
  CHECK(e.substr(e.rfind('\r')) == "\rtopo-voids: voids: done 10/10 frames in 1.5s\033[K\n");  // the final line stays
}

TEST_CASE("progress: -q prints nothing, and an unfinished terminal line is ended", "[progress]") {
  Fake f;
  {
    ProgressOptions o = f.opt(true);
    o.enabled = false;
    Progress p("t", f.out, o);
    p.stage("a", 10, "x");
    f.t = 100;
    p.update(5);
    p.finish();
  }
  CHECK(f.out.str().empty());
  {
    Progress p("t", f.out, f.opt(true));
    p.stage("a", 10, "x");  // drawn, then an error unwinds the tool
  }
  const std::string s = f.out.str();
  CHECK(s.back() == '\n');  // the error message that follows starts on its own line
}
