// Test double for the shared runner: --mode ok|data|usage|crash|write selects what the body does.
#include <unistd.h>

#include <csignal>
#include <iostream>

#include "cli/runner.hpp"
#include "formats/h5md.hpp"
#include "io/h5.hpp"

int main(int argc, char** argv) {
  std::string mode = "ok", out;
  double x = 1.5;
  int count_large = -1;  // -1 = "auto": resolved below, recorded once under the option's spelling
  std::vector<std::string> empty_list, pairs{"20:25", "25:30"};
  return gran::cli::run(argc, argv, "runner-probe", "Exercise the shared tool runner",
      [&](CLI::App& app) {
        app.add_option("--mode", mode, "ok, data, usage, crash or write");
        app.add_option("-x", x, "a number")->check(CLI::PositiveNumber);
        app.add_option("-o,--output", out, "output file (write mode)");
        app.add_option("--count-large", count_large, "a parameter resolved by the body when -1");
        app.add_option("--empty-list", empty_list, "a list option left empty");
        app.add_option("--pairs", pairs, "a list option with a default");
      },
      [&](gran::cli::Context& ctx) {
        if (count_large < 0) ctx.extra_parameters()["count_large"] = 7;
        if (mode == "data") throw gran::DataError("in.h5", "bad things");
        if (mode == "usage") throw gran::UsageError("--mode usage: contradictory options");
        if (mode == "crash") throw std::runtime_error("boom");
        if (mode == "hang") {  // a writer is open when the signal arrives
          gran::io::H5Writer w(out);
          w.write("/data", std::vector<double>(10, x));
          std::cerr << "runner-probe: writing\n";
          for (int i = 0; i < 300; ++i) usleep(100000);
          w.commit();
        }
        if (mode == "sigcommit") {  // a SIGTERM arrives once the outputs are prepared: none is written
          ctx.add_output(out, gran::cli::Context::Format::kHdf5);
          ctx.enable_graceful_interrupt();
          gran::io::H5Writer w(out);
          w.write("/data", std::vector<double>(10, x));
          w.commit();
          std::raise(SIGTERM);
          return 0;
        }
        if (mode == "write") {
          gran::io::H5Writer w(out);
          gran::h5md::write_header(w, "runner-probe");
          w.write_string("/provenance", ctx.provenance().dump());
          w.write("/data", std::vector<double>(10, x));
          if (x > 2) throw gran::DataError(out, "failed after partial write");
          w.commit();
        }
        std::cout << ctx.options().dump() << "\n";
        return 0;
      });
}
