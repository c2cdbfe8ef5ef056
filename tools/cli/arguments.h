#pragma once
// Command-line parsing for the adam CLI: positional arguments and --key value options, with
// usage errors that name the option and what was expected.
#include <map>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

namespace adam::cli {

// Bad command line: the CLI prints the message and the command's usage and exits with 2.
class UsageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct ParsedArguments {
  std::vector<std::string> positional;
  std::map<std::string, std::string> options;  // "--json" -> "file", "-o" -> "file"
  std::set<std::string> flags;                 // "--help", "--quiet"

  bool has(const std::string& name) const { return options.count(name) || flags.count(name); }
  std::optional<std::string> option(const std::string& name) const;
  double number(const std::string& name, double fallback) const;
};

// `valued` lists the options that take a value; `flags` those that do not. Anything else that
// starts with '-' is an unknown option.
ParsedArguments ParseArguments(const std::vector<std::string>& args,
                               const std::set<std::string>& valued,
                               const std::set<std::string>& flags);

}  // namespace adam::cli
