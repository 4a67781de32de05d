#pragma once
#include <CLI/CLI.hpp>

namespace mmrel::cli {

/// Adds every subcommand with its options to the app.
void registerCommands(CLI::App& app);
/// Runs the subcommand that was parsed; returns the exit status.
int runSelected(CLI::App& app);

}  // namespace mmrel::cli
