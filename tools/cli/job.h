#pragma once
// The job: what a deck asks for, in order (fits -> flutter -> simulations), written to one HDF5
// file and summarised on a stream. The only code that knows the order of adam's steps.
#include <ostream>
#include <string>
#include <vector>

#include "inputs/deck.h"
#include "models/fit_order_search.h"
#include "tools/cli/console.h"

namespace adam::cli {

struct JobRequest {
  bool flutter = true;       // velocity root locus of every fit, and p-k when the deck asks
  bool simulations = true;   // the deck's time histories
  std::string hdf5_path;     // result file; empty: the deck's outputs.hdf5 or <deck stem>.h5
  std::string json_path;     // crossing table as JSON; empty: the deck's outputs.json or none
  std::string command_line;  // provenance
  Verbosity verbosity = Verbosity::kSummary;  // the console report's length
  // adam verify: > 0 simulates each root-locus crossing at (1 -+ verify_margin) x its speed
  // and compares the time history's mode with the eigenvalue (NumericalError if one disagrees,
  // after the file is written).
  double verify_margin = 0.0;
  // adam fit --target: > 0 searches the smallest order of fit_family whose root-locus crossings
  // all lie within this relative difference of p-k on the table (models/fit_order_search.h).
  double fit_target = 0.0;
  FitFamily fit_family = FitFamily::kMinimumState;
  int fit_max_order = 10;
};

// The files a job writes: the result file, then the JSON tables (the crossing table and, with an
// fcs, its closed-loop document), if any.
std::vector<std::string> JobOutputPaths(const Deck& deck, const JobRequest& request);

// Writes `text` to a temporary name and renames it, so `path` is either the old file or the
// whole new one; a failed write removes the temporary and throws OutputError.
void WriteText(const std::string& path, const std::string& text);

// Runs every analysis the deck and the request ask for (tools/cli/analysis.h). Returns 0 when
// all ran and nothing fails the run, 1 when an analysis failed or found instability at its
// first speed or an unconfirmed crossing (the file then holds every result that was computed,
// /job says what failed, and its status is "failed" when an analysis did). Throws OutputError
// when the result file cannot be written (the file is then removed).
// `console` gets the report, as long as request.verbosity asks, and the alerts.
int RunJob(const Deck& deck, const JobRequest& request, std::ostream& console);

}  // namespace adam::cli
