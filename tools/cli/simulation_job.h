#pragma once
// The time-domain part of a job (tools/cli/job.h): the deck's simulations of the plant alone,
// the closed loop, a sampled-data loop (hybrid) or a loop with nonlinear elements, each written
// to the result file with the growth rate its time history shows beside the eigenvalue's; and
// adam verify's simulations just below and just above every crossing.
#include <complex>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "engine/simulator.h"
#include "inputs/deck.h"
#include "models/aeroelastic_state_space.h"
#include "models/flight_control_system.h"
#include "models/flutter_analysis.h"
#include "outputs/result_file.h"
#include "tools/cli/job_steps.h"

namespace adam::cli {

// Crossings of the plant alone and of the closed loop, and the FCS when the deck has one: a view
// of the job's results (the verification rows point into these crossings), never a copy.
struct AnalysedLoops {
  const std::vector<Crossing>& open;
  const std::vector<Crossing>& closed;
  const ClosedLoopBuilder* builder = nullptr;
};

// What a time history showed next to what the eigenvalues predicted.
struct ResponseCheck {
  std::string name;
  double velocity = 0.0;
  std::complex<double> predicted{std::numeric_limits<double>::quiet_NaN(), 0.0};
  std::optional<std::complex<double>> measured;   // the identified mode nearest the prediction
  // Why the record gives no verdict (too coarse an output step for the mode, atol not small
  // against the response, too little growth or decay over the record); empty when it does.
  std::string undetermined;
};

// adam verify: every root-locus (or z-plane) crossing simulated just below and just above its
// speed, released along the branch's eigenvector, and the time history's mode nearest the
// branch's eigenvalue compared with it.
struct VerificationRow {
  const Crossing* crossing = nullptr;
  bool closed_loop = false;
  ResponseCheck below, above;
};

// Pieces of a simulation that the Python module (tools/python) shares with the job.
// The initial state the spec's initial conditions give; states are "q:x" in the plant alone
// and "plant.q:x" in a closed loop (prefix "plant."). Throws std::invalid_argument for a
// coordinate that is not in the state space.
Eigen::VectorXd InitialState(const StateSpace& system, const SimulationSpec& spec,
                             const std::string& prefix);
// CVODE's options from the spec (duration, output step, tolerances, linear solver).
SimulationOptions ToSimulationOptions(const SimulationSpec& spec);
// The simulated LTI system: the closed loop (opened at `open_at`), or the plant alone with its
// input derivatives moved into the outputs (EliminateInputDerivatives, as the closed loop does),
// so that the jumps of a gust's derivatives reach no state.
StateSpace LinearSystem(const Deck& deck, const SimulationSpec& spec, const JobFit& fit,
                        const FlightCondition& condition, const AnalysedLoops& loops,
                        const std::vector<std::string>& open_at = {});

// One of the deck's simulations, streamed to /simulations/<name> and reported.
void RunDeckSimulation(const Deck& deck, const SimulationSpec& spec,
                       const std::vector<JobFit>& fits, const AnalysedLoops& loops,
                       ResultFile& file, std::ostream& out);

// One of the deck's gust sweeps (analyses.gust_sweeps): per gradient length and output the peak
// and trough of the 1-cosine gust response, written to /gust_sweeps/<name> and tabled.
void RunDeckGustSweep(const Deck& deck, const GustSweepSpec& sweep,
                      const std::vector<JobFit>& fits, const AnalysedLoops& loops,
                      ResultFile& file, std::ostream& out);

// The speed of a simulation: its velocity, or its flutter_fraction of the lowest flutter speed
// of its loop (*flutter is then that crossing, else null). NumericalError when there is none.
double SimulationSpeed(const SimulationSpec& spec, const AnalysedLoops& loops,
                       const Crossing** flutter);

// adam verify: the crossings of the loop the deck defines (the closed loop when it has an fcs)
// simulated at (1 -+ margin) x their speeds.
std::vector<VerificationRow> Verify(const Deck& deck, const std::vector<JobFit>& fits,
                                    const AnalysedLoops& loops, double margin, ResultFile& file,
                                    std::ostream& out);
std::string FormatVerification(const std::vector<VerificationRow>& rows, double margin,
                               const UnitSystem& units);
// Rows whose time history below or above the crossing disagrees with the eigenvalue.
long CountDisagreements(const std::vector<VerificationRow>& rows);

// The units of states, inputs or outputs by their names: "q:x" the coordinate's unit, "qdot:x"
// per time, a lag state the coordinate's, anything else (a surface, a gust, an fcs signal) "1".
std::vector<std::string> UnitsOf(const std::vector<std::string>& names,
                                 const AeroelasticPlant& plant);

}  // namespace adam::cli
