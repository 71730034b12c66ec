// Subcommand registry of the binfuse CLI. Each cmd_<name>.cpp registers itself with a static
// RegisterCommand object, so adding a subcommand touches no other file.
#pragma once

#include <CLI/CLI.hpp>
#include <functional>
#include <string>
#include <vector>

namespace binfuse::cli {

struct Command {
  std::string name;
  // Adds the subcommand to the app and sets its callback. The callback may throw binfuse::Error;
  // main prints it as "error: ..." and exits with status 2.
  std::function<void(CLI::App&)> setup;
};

std::vector<Command>& command_registry();

struct RegisterCommand {
  RegisterCommand(std::string name, std::function<void(CLI::App&)> setup);
};

}  // namespace binfuse::cli
