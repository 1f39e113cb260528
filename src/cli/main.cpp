// pmlab: photon maps with pluggable spatial indexes. Exit codes follow the
// CLI contract: 0 success, 2 usage error, 1 input or runtime error.
//
// Under an MPI launcher (base/comm.h) with more than one rank, only the
// commands that divide their work among ranks run (kDistributed); an error
// on any rank is printed with its rank and ends every rank (MPI_Abort with
// the exit status), so that none is left waiting for it.
#include <CLI/CLI.hpp>

#include <iostream>
#include <new>
#include <set>

#include "base/comm.h"
#include "base/error.h"
#include "cli/cli_common.h"

namespace {

const std::set<std::string> kDistributed = {"sweep", "irradiance", "render", "trace"};

int run(int argc, char** argv);

// Ends this rank with `code`: every rank of a distributed run, after the
// message; one process returns the code from main.
int fail(int code) {
  std::cout.flush();
  if (pmlab::world().size() > 1) pmlab::world().abort(code);
  return code;
}

void print_error(const std::string& text) {
  pmlab::print_message(pmlab::world(), text);
}

}  // namespace

int main(int argc, char** argv) {
  try {
    pmlab::init_world(&argc, &argv);
  } catch (const std::exception& e) {
    print_error(e.what());
    return 1;
  }
  const int code = run(argc, argv);
  if (code != 0) return fail(code);
  pmlab::finalize_world();
  return 0;
}

namespace {

int run(int argc, char** argv) {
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
    if (pmlab::world().size() > 1 && argc > 1 && kDistributed.count(argv[1]) == 0 &&
        argv[1][0] != '-')
      throw pmlab::UsageError(std::string(argv[1]) +
                              " runs in one process: under an MPI "
                              "launcher only sweep, irradiance, render and trace (the last three "
                              "with --distributed) divide their work among ranks");
    try {
      app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
      int code = app.exit(e);  // --help: printed on stdout
      if (code != 0) return 2;
    }
    pmlab::cli::check_stdout();  // a cut stdout is a failure, never exit 0
  } catch (const pmlab::ParamError& e) {
    print_error(pmlab::cli::flag_name(e.param()) + e.detail());
    return 2;
  } catch (const pmlab::UsageError& e) {
    print_error(e.what());
    return 2;
  } catch (const std::bad_alloc&) {
    // What the memory checks' estimates missed (or a smaller ulimit -v).
    print_error("out of memory (an allocation failed)");
    return 1;
  } catch (const std::exception& e) {
    print_error(e.what());
    return 1;
  } catch (...) {
    print_error("an unknown error ended the command");
    return 1;
  }
  return 0;
}
}  // namespace
