#pragma once
#include <memory>

#include <CLI/CLI.hpp>

#include "mmrel/mc/engine/process_group.hpp"

namespace mmrel::cli {

/// The processes `mmrel run` spreads its samples over (MPI ranks under mpirun; null: this process).
/// Rank 0 renders the report and writes the files; the other ranks sample and stay silent.
void setProcessGroup(std::shared_ptr<const mc::ProcessGroup> group);

/// Adds every subcommand with its options to the app.
void registerCommands(CLI::App& app);
/// Runs the subcommand that was parsed; returns the exit status.
int runSelected(CLI::App& app);

}  // namespace mmrel::cli
