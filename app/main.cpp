// spreadlab: DEM simulation of powder spreading. See `spreadlab --help`.
#include <cstdio>
#include <cstdlib>
#include <unistd.h>
#include <exception>

#include <CLI/CLI.hpp>

#include "app/commands.h"
#include "engine/util/errors.h"

int main(int argc, char** argv) {
  // OpenMP threads that wait at a barrier spin for a long time by default (libgomp: ~3e5
  // spins). On a 2-core machine shared with other work that makes every step wait for a
  // descheduled thread (measured: 7x slower pouring under load). A short spin then sleep
  // costs little when the machine is idle. libgomp reads the variable when it loads, so set
  // it and re-execute once; a user's own OMP_WAIT_POLICY / GOMP_SPINCOUNT wins.
  if (!std::getenv("OMP_WAIT_POLICY") && !std::getenv("GOMP_SPINCOUNT")) {
    ::setenv("GOMP_SPINCOUNT", "10000", 1);
    ::execv("/proc/self/exe", argv);  // returns only on failure: then run as we are
  }
  CLI::App app{"spreadlab: DEM simulation of powder spreading in powder-bed additive manufacturing"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "spreadlab 0.1");
  spreadlab::app::add_all_commands(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::RuntimeError& e) {  // a command's own exit status (e.g. 3 = interrupted)
    return e.get_exit_code();
  } catch (const CLI::ParseError& e) {
    std::fprintf(stderr, "spreadlab: %s\n", e.what());
    return 2;
  } catch (const spreadlab::InputError& e) {
    std::fprintf(stderr, "spreadlab: error: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "spreadlab: failure: %s\n", e.what());
    return 1;
  }
  return 0;
}
