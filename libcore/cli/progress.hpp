// Progress of a tool's long steps on stderr, with done/total, percent, elapsed time and ETA.
// One facility for every tool (Context::meter()); never writes to stdout, never touches outputs.
//
// Two modes, chosen by isatty(stderr):
//  - terminal: one line rewritten in place ("\r" ... ESC[K), at most every redraw_s seconds:
//      "gen-assembly: seizing  63%  elapsed 12s  ETA 7.1s  step 420000 unbalanced 0.16 (< 0.01)"
//    a finished stage leaves its final line; the next stage's line updates below it.
//  - otherwise (Slurm logs, make output, pipes): within a stage at most one line per interval_s
//    (default 60 s; GRAN_PROGRESS_INTERVAL=SECONDS overrides it), and always the stage's final
//    line, which says what was done and how long it took:
//      "entropy-estimate: estimates: done 1148/1148 estimates in 1m52s"
//    so a log has about one line per stage and per minute of work.
// ETA = (total - done) / rate, rate = (done - done at stage start) / elapsed: the mean rate of the
// stage so far (or since restart_rate); "ETA --" until there is a rate (nothing done yet) or when
// the total is unknown.
#pragma once
#include <functional>
#include <ostream>
#include <string>

namespace gran::cli {

struct ProgressOptions {
  bool enabled = true;      // false under -q
  bool terminal = false;    // rewrite one line in place (stderr is a terminal)
  double interval_s = 60;   // not a terminal: at most one line per interval within a stage
  double redraw_s = 0.25;   // terminal: redraw at most this often
  std::function<double()> clock;  // seconds, monotonic; empty: std::chrono::steady_clock
};

// The options of a tool run: enabled unless -q, terminal = isatty(2), interval from
// GRAN_PROGRESS_INTERVAL (seconds > 0; anything else is ignored and 60 s kept).
ProgressOptions progress_options_from_environment(bool enabled);

// "0.4s", "42s", "3m07s", "2h05m" (whole seconds above 10 s).
std::string format_duration(double seconds);

class Progress {
 public:
  Progress(std::string tool, std::ostream& out, ProgressOptions opt);
  ~Progress();  // breaks an unfinished terminal line, so a following error starts on its own line
  Progress(const Progress&) = delete;
  Progress& operator=(const Progress&) = delete;

  // Begin a stage (ends the current one first). `total` units named `unit` ("steps",
  // "estimates", "% strain"), shown with `decimals` decimals; unit "" shows the percent alone
  // (done and total are then a fraction, total 1). total <= 0: unknown (no percent, no ETA).
  // `start`: units already done (a resumed run), not counted in the rate.
  void stage(const std::string& name, double total, const std::string& unit = "", int decimals = 0,
             double start = 0);
  // `done` units of the current stage are done; `detail` says where it is ("frame 12").
  void update(double done, const std::string& detail = "");
  // The rate (and so the ETA) counts from here, at `done`: for a measure of progress that was
  // reset (e.g. a convergence criterion moved away from its target).
  void restart_rate(double done);
  // End the current stage, complete (done = total), with its final line ("NAME: done T/T unit
  // in 1m05s, summary"; the last detail when summary is empty). Nothing if no stage is open.
  void finish(const std::string& summary = "");
  // A plain line ("tool: line"), never rate-limited nor silenced (the caller decides, e.g. -q);
  // on a terminal the progress line is cleared first and redrawn after it.
  void message(const std::string& line);

  // What the tool is making (its first output), shown after the tool's name in every line,
  // "biaxial-load: results/dense/traj-007.h5: forward: 41%, ...", as the error messages name
  // their file: under make -j or in a Slurm log, lines of concurrent runs stay attributable.
  // A message() that names the subject itself ("wrote results/dense/traj-007.h5 ...") is not
  // prefixed with it a second time.
  void set_subject(const std::string& subject) {
    subject_ = subject;
    prefix_ = tool_ + ": " + subject;
  }

  // The line update() would show now (no "tool: " prefix); for tests.
  std::string line() const;

 private:
  double now() const;
  void emit(const std::string& text, bool final);
  std::string tool_;
  std::string subject_;
  std::string prefix_;  // "tool" or "tool: subject"
  std::ostream& out_;
  ProgressOptions opt_;
  bool open_ = false;       // a stage is running
  bool drawn_ = false;      // terminal: the line under the cursor is ours, unterminated
  std::string name_, unit_, detail_, drawn_text_;
  double total_ = 0, done_ = 0, start_done_ = 0;
  int decimals_ = 0;
  double t_stage_ = 0, t_rate_ = 0, t_line_ = -1e300;
};

}  // namespace gran::cli
