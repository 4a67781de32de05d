#include "commands/commands.hpp"

#include "commands/command_support.hpp"

namespace mmrel::cli {

void registerCommands(CLI::App& app) {
  registerRun(app);
  registerCalibrate(app);
  registerSensitivity(app);
  registerBounds(app);
  registerPaper(app);
}

void setProcessGroup(std::shared_ptr<const mc::ProcessGroup> group) {
  processGroup() = std::move(group);
}

int runSelected(CLI::App& app) {
  for (CLI::App* sub : app.get_subcommands()) {
    // Only `run` is spread over processes; the other subcommands run on rank 0 alone.
    if (!renders() && sub->get_name() != "run") return 0;
    const auto it = runners().find(sub->get_name());
    if (it != runners().end()) return it->second();
  }
  return 2;
}

}  // namespace mmrel::cli
