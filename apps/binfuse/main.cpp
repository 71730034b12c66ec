// binfuse command-line program: one file per subcommand (cmd_*.cpp), this one wires them together.
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cctype>
#include <exception>
#include <filesystem>
#include <new>
#include <csignal>
#include <iostream>
#include <string>
#include <vector>

#include "binfuse/core/error.h"
#include "binfuse/io/atomic_file.h"
#include "command.h"
#include "fuse_config.h"

namespace binfuse::cli {

std::vector<Command>& command_registry() {
  static std::vector<Command> registry;
  return registry;
}

RegisterCommand::RegisterCommand(std::string name, std::function<void(CLI::App&)> setup,
                                 std::map<std::string, std::string> field_flags) {
  command_registry().push_back({std::move(name), std::move(setup), std::move(field_flags)});
}

namespace {

// Levenshtein distance: insertions, deletions and substitutions of one character each cost 1.
size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<size_t> row(b.size() + 1);
  for (size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (size_t i = 1; i <= a.size(); ++i) {
    size_t diagonal = row[0];
    row[0] = i;
    for (size_t j = 1; j <= b.size(); ++j) {
      const size_t above = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diagonal = above;
    }
  }
  return row[b.size()];
}

// The first word of the command line that is not a global flag must name a subcommand. CLI11 would
// take an unknown word for a stray positional and answer "A subcommand is required"; this names the
// word and the closest subcommand instead. Throws binfuse::Error; returns the subcommand ("" for
// --help).
std::string check_subcommand(int argc, char** argv, const std::vector<Command>& registry) {
  std::string all;
  for (const auto& c : registry) all += (all.empty() ? "" : ", ") + c.name;
  for (int i = 1; i < argc; ++i) {
    const std::string word = argv[i];
    if (word.empty() || word[0] == '-') {
      if (word == "-h" || word == "--help" || word == "--help-all") return "";  // CLI11 prints the help
      continue;                                                              // -v, --verbose, or CLI11's error
    }
    if (std::any_of(registry.begin(), registry.end(), [&](const Command& c) { return c.name == word; })) return word;
    // The subcommands that start with the word ("bench"), else the one closest in edit distance.
    std::vector<std::string> suggestions;
    for (const auto& c : registry)
      if (c.name.rfind(word, 0) == 0) suggestions.push_back("'binfuse " + c.name + "'");
    const auto closest = std::min_element(registry.begin(), registry.end(), [&](const Command& a, const Command& b) {
      return edit_distance(word, a.name) < edit_distance(word, b.name);
    });
    if (suggestions.empty() && closest != registry.end()) suggestions.push_back("'binfuse " + closest->name + "'");
    std::string guess;
    for (size_t k = 0; k < suggestions.size(); ++k)
      guess += (k == 0 ? "" : k + 1 == suggestions.size() ? " or " : ", ") + suggestions[k];
    throw Error("unknown subcommand '" + word + "'", "binfuse " + word,
                (guess.empty() ? std::string() : "did you mean " + guess + "? ") + "The subcommands are: " + all +
                    "; binfuse <subcommand> --help describes one");
  }
  throw Error("no subcommand given", "binfuse", "give one of: " + all + " (binfuse --help describes them)");
}

// The subcommand's CLI::App, or nullptr ("" or an unknown name).
CLI::App* find_subcommand(CLI::App& app, const std::string& name) {
  if (name.empty()) return nullptr;
  for (CLI::App* sub : app.get_subcommands([](const CLI::App*) { return true; }))
    if (sub->get_name() == name) return sub;
  return nullptr;
}

// The one mapping from a library field named in an error to the flag the user typed: the
// subcommand's own table (Command::field_flags), else a fuse field (flag_of_field), else the
// subcommand's option named like the field (sample_spacing_mm -> --sample-spacing-mm) when it has
// one, else the field.
std::string flag_of_error_field(const std::string& field, const CLI::App* sub, const std::vector<Command>& registry) {
  // An error about a file names the file (a --config given as `config` is no field).
  std::error_code ec;
  if (!field.empty() && std::filesystem::exists(field, ec)) return field;
  for (const Command& c : registry)
    if (sub != nullptr && c.name == sub->get_name())
      if (const auto it = c.field_flags.find(field); it != c.field_flags.end()) return it->second;
  const std::string flag = flag_of_field(field);
  if (flag != field || sub == nullptr || field.empty() ||
      field.find_first_not_of("abcdefghijklmnopqrstuvwxyz0123456789_") != std::string::npos)
    return flag;
  std::string option = "--" + field;
  std::replace(option.begin(), option.end(), '_', '-');
  return sub->get_option_no_throw(option) != nullptr ? option : field;
}

// The fields that the fix text of an error about a flag names ("use a larger voxel_size_mm, raise
// max_memory_mb"), written as that subcommand's flags (F10): each word of lower-case letters, digits
// and underscores with an underscore in it that flag_of_error_field maps to a flag. A word in
// quotes is a config key or a value and is kept, and so is a word inside a path or a longer name.
std::string fix_in_flags(const std::string& fix, const CLI::App* sub, const std::vector<Command>& registry) {
  const auto in_word = [](char c) { return (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_'; };
  const auto joins = [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) != 0 || c == '_' || c == '-' || c == '/' || c == '\'' ||
           c == '"' || c == ':';
  };
  std::string out;
  for (size_t i = 0; i < fix.size();) {
    if (!in_word(fix[i])) {
      out += fix[i++];
      continue;
    }
    size_t end = i;
    while (end < fix.size() && in_word(fix[end])) ++end;
    const std::string word = fix.substr(i, end - i);
    const bool alone = (i == 0 || (!joins(fix[i - 1]) && fix[i - 1] != '.')) &&
                       (end == fix.size() || (!joins(fix[end]) && (fix[end] != '.' || end + 1 == fix.size() ||
                                                                   fix[end + 1] == ' ')));
    const std::string flag = alone && word.find('_') != std::string::npos ? flag_of_error_field(word, sub, registry) : word;
    out += flag.rfind("--", 0) == 0 ? flag : word;
    i = end;
  }
  return out;
}

// std::bad_alloc in subcommand `sub`: what ran out, and the flags of `sub` that need less memory.
Error out_of_memory_error(const CLI::App* sub) {
  const std::string name = sub == nullptr ? "binfuse" : "binfuse " + sub->get_name();
  std::vector<std::string> coarser, other;
  const auto has = [&](const char* flag) { return sub != nullptr && sub->get_option_no_throw(flag) != nullptr; };
  for (const char* flag : {"--voxel-mm", "--sample-spacing-mm"})
    if (has(flag)) coarser.push_back(flag);
  if (has("--scale")) other.push_back("a smaller --scale");
  if (has("--views")) other.push_back("fewer --views");
  if (has("--max-memory-mb")) other.push_back("--max-memory-mb to bound the volume's memory");
  std::string fix;
  for (size_t k = 0; k < coarser.size(); ++k) fix += (k == 0 ? "use a coarser " : " or ") + coarser[k];
  for (const auto& o : other) fix += (fix.empty() ? "use " : ", ") + o;
  if (fix.empty()) fix = "give smaller inputs, or run on a machine with more memory";
  return Error("out of memory while running it (std::bad_alloc): an input or a parameter needs more memory than "
               "this machine gives",
               name, fix + "; " + name + " --help lists the options");
}

}  // namespace

}  // namespace binfuse::cli

int main(int argc, char** argv) {
  // A write past a file-size limit (ulimit -f) fails with EFBIG and is reported with the file's
  // name, instead of the default SIGXFSZ killing the process (issue 16 item 2).
  std::signal(SIGXFSZ, SIG_IGN);
  CLI::App app{"binfuse: probabilistic multi-view fusion of active stereo depth maps for bin-picking"};
  app.require_subcommand(1);
  bool verbose = false;
  app.add_flag("-v,--verbose", verbose, "log details to stderr");
  auto& registry = binfuse::cli::command_registry();
  std::sort(registry.begin(), registry.end(),
            [](const auto& a, const auto& b) { return a.name < b.name; });
  for (const auto& command : registry) command.setup(app);
  // A count given as -1 would wrap around to 2^64 - 1: every unsigned option refuses negative numbers.
  const CLI::Validator non_negative(
      [](std::string& value) {
        return value.find('-') == std::string::npos ? std::string()
                                                    : "'" + value + "' is negative; give a number of 0 or more";
      },
      "", "non-negative");
  for (CLI::App* sub : app.get_subcommands([](const CLI::App*) { return true; }))
    for (CLI::Option* option : sub->get_options())
      if (option->get_type_name() == "UINT") option->check(non_negative);
  std::string subcommand;
  app.parse_complete_callback([&] {
    spdlog::set_level(verbose ? spdlog::level::debug : spdlog::level::warn);
  });
  // Log lines (warnings, --verbose) go to stderr: stdout carries the results (CSV, tables).
  spdlog::default_logger()->sinks().clear();
  spdlog::default_logger()->sinks().push_back(std::make_shared<spdlog::sinks::stderr_color_sink_mt>());
  try {
    subcommand = binfuse::cli::check_subcommand(argc, argv, registry);
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == static_cast<int>(CLI::ExitCodes::Success)) return app.exit(e);  // --help
    // CLI11's own message ("Could not convert: --voxel-mm = abc"), in the form of every other error.
    std::cerr << "error: " << (subcommand.empty() ? "binfuse" : "binfuse " + subcommand) << ": " << e.what()
              << " (binfuse " << (subcommand.empty() ? "" : subcommand + " ") << "--help lists the options)\n";
    return 2;
  } catch (const binfuse::Error& e) {
    // An error the library raised while running names its field; the user typed the flag.
    // Its fix text names fields too ("raise max_memory_mb"): those become flags when the error is a flag's.
    const CLI::App* sub = binfuse::cli::find_subcommand(app, subcommand);
    const std::string flag = binfuse::cli::flag_of_error_field(e.where(), sub, registry);
    std::cerr << "error: "
              << (flag == e.where()
                      ? e.what()
                      : binfuse::Error(e.problem(), flag, binfuse::cli::fix_in_flags(e.fix(), sub, registry)).what())
              << "\n";
    return 2;
  } catch (const std::bad_alloc&) {
    // A parameter or an input asked for more memory than the machine gives (F6): say so and name the
    // flags of this subcommand that bound the memory, instead of a bare "std::bad_alloc".
    std::cerr << "error: " << binfuse::cli::out_of_memory_error(binfuse::cli::find_subcommand(app, subcommand)).what() << "\n";
    return 2;
  } catch (const std::filesystem::filesystem_error& e) {
    // A folder or file operation that a command did not check itself (F7): the path, the part of
    // it in the way and what to do, instead of "filesystem error: cannot create directories: …".
    std::cerr << "error: " << binfuse::io::error_from_filesystem_error(e).what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 2;
  }
  return 0;
}
