// spreadlab: DEM simulation of powder spreading. See `spreadlab --help`.
#include <cstdio>
#include <exception>

#include <CLI/CLI.hpp>

#include "app/commands.h"
#include "engine/util/errors.h"

int main(int argc, char** argv) {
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
