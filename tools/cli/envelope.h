#pragma once
// The flight envelope (analyses.envelope, models/flight_envelope.h) as a sweep of independent
// tasks: its points, then its matched points. `adam envelope` runs it alone, on MPI when
// launched by mpirun or srun: rank 0 hands out tasks from a queue one at a time (points differ
// in cost: a closed loop, a sweep that refines several crossings), every other rank computes
// and returns its results to rank 0, which computes tasks of its own between messages and is
// the only writer of the one result file. Every rank holds up to two tasks so that it never
// waits for rank 0 to finish a task of its own. The file is the same for any number of ranks
// except /envelope/timing. `adam run` runs the same sweep serially as one analysis of the job.
#include <functional>
#include <memory>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "inputs/deck.h"
#include "models/flight_envelope.h"
#include "outputs/result_file.h"
#include "tools/cli/command_line.h"

namespace adam::cli {

// The deck's envelope as the models take it: each envelope fit made on every table, the loop
// builder, the options and the file's layout.
class EnvelopeSetup {
 public:
  explicit EnvelopeSetup(const Deck& deck);
  EnvelopeSetup(const EnvelopeSetup&) = delete;
  EnvelopeSetup& operator=(const EnvelopeSetup&) = delete;

  const EnvelopeModel& model() const { return model_; }
  const EnvelopeOptions& options() const { return options_; }
  const EnvelopeLayout& layout() const { return layout_; }
  const EnvelopeSpec& spec() const { return spec_; }

 private:
  EnvelopeSpec spec_;
  std::optional<ClosedLoopBuilder> builder_;
  EnvelopeModel model_;
  EnvelopeOptions options_;
  EnvelopeLayout layout_;
};

struct EnvelopeResults {
  std::vector<EnvelopePointResult> points;   // every point, in the deck's order
  std::vector<MatchedPoint> matched;
  std::vector<std::string> failures;         // "point 3 (M 0.8, h 1000): <message>"
};

// Runs the sweep, writing each point's row into `file` as it arrives (rank 0 only; the file is
// null on the other ranks), skipping the points `kept` holds (--resume), whose rows are written
// first. Serial unless MPI is initialised with more than one rank. Progress on stderr when it
// is a terminal. Returns the results on rank 0 (empty elsewhere).
EnvelopeResults RunEnvelopeSweep(const EnvelopeSetup& setup, ResultFile* file,
                                 const std::vector<std::optional<EnvelopePointResult>>& kept);

// adam envelope DECK [-o FILE] [--json FILE] [--resume], whose exit code is 0 when every point
// was computed and every requirement that applies passes, 1 otherwise. `command_line` is
// recorded as the file's provenance; it must outlive the parse.
void AddEnvelopeCommand(CommandLine& line, const std::string& command_line);

}  // namespace adam::cli
