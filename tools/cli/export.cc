// `adam export DECK --fit F --velocity V -o X.h5|X.mat`: one fit's aeroelastic state space at a
// flight condition, for MATLAB, Octave or python-control (docs/exports.md).
#include "tools/cli/export.h"

#include <filesystem>
#include <iostream>

#include "inputs/deck.h"
#include "models/aeroelastic_state_space.h"
#include "outputs/result_file.h"
#include "outputs/state_space_mat.h"
#include "tools/cli/job_steps.h"
#include "tools/cli/output_paths.h"
#include "tools/cli/simulation_job.h"

namespace adam::cli {
namespace {

const std::vector<OptionSpec> kOptions = {
    {"deck", "DECK", "the model deck"},
    {"--fit", "NAME", "the fit whose state space is built (required)"},
    {"--velocity", "V", "flight speed [the deck's length/time] (required)"},
    {"--density", "RHO", "air density [mass/length^3] (default: analyses.flutter's)"},
    {"-o", "FILE", "FILE.h5 (HDF5, group /state_space) or FILE.mat (MATLAB level 5) (required)"},
};

double Density(const GivenOptions& args, const Deck& deck) {
  const double density = args.number("--density", deck.flutter ? deck.flutter->density : 0.0);
  if (!(density > 0.0)) {
    throw UsageError("export needs --density > 0 (the deck has no analyses.flutter density)");
  }
  return density;
}

int RunExport(const GivenOptions& args, const std::string& command_line) {
  const std::string path = args.option("-o").value_or("");
  const std::string extension = std::filesystem::path(path).extension().string();
  if (extension != ".h5" && extension != ".mat") {
    throw UsageError("export -o expects FILE.h5 or FILE.mat; found '" + path + "'");
  }
  const std::optional<std::string> fit_name = args.option("--fit");
  if (!fit_name) throw UsageError("export needs --fit NAME");
  const double velocity = args.number("--velocity", 0.0);
  if (!(velocity > 0.0)) throw UsageError("export needs --velocity > 0");
  const Deck deck = ReadDeck(*args.option("deck"));
  CheckOutputPaths({{path, "-o"}}, deck.input_files);
  const FitSpec* spec = nullptr;
  for (const FitSpec& f : deck.fits) {
    if (f.name == *fit_name) spec = &f;
  }
  if (!spec) throw UsageError("the deck has no fit named '" + *fit_name + "'");
  const std::vector<JobFit> fits = MakeFit(deck, *spec);
  const FlightCondition condition{Density(args, deck), velocity};
  const StateSpace system = BuildAeroelasticStateSpace(
      deck.plant.structure, deck.plant.reference, FindFit(fits, *fit_name).named.fit, condition);
  const StateSpaceInfo info{*fit_name, condition.velocity, condition.density,
                            UnitsOf(system.state_names, deck.plant),
                            UnitsOf(system.input_names, deck.plant),
                            UnitsOf(system.output_names, deck.plant)};
  if (extension == ".mat") {
    WriteStateSpaceMat(path, info, system, deck.plant.units);
  } else {
    ResultFile file(path, deck.plant.units);
    file.WriteProvenance({deck.path, deck.text, command_line});
    file.WriteStateSpace(info, system);
    file.Commit();
  }
  std::cout << "adam: wrote " << path << " (" << system.num_states() << " states, "
            << system.num_inputs() << " inputs, " << system.num_outputs() << " outputs)\n";
  return 0;
}

}  // namespace

void AddExportCommand(CommandLine& line, const std::string& command_line) {
  CLI::App* command =
      line.Add(nullptr, "export", "a fit's state space at one speed, to HDF5 or MATLAB .mat");
  command->footer(
      "Writes A, B, C, D of dx/dt = A x + B u, y = C x + D u with the state, input and output\n"
      "names and units, the fit, velocity and density (docs/exports.md: MATLAB, Octave and\n"
      "python-control recipes).");
  const auto args = std::make_shared<GivenOptions>(command, kOptions);
  line.SetAction(command, [args, &command_line](Verbosity) {
    return RunExport(*args, command_line);
  });
}

}  // namespace adam::cli
