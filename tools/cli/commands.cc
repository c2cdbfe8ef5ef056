#include "tools/cli/commands.h"

#include <iostream>
#include <map>

#include "inputs/deck.h"
#include "tools/cli/arguments.h"
#include "tools/cli/generate.h"
#include "tools/cli/job.h"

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
  generate typical-section [options] -o DECK.yaml
                  write a Theodorsen typical-section deck (adam generate --help)

options of run, fit, flutter, simulate:
  -o FILE         result file (default: the deck's outputs.hdf5, else <deck stem>.h5)
  --json FILE     also write the crossing table as JSON
  --help          this text

exit codes: 0 success, 1 analysis failure, 2 bad input or usage
)";

std::string JoinCommandLine(const std::string& command, const std::vector<std::string>& args) {
  std::string line = "adam " + command;
  for (const std::string& a : args) line += " " + a;
  return line;
}

int RunDeckCommand(const std::string& command, const std::vector<std::string>& raw) {
  const ParsedArguments args = ParseArguments(raw, {"-o", "--json"}, {"--help"});
  if (args.has("--help")) {
    std::cout << kUsage;
    return 0;
  }
  if (args.positional.size() != 1) {
    throw UsageError(command + " expects one deck; found " + std::to_string(args.positional.size()) +
                     " arguments");
  }
  JobRequest request;
  request.flutter = command == "run" || command == "flutter";
  request.simulations = command == "run" || command == "simulate";
  request.hdf5_path = args.option("-o").value_or("");
  request.json_path = args.option("--json").value_or("");
  request.command_line = JoinCommandLine(command, raw);
  const Deck deck = ReadDeck(args.positional[0]);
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
  if (command == "run" || command == "fit" || command == "flutter" || command == "simulate") {
    return RunDeckCommand(command, rest);
  }
  throw UsageError("unknown command '" + command + "'");
}

}  // namespace adam::cli
