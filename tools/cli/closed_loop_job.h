#pragma once
// The closed-loop part of a job: what `analyses.closed_loop` asks for, with the deck's flight
// control system closed around each fit's plant.
#include <optional>
#include <ostream>
#include <vector>

#include "inputs/deck.h"
#include "models/closed_loop_analysis.h"
#include "models/flight_control_system.h"
#include "outputs/result_file.h"
#include "tools/cli/job_steps.h"

namespace adam::cli {

// What the rest of the job uses: the closed-loop crossings (empty when the deck has no flutter
// sweep or asks for none) and the margin survey, if the deck asks for one.
struct ClosedLoopOutcome {
  std::vector<Crossing> crossings;
  std::optional<MarginSurvey> margins;
};

// Closed-loop flutter (root locus and p-k, or the z-plane root locus of a sampled loop), then,
// unless `flutter_only`, gain sweeps, gain root loci, margins and frequency responses, written
// to the file; tables to `out` when `report`.
ClosedLoopOutcome RunClosedLoop(const Deck& deck, const std::vector<JobFit>& fits,
                                const ClosedLoopBuilder& builder, bool report, bool flutter_only,
                                ResultFile& file, std::ostream& out);

}  // namespace adam::cli
