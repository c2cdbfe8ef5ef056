#include "tools/cli/command_line.h"

#include <cmath>
#include <iostream>
#include <sstream>

namespace adam::cli {
namespace {

// The subcommands given, outermost first ("generate", "nastran").
std::vector<CLI::App*> ChosenPath(CLI::App& top) {
  std::vector<CLI::App*> path;
  for (CLI::App* at = &top; !at->get_subcommands().empty();) {
    at = at->get_subcommands().front();
    path.push_back(at);
  }
  return path;
}

std::string HelpHint(CLI::App& top) {
  std::string command = "adam";
  for (const CLI::App* sub : ChosenPath(top)) command += " " + sub->get_name();
  return "\n(run '" + command + " --help' for usage)";
}

bool IsPositional(const std::string& names) { return names.empty() || names[0] != '-'; }

// The first word of `args` when it names no subcommand (a misspelt command).
std::optional<std::string> UnknownCommand(CLI::App& top, const std::vector<std::string>& args) {
  if (args.empty() || args[0].empty() || args[0][0] == '-') return std::nullopt;
  for (const CLI::App* sub : top.get_subcommands([](CLI::App*) { return true; })) {
    if (sub->get_name() == args[0]) return std::nullopt;
  }
  return args[0];
}

double FiniteNumber(const std::string& name, const std::string& text) {
  double value = 0.0;
  if (!CLI::detail::lexical_cast(text, value) || !std::isfinite(value)) {
    throw UsageError(name + " expects a finite number; found '" + text + "'");
  }
  return value;
}

}  // namespace

GivenOptions::GivenOptions(CLI::App* command, const std::vector<OptionSpec>& specs)
    : command_(command) {
  for (const OptionSpec& spec : specs) {
    if (IsPositional(spec.names)) {
      command->add_option(spec.names, spec.description)->required()->type_name(spec.value);
    } else if (spec.value.empty()) {
      command->add_flag(spec.names, spec.description);
    } else {
      command->add_option(spec.names, spec.description)->type_name(spec.value);
    }
  }
}

CLI::Option* GivenOptions::find(const std::string& name) const {
  // Options are found by their first name as declared ("-o", "--json", "deck").
  for (CLI::Option* option : command_->get_options()) {
    if (option->check_name(name)) return option;
  }
  throw std::logic_error("no option " + name + " declared");
}

bool GivenOptions::has(const std::string& name) const { return find(name)->count() > 0; }

std::optional<std::string> GivenOptions::option(const std::string& name) const {
  const CLI::Option* given = find(name);
  if (given->count() == 0) return std::nullopt;
  return given->as<std::string>();
}

double GivenOptions::number(const std::string& name, double fallback) const {
  const std::optional<std::string> text = option(name);
  return text ? FiniteNumber(name, *text) : fallback;
}

std::optional<std::vector<double>> GivenOptions::numbers(const std::string& name) const {
  const std::optional<std::string> text = option(name);
  if (!text) return std::nullopt;
  std::vector<double> values;
  std::stringstream in(*text);
  std::string item;
  while (std::getline(in, item, ',')) {
    try {
      values.push_back(FiniteNumber(name, item));
    } catch (const UsageError&) {
      throw UsageError(name + " expects comma-separated numbers; found '" + item + "'");
    }
  }
  if (values.empty()) throw UsageError(name + " expects at least one number");
  return values;
}

CommandLine::CommandLine(const std::string& description, const std::string& footer)
    : app_(description, "adam") {
  app_.footer(footer);
  // An option given twice takes its last value, so a script can append an override.
  app_.option_defaults()->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);
  app_.set_version_flag("--version", VersionText());
  // Given before or after the subcommand: `adam --quiet run D` and `adam run D --quiet`.
  app_.fallthrough();
  CLI::Option* quiet = app_.add_flag("-q,--quiet", quiet_,
                                     "print only errors, warnings and the verdicts that fail a run");
  app_.add_flag("-v,--verbose", verbose_,
                "print every table (the default is a summary: crossings and verdicts)")
      ->excludes(quiet);
  app_.require_subcommand(1);
}

CLI::App* CommandLine::Add(CLI::App* parent, const std::string& name,
                           const std::string& description) {
  CLI::App* command = (parent ? parent : &app_)->add_subcommand(name, description);
  command->footer("");  // the exit codes are said once, at the top level
  return command;
}

void CommandLine::SetAction(CLI::App* command, Action action) {
  actions_.emplace_back(command, std::move(action));
}

int CommandLine::Run(const std::vector<std::string>& args) {
  if (args.empty()) {
    std::cout << app_.help();
    return 2;
  }
  if (const std::optional<std::string> unknown = UnknownCommand(app_, args)) {
    throw UsageError("unknown command '" + *unknown + "'" + HelpHint(app_));
  }
  std::vector<std::string> reversed(args.rbegin(), args.rend());  // CLI11 pops from the back
  try {
    app_.parse(reversed);
  } catch (const CLI::Success& e) {  // --help, --version
    return app_.exit(e);
  } catch (const CLI::ParseError& e) {
    throw UsageError(e.what() + HelpHint(app_));
  }
  const Verbosity verbosity = quiet_     ? Verbosity::kQuiet
                              : verbose_ ? Verbosity::kVerbose
                                         : Verbosity::kSummary;
  for (const auto& [command, action] : actions_) {
    if (!command->parsed()) continue;
    try {
      return action(verbosity);
    } catch (const UsageError& e) {
      throw UsageError(e.what() + HelpHint(app_));
    }
  }
  throw std::logic_error("adam: a parsed command has no action");
}

std::string VersionText() {
  std::string text = std::string("adam ") + ADAM_VERSION;
  const std::string described = ADAM_GIT_DESCRIBE;
  if (!described.empty()) text += " (git " + described + ")";
  return text;
}

}  // namespace adam::cli
