// The deck's simulations, each on its own: one that fails (CVODE, a missing flutter crossing
// for its flutter_fraction) is a finding, and the others still run. Each streams its time
// history to the file as it goes, so Write has nothing left to do.
#include "tools/cli/analysis.h"

namespace adam::cli {
namespace {

class ThisAnalysis final : public Analysis {
 public:
  AnalysisKind kind() const override { return AnalysisKind::kSimulations; }
  bool Wanted(const Deck& deck, const JobRequest& request) const override {
    return request.simulations && !deck.simulations.empty();
  }
  std::vector<AnalysisKind> needs() const override { return {AnalysisKind::kFits}; }

  void Run(JobContext& job) const override {
    const AnalysedLoops loops = job.state.Loops();
    RunEachItem(
        job, kind(), job.deck.simulations, [](const SimulationSpec& s) { return s.name; },
        [&](const SimulationSpec& spec) {
          RunDeckSimulation(job.deck, spec, job.state.fits, loops, job.file, job.details);
        });
  }
  void Write(JobContext&) const override {}
  // The growth rates and frequencies against the eigenvalues are details (--verbose).
  void Report(JobContext& job) const override {
    job.out << "simulations: " << job.deck.simulations.size()
            << " time histories (their checks against the eigenvalues: --verbose)\n";
  }
};

}  // namespace

const Analysis& SimulationsAnalysis() {
  static const ThisAnalysis analysis;
  return analysis;
}

}  // namespace adam::cli
