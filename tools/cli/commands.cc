#include "tools/cli/commands.h"

#include <cmath>
#include <iostream>

#include "inputs/deck.h"
#include "tools/cli/command_line.h"
#include "tools/cli/envelope.h"
#include "tools/cli/export.h"
#include "tools/cli/generate.h"
#include "tools/cli/job.h"
#include "tools/cli/output_paths.h"

namespace adam::cli {
namespace {

constexpr const char* kDescription = R"(adam is an aeroservoelastic analysis engine: it fits the tabulated unsteady aerodynamics of a
model deck, builds the aeroelastic state space, finds flutter and divergence by a velocity root
locus (checked by p-k on the table), and confirms them with CVODE time histories, all written
to one HDF5 file.)";

constexpr const char* kExitCodes = R"(
exit codes: 0 success; 1 an analysis failed, found a loop unstable at its first speed or a
crossing its time histories do not confirm (the file keeps every other result; /job says
which); 2 bad input or usage, found before any work)";

// Simulations at 2 % below and above each crossing speed, as the issue asks of a flutter check.
constexpr double kDefaultVerifyMargin = 0.02;

// "0.05%" or "0.0005": a relative target.
double ParseTarget(const std::string& text) {
  const bool percent = !text.empty() && text.back() == '%';
  std::size_t used = 0;
  double value = 0.0;
  try {
    value = std::stod(text.substr(0, text.size() - (percent ? 1 : 0)), &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used != text.size() - (percent ? 1 : 0) || !(value > 0.0) || !std::isfinite(value)) {
    throw UsageError("--target expects a positive number or percentage (0.05%); found '" + text +
                     "'");
  }
  return percent ? value / 100.0 : value;
}

// adam fit --target T [--family F] [--max-order N].
void ReadFitSearchOptions(const GivenOptions& args, JobRequest* request) {
  const bool asked = args.has("--target") || args.has("--family") || args.has("--max-order");
  if (!asked) return;
  if (!args.has("--target")) throw UsageError("--family and --max-order need --target");
  request->fit_target = ParseTarget(*args.option("--target"));
  if (const std::optional<std::string> family = args.option("--family")) {
    const std::optional<FitFamily> parsed = FitFamilyFromString(*family);
    if (!parsed) {
      throw UsageError("--family must be roger, pade or minimum_state; found '" + *family + "'");
    }
    request->fit_family = *parsed;
  }
  const double max_order = args.number("--max-order", request->fit_max_order);
  if (!(max_order >= 1 && max_order <= 30 && max_order == std::floor(max_order))) {
    throw UsageError("--max-order must be an integer in [1, 30]");
  }
  request->fit_max_order = static_cast<int>(max_order);
}

// The job's outputs with what named each (an option, or the deck's outputs section).
std::vector<OutputPath> NamedOutputs(const Deck& deck, const JobRequest& request) {
  const std::vector<std::string> paths = JobOutputPaths(deck, request);
  const std::string json_origin =
      request.json_path.empty() ? "outputs.json of " + deck.path : std::string("--json");
  std::vector<OutputPath> outputs;
  outputs.push_back({paths[0], !request.hdf5_path.empty()  ? std::string("-o")
                               : !deck.outputs.hdf5.empty() ? "outputs.hdf5 of " + deck.path
                                                            : std::string("the default, <deck stem>.h5")});
  if (paths.size() > 1) outputs.push_back({paths[1], json_origin});
  if (paths.size() > 2) outputs.push_back({paths[2], "closed-loop table beside " + json_origin});
  return outputs;
}

// What each deck command asks of the job.
struct DeckCommand {
  const char* name;
  const char* summary;  // its line in `adam --help`
  const char* details;  // the end of its own --help
  bool flutter;
  bool simulations;
};

constexpr DeckCommand kDeckCommands[] = {
    {"run", "everything the deck asks for: fits, flutter, simulations", "", true, true},
    {"fit", "the rational fits only, with their errors (--target: an order search)",
     "With --target, also the smallest order of the family (default minimum_state, orders up to\n"
     "10) whose root-locus crossings all lie within the target of p-k on the table: the search\n"
     "table, /fit_search and the chosen fit; exit 1 if none does.",
     false, false},
    {"flutter", "fits, velocity root locus and p-k; the flutter/divergence table", "", true, false},
    {"simulate", "fits and the deck's time histories",
     "Flutter runs first when a simulation's speed is a fraction of the flutter speed.", false,
     true},
    {"verify", "flutter, then every crossing confirmed by time histories",
     "Flutter as `flutter` does, then every root-locus (or z-plane) crossing simulated just\n"
     "below and just above its speed (--margin F: the fraction, 0.02), and the time history's\n"
     "growth rate and frequency compared with the eigenvalue's: a table, and exit code 1 if any\n"
     "crossing is not confirmed.",
     true, false},
};

std::vector<OptionSpec> DeckOptions(const std::string& command) {
  std::vector<OptionSpec> specs = {
      {"deck", "DECK", "the model deck (docs/input-format.md)"},
      {"-o", "FILE", "result file (default: the deck's outputs.hdf5, else <deck stem>.h5)"},
      {"--json", "FILE", "also write the crossing table as JSON (docs/result.schema.json)"}};
  if (command == "verify") {
    specs.push_back({"--margin", "F", "simulate at (1 -+ F) x each crossing speed (0.02)"});
  }
  if (command == "fit") {
    specs.push_back({"--target", "T", "relative target of the order search: 0.05% or 0.0005"});
    specs.push_back({"--family", "NAME", "minimum_state (default), roger or pade"});
    specs.push_back({"--max-order", "N", "highest order searched (default 10)"});
  }
  return specs;
}

int RunDeckCommand(const DeckCommand& command, const GivenOptions& args,
                   const std::string& command_line, Verbosity verbosity) {
  JobRequest request;
  request.flutter = command.flutter;
  request.simulations = command.simulations;
  request.verbosity = verbosity;
  if (std::string(command.name) == "verify") {
    request.verify_margin = args.number("--margin", kDefaultVerifyMargin);
    if (!(request.verify_margin > 0.0 && request.verify_margin < 0.5)) {
      throw UsageError("--margin must be in (0, 0.5); found " + std::to_string(request.verify_margin));
    }
  }
  if (std::string(command.name) == "fit") ReadFitSearchOptions(args, &request);
  request.hdf5_path = args.option("-o").value_or("");
  request.json_path = args.option("--json").value_or("");
  request.command_line = command_line;
  const Deck deck = ReadDeck(*args.option("deck"));
  CheckOutputPaths(NamedOutputs(deck, request), deck.input_files);
  return RunJob(deck, request, std::cout);
}

void AddDeckCommands(CommandLine& line, const std::string& command_line) {
  for (const DeckCommand& command : kDeckCommands) {
    CLI::App* app = line.Add(nullptr, command.name, command.summary);
    app->footer(command.details);
    const auto args = std::make_shared<GivenOptions>(app, DeckOptions(command.name));
    line.SetAction(app, [&command, args, &command_line](Verbosity verbosity) {
      return RunDeckCommand(command, *args, command_line, verbosity);
    });
  }
}

std::string Joined(const std::vector<std::string>& args) {
  std::string line = "adam";
  for (const std::string& a : args) line += " " + a;
  return line;
}

}  // namespace

int Dispatch(const std::vector<std::string>& args) {
  const std::string command_line = Joined(args);
  CommandLine line(kDescription, kExitCodes);
  AddDeckCommands(line, command_line);
  AddGenerateCommands(line);
  AddExportCommand(line, command_line);
  AddEnvelopeCommand(line, command_line);
  return line.Run(args);
}

}  // namespace adam::cli
