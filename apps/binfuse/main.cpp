// binfuse command-line program: one file per subcommand (cmd_*.cpp), this one wires them together.
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <exception>
#include <iostream>

#include "binfuse/core/error.h"
#include "command.h"

namespace binfuse::cli {

std::vector<Command>& command_registry() {
  static std::vector<Command> registry;
  return registry;
}

RegisterCommand::RegisterCommand(std::string name, std::function<void(CLI::App&)> setup) {
  command_registry().push_back({std::move(name), std::move(setup)});
}

}  // namespace binfuse::cli

int main(int argc, char** argv) {
  CLI::App app{"binfuse: probabilistic multi-view fusion of active stereo depth maps for bin-picking"};
  app.require_subcommand(1);
  bool verbose = false;
  app.add_flag("-v,--verbose", verbose, "log details to stderr");
  auto& registry = binfuse::cli::command_registry();
  std::sort(registry.begin(), registry.end(),
            [](const auto& a, const auto& b) { return a.name < b.name; });
  for (const auto& command : registry) command.setup(app);
  app.parse_complete_callback([&] {
    spdlog::set_level(verbose ? spdlog::level::debug : spdlog::level::warn);
  });
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const binfuse::Error& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 2;
  }
  return 0;
}
