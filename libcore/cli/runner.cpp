#include "cli/runner.hpp"

#include <unistd.h>

#include <csignal>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <new>

#include "io/atomic_file.hpp"
#include "io/provenance.hpp"
#include "io/sha256.hpp"

namespace gran::cli {
namespace {

volatile std::sig_atomic_t g_signal = 0;
volatile std::sig_atomic_t g_graceful = 0;

extern "C" void on_signal(int sig) {
  if (g_graceful && g_signal == 0) {  // first signal: ask the run loop to checkpoint and stop
    g_signal = sig;
    return;
  }
  io::remove_registered_temporaries();  // no half file survives
  std::signal(sig, SIG_DFL);
  std::raise(sig);
}

void install_handlers() {
  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  for (int s : {SIGINT, SIGTERM, SIGHUP}) sigaction(s, &sa, nullptr);
}

nlohmann::json scalar_json(const std::string& s) {
  if (s.empty()) return nullptr;
  char* end = nullptr;
  double v = std::strtod(s.c_str(), &end);
  if (end && *end == '\0') {
    long long iv = std::strtoll(s.c_str(), &end, 10);
    if (end && *end == '\0') return iv;
    return v;
  }
  if (s == "true") return true;
  if (s == "false") return false;
  return s;
}

}  // namespace

bool interrupt_requested() { return g_signal != 0; }
int interrupt_signal() { return static_cast<int>(g_signal); }

Context::Context(std::string tool, std::vector<std::string> argv, const CLI::App* app, int verbosity)
    : tool_(std::move(tool)), argv_(std::move(argv)), app_(app), verbosity_(verbosity), start_time_(io::utc_now()) {}

void Context::progress(const std::string& line) const {
  if (verbosity_ >= 1) std::cerr << tool_ << ": " << line << "\n";
}
void Context::debug(const std::string& line) const {
  if (verbosity_ >= 2) std::cerr << tool_ << ": " << line << "\n";
}
void Context::status(const std::string& line) const {
  if (verbosity_ < 1) return;
  if (::isatty(2)) std::cerr << "\r" << tool_ << ": " << line << "\033[K" << std::flush;
  else std::cerr << tool_ << ": " << line << "\n";
}
void Context::end_status() const {
  if (verbosity_ >= 1 && ::isatty(2)) std::cerr << "\n";
}

void Context::add_input(const std::string& path) {
  if (path == "-") {
    inputs_.push_back({{"path", "-"}, {"size", nullptr}, {"sha256", nullptr}});
    return;
  }
  std::uint64_t size = 0;
  std::string sum = io::sha256_file(path, &size);
  inputs_.push_back({{"path", path}, {"size", size}, {"sha256", sum}});
  try {
    io::merge_chain(upstream_, io::read_chain(path));
  } catch (const std::exception&) {
    // an unreadable chain is reported when the file itself is read
  }
}

nlohmann::json Context::options() const {
  nlohmann::json o = nlohmann::json::object();
  if (!app_) return o;
  for (const CLI::Option* opt : app_->get_options()) {
    std::string name = !opt->get_lnames().empty() ? opt->get_lnames()[0]
                       : !opt->get_name(true, false).empty() ? opt->get_name(true, false)
                       : (!opt->get_snames().empty() ? opt->get_snames()[0] : "");
    if (name.empty() || name == "help" || name == "version" || name == "config" || name == "verbose" || name == "quiet") continue;
    if (opt->get_type_size() == 0) {  // flag
      o[name] = opt->count() > 0;
      continue;
    }
    std::vector<std::string> vals = opt->count() > 0 ? opt->results() : std::vector<std::string>{};
    if (vals.empty()) {
      o[name] = scalar_json(opt->get_default_str());
    } else if (vals.size() == 1 && opt->get_expected_max() <= 1) {
      o[name] = scalar_json(vals[0]);
    } else {
      nlohmann::json a = nlohmann::json::array();
      for (auto& v : vals) a.push_back(scalar_json(v));
      o[name] = a;
    }
  }
  for (auto& [k, v] : extra_.items()) o[k] = v;
  return o;
}

nlohmann::json Context::provenance() const {
  nlohmann::json chain = upstream_;
  nlohmann::json rec = {{"tool", tool_},
                        {"version", toolkit_version()},
                        {"argv", argv_},
                        {"options", options()},
                        {"seed", has_seed_ ? nlohmann::json(seed_) : nlohmann::json(nullptr)},
                        {"inputs", inputs_},
                        {"libraries", io::library_versions()},
                        {"start", start_time_},
                        {"finish", io::utc_now()},
                        {"host", io::host_name()}};
  chain.push_back(rec);
  return chain;
}

void Context::enable_graceful_interrupt() const { g_graceful = 1; }

int run(int argc, char** argv, const std::string& name, const std::string& summary,
        const std::function<void(CLI::App&)>& declare, const std::function<int(Context&)>& body) {
  install_handlers();
  CLI::App app{summary, name};
  app.option_defaults()->always_capture_default();
  app.set_help_flag("-h,--help", "Print this help and exit");
  int verbose = 0;
  bool quiet = false;
  bool version = false;
  app.add_flag("-v,--verbose", verbose, "More progress detail on stderr (repeatable)");
  app.add_flag("-q,--quiet", quiet, "No progress on stderr (errors only)");
  app.add_flag("--version", version, "Print the toolkit version and exit");
  app.set_config("--config", "", "Read options from a TOML/INI file (command line wins)");
  app.footer("Exit status: 0 ok, 1 data or runtime error, 2 usage error.\n"
             "Units: reduced (d_s = 1, rho = 1, p0 = 1); stress and strain compression positive.");
  std::vector<std::string> args(argv, argv + argc);
  try {
    declare(app);
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp&) {
    std::cout << app.help();
    return 0;
  } catch (const CLI::CallForAllHelp&) {
    std::cout << app.help("", CLI::AppFormatMode::All);
    return 0;
  } catch (const CLI::ParseError& e) {
    if (version) {
      std::cout << name << " (granular toolkit) " << toolkit_version() << "\n";
      return 0;
    }
    std::cerr << name << ": " << e.what() << "\n" << name << ": run '" << name << " --help' for usage\n";
    return 2;
  } catch (const UsageError& e) {
    std::cerr << name << ": " << e.what() << "\n";
    return 2;
  }
  if (version) {
    std::cout << name << " (granular toolkit) " << toolkit_version() << "\n";
    return 0;
  }
  int rc = 0;
  try {
    Context ctx(name, args, &app, quiet ? 0 : 1 + verbose);
    rc = body(ctx);
  } catch (const UsageError& e) {
    std::cerr << name << ": " << e.what() << "\n";
    return 2;
  } catch (const DataError& e) {
    std::cerr << name << ": " << e.what() << "\n";
    return 1;
  } catch (const std::bad_alloc&) {
    std::cerr << name << ": out of memory\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << name << ": error: " << e.what() << "\n";
    return 1;
  } catch (...) {
    std::cerr << name << ": unknown error\n";
    return 1;
  }
  std::cout.flush();
  if (!std::cout) {
    std::cerr << name << ": stdout: write error\n";
    return 1;
  }
  return rc;
}

}  // namespace gran::cli
