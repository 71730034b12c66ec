// Subcommand registry of the binfuse CLI. Each cmd_<name>.cpp registers itself with a static
// RegisterCommand object, so adding a subcommand touches no other file.
#pragma once

#include <CLI/CLI.hpp>
#include <functional>
#include <map>
#include <string>
#include <vector>

namespace binfuse::cli {

struct Command {
  std::string name;
  // Adds the subcommand to the app and sets its callback. The callback may throw binfuse::Error;
  // main prints it as "error: ..." and exits with status 2.
  std::function<void(CLI::App&)> setup;
  // The library fields that errors name -> this subcommand's flags, for the fields whose flag is not
  // the field's name in flag form (views_per_scene -> --scene-views; train_per_bin -> --train-per-bin
  // needs no entry). main maps every error through them (flag_of_error_field).
  std::map<std::string, std::string> field_flags;
};

std::vector<Command>& command_registry();

struct RegisterCommand {
  RegisterCommand(std::string name, std::function<void(CLI::App&)> setup,
                  std::map<std::string, std::string> field_flags = {});
};

}  // namespace binfuse::cli
