// The deck's gust sweeps (analyses.gust_sweeps), each on its own as the simulations are.
#include "tools/cli/analysis.h"

namespace adam::cli {
namespace {

class ThisAnalysis final : public Analysis {
 public:
  AnalysisKind kind() const override { return AnalysisKind::kGustSweeps; }
  bool Wanted(const Deck& deck, const JobRequest& request) const override {
    return request.simulations && !deck.gust_sweeps.empty();
  }
  std::vector<AnalysisKind> needs() const override { return {AnalysisKind::kFits}; }

  void Run(JobContext& job) const override {
    const AnalysedLoops loops = job.state.Loops();
    RunEachItem(
        job, kind(), job.deck.gust_sweeps, [](const GustSweepSpec& s) { return s.simulation.name; },
        [&](const GustSweepSpec& sweep) {
          RunDeckGustSweep(job.deck, sweep, job.state.fits, loops, job.file, job.details);
        });
  }
  void Write(JobContext&) const override {}
  void Report(JobContext&) const override {}
};

}  // namespace

const Analysis& GustSweepsAnalysis() {
  static const ThisAnalysis analysis;
  return analysis;
}

}  // namespace adam::cli
