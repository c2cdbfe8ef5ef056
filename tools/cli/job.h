#pragma once
// The job: what a deck asks for, in order (fits -> flutter -> simulations), written to one HDF5
// file and summarised on a stream. The only code that knows the order of adam's steps.
#include <ostream>
#include <string>

#include "inputs/deck.h"

namespace adam::cli {

struct JobRequest {
  bool flutter = true;       // velocity root locus of every fit, and p-k when the deck asks
  bool simulations = true;   // the deck's time histories
  std::string hdf5_path;     // result file; empty: the deck's outputs.hdf5 or <deck stem>.h5
  std::string json_path;     // crossing table as JSON; empty: the deck's outputs.json or none
  std::string command_line;  // provenance
  // adam verify: > 0 simulates each root-locus crossing at (1 -+ verify_margin) x its speed
  // and compares the time history's mode with the eigenvalue (NumericalError if one disagrees,
  // after the file is written).
  double verify_margin = 0.0;
};

// Returns 0. Throws NumericalError for analysis failures (the result file is then not created).
int RunJob(const Deck& deck, const JobRequest& request, std::ostream& out);

}  // namespace adam::cli
