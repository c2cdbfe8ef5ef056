#pragma once
// The adam command line, parsed by CLI11: a tree of subcommands, each with its own options and
// --help, the global --version, --quiet and --verbose, and usage errors that name the option
// and what was expected. A subcommand is one Add call with the action to run once the line is
// parsed, set by SetAction; its options are declared on the CLI::App that Add returns (GivenOptions).
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "tools/cli/console.h"
#include "tools/cli/usage_error.h"

namespace adam::cli {

// An option of a subcommand: its names ("-o", "--json"), what its value is ("FILE"; empty for
// a flag) and what it does.
struct OptionSpec {
  std::string names;
  std::string value;
  std::string description;
};

// The options a subcommand was given, read after parsing.
class GivenOptions {
 public:
  GivenOptions(CLI::App* command, const std::vector<OptionSpec>& specs);
  bool has(const std::string& name) const;
  std::optional<std::string> option(const std::string& name) const;
  // The option's value as a finite number, `fallback` when it was not given.
  double number(const std::string& name, double fallback) const;
  // The option's comma-separated finite numbers (at least one); nullopt when not given.
  std::optional<std::vector<double>> numbers(const std::string& name) const;

 private:
  CLI::Option* find(const std::string& name) const;
  CLI::App* command_;
};

class CommandLine {
 public:
  using Action = std::function<int(Verbosity)>;
  // `footer` ends the top-level help (the exit codes).
  CommandLine(const std::string& description, const std::string& footer);
  // A subcommand `name` of `parent` (the top level when null); its options are declared on the
  // App returned. A group of subcommands (adam generate ...) calls require_subcommand(1) on it.
  CLI::App* Add(CLI::App* parent, const std::string& name, const std::string& description);
  // What `command` runs when it is the one given.
  void SetAction(CLI::App* command, Action action);
  // Parses `args` (without the program name) and runs the chosen subcommand's action. --help
  // and --version print and return 0; a usage error throws UsageError.
  int Run(const std::vector<std::string>& args);

 private:
  CLI::App app_;
  bool quiet_ = false;
  bool verbose_ = false;
  std::vector<std::pair<CLI::App*, Action>> actions_;
};

// "adam 0.1.0 (git v0.1-12-gabcdef)": the project version and, when built from a git checkout,
// what `git describe` said at configure time.
std::string VersionText();

}  // namespace adam::cli
