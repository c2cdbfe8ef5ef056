#include "tools/cli/commands.h"

#include <cmath>
#include <iostream>
#include <map>

#include "inputs/deck.h"
#include "tools/cli/arguments.h"
#include "tools/cli/generate.h"
#include "tools/cli/job.h"
#include "tools/cli/output_paths.h"

namespace adam::cli {
namespace {

constexpr const char* kUsage = R"(usage: adam <command> [options]

adam is an aeroservoelastic analysis engine: it fits the tabulated unsteady aerodynamics of a
model deck, builds the aeroelastic state space, finds flutter and divergence by a velocity root
locus (checked by p-k on the table), and confirms them with CVODE time histories, all written
to one HDF5 file.

commands:
  run DECK        everything the deck asks for: fits, flutter, simulations
  fit DECK        the rational fits only, with their errors
  flutter DECK    fits, velocity root locus and p-k; the flutter/divergence table
  simulate DECK   fits and the deck's time histories (flutter first when a simulation's speed
                  is a fraction of the flutter speed)
  verify DECK     flutter as `flutter` does, then every root-locus (or z-plane) crossing
                  simulated just below and just above its speed, and the time history's
                  growth rate and frequency compared with the eigenvalue's: a table, and exit
                  code 1 if any crossing is not confirmed (--margin F: the fraction, 0.02)
  generate typical-section [options] -o DECK.yaml
                  write a Theodorsen typical-section deck (adam generate --help)
  generate beam-wing [--modes N --flaps N ...] -o DECK.yaml
                  a modal cantilever wing with flaps, a gust column and a flap law
                  (adam generate beam-wing --help)
  generate nastran --op4 F --f06 F --refc C --mach M --k LIST --density RHO --v-max V -o DECK.yaml
                  a deck over a Nastran SOL 145 run's files (adam generate nastran --help)

  fit DECK --target 0.05% [--family minimum_state|roger|pade] [--max-order N]
                  also the smallest order of that family (default minimum_state, orders up
                  to 10) whose root-locus crossings all lie within the target of p-k on the
                  table; the search table, /fit_search and the chosen fit; exit 1 if none does

options of run, fit, flutter, simulate, verify:
  -o FILE         result file (default: the deck's outputs.hdf5, else <deck stem>.h5)
  --json FILE     also write the crossing table as JSON
  --help          this text

exit codes: 0 success; 1 an analysis failed, found a loop unstable at its first speed or a
crossing its time histories do not confirm (the file keeps every other result; /job says
which); 2 bad input or usage, found before any work
)";

// Simulations at 2 % below and above each crossing speed, as the issue asks of a flutter check.
constexpr double kDefaultVerifyMargin = 0.02;

std::string JoinCommandLine(const std::string& command, const std::vector<std::string>& args) {
  std::string line = "adam " + command;
  for (const std::string& a : args) line += " " + a;
  return line;
}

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
void ReadFitSearchOptions(const std::string& command, const ParsedArguments& args,
                          JobRequest* request) {
  const bool asked = args.has("--target") || args.has("--family") || args.has("--max-order");
  if (!asked) return;
  if (command != "fit") throw UsageError("--target, --family and --max-order are options of fit");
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

int RunDeckCommand(const std::string& command, const std::vector<std::string>& raw) {
  const ParsedArguments args = ParseArguments(
      raw, {"-o", "--json", "--margin", "--target", "--family", "--max-order"}, {"--help"});
  if (args.has("--help")) {
    std::cout << kUsage;
    return 0;
  }
  if (args.positional.size() != 1) {
    throw UsageError(command + " expects one deck; found " + std::to_string(args.positional.size()) +
                     " arguments");
  }
  JobRequest request;
  request.flutter = command == "run" || command == "flutter" || command == "verify";
  request.simulations = command == "run" || command == "simulate";
  if (command == "verify") {
    request.verify_margin = args.number("--margin", kDefaultVerifyMargin);
    if (!(request.verify_margin > 0.0 && request.verify_margin < 0.5)) {
      throw UsageError("--margin must be in (0, 0.5); found " + std::to_string(request.verify_margin));
    }
  } else if (args.has("--margin")) {
    throw UsageError("--margin is an option of verify only");
  }
  ReadFitSearchOptions(command, args, &request);
  request.hdf5_path = args.option("-o").value_or("");
  request.json_path = args.option("--json").value_or("");
  request.command_line = JoinCommandLine(command, raw);
  const Deck deck = ReadDeck(args.positional[0]);
  CheckOutputPaths(NamedOutputs(deck, request), deck.input_files);
  return RunJob(deck, request, std::cout);
}

}  // namespace

int Dispatch(const std::vector<std::string>& args) {
  if (args.empty() || args[0] == "--help" || args[0] == "-h" || args[0] == "help") {
    std::cout << kUsage;
    return args.empty() ? 2 : 0;
  }
  const std::string command = args[0];
  const std::vector<std::string> rest(args.begin() + 1, args.end());
  if (command == "generate") return RunGenerate(rest);
  if (command == "run" || command == "fit" || command == "flutter" || command == "simulate" ||
      command == "verify") {
    return RunDeckCommand(command, rest);
  }
  throw UsageError("unknown command '" + command + "'");
}

}  // namespace adam::cli
