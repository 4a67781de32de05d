// mmrel: the command line of the verification engine. Subcommands parse options, call the library
// and render reports; they hold no math.
#include <iostream>
#include <string>

#include <CLI/CLI.hpp>

#include "commands.hpp"
#include "mmrel/core/error.hpp"

int main(int argc, char** argv) {
  CLI::App app{
      "mmrel: kinematic reliability of multi-manipulator systems, analytic bounds verified by Monte Carlo"};
  app.set_version_flag("--version", std::string("mmrel ") + MMREL_VERSION);
  app.require_subcommand(1);
  mmrel::cli::registerCommands(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : 2;  // bad usage
  }
  try {
    return mmrel::cli::runSelected(app);
  } catch (const mmrel::InputError& e) {
    std::cerr << "mmrel: error: " << e.what() << "\n";
  } catch (const mmrel::UnreachablePoseError& e) {
    std::cerr << "mmrel: error: " << e.what() << "\n";
  } catch (const std::exception& e) {
    std::cerr << "mmrel: error: " << e.what() << "\n";
  }
  return 1;
}
