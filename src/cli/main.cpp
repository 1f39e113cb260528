// pmlab: photon maps with pluggable spatial indexes. Exit codes follow the
// CLI contract: 0 success, 2 usage error, 1 input or runtime error.
#include <CLI/CLI.hpp>

#include <iostream>
#include <new>

#include "base/error.h"
#include "cli/cli_common.h"

int main(int argc, char** argv) {
  CLI::App app{"pmlab: a performance-study framework for photon maps with pluggable indexes"};
  app.require_subcommand(1);
  app.option_defaults()->always_capture_default();
  pmlab::cli::add_scene_command(app);
  pmlab::cli::add_knn_command(app);
  pmlab::cli::add_trace_command(app);
  pmlab::cli::add_partition_command(app);
  pmlab::cli::add_irradiance_command(app);
  pmlab::cli::add_render_command(app);
  pmlab::cli::add_reference_command(app);
  pmlab::cli::add_sweep_command(app);
  pmlab::cli::add_info_command(app);
  pmlab::cli::add_samples_command(app);
  pmlab::cli::add_compare_command(app);
  pmlab::cli::add_stats_command(app);
  try {
    try {
      app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
      int code = app.exit(e);  // --help: printed on stdout
      if (code != 0) return 2;
    }
    pmlab::cli::check_stdout();  // a cut stdout is a failure, never exit 0
  } catch (const pmlab::ParamError& e) {
    std::cerr << "pmlab: " << pmlab::cli::flag_name(e.param()) << e.detail() << "\n";
    return 2;
  } catch (const pmlab::UsageError& e) {
    std::cerr << "pmlab: " << e.what() << "\n";
    return 2;
  } catch (const std::bad_alloc&) {
    // What the memory checks' estimates missed (or a smaller ulimit -v).
    std::cerr << "pmlab: out of memory (an allocation failed)\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "pmlab: " << e.what() << "\n";
    return 1;
  } catch (...) {
    std::cerr << "pmlab: an unknown error ended the command\n";
    return 1;
  }
  return 0;
}
