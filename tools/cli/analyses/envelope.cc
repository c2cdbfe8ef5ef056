// The flight envelope (analyses.envelope) as one analysis of `adam run` and `adam flutter`:
// the sweep of tools/cli/envelope.h on this process alone (`adam envelope` runs it on MPI).
#include "outputs/summary.h"
#include "tools/cli/analysis.h"
#include "tools/cli/envelope.h"

namespace adam::cli {
namespace {

class ThisAnalysis final : public Analysis {
 public:
  AnalysisKind kind() const override { return AnalysisKind::kEnvelope; }
  bool Wanted(const Deck& deck, const JobRequest& request) const override {
    return deck.envelope && request.flutter && request.verify_margin == 0.0;
  }

  void Run(JobContext& job) const override {
    const EnvelopeSetup setup(job.deck);
    job.file.StartEnvelope(setup.layout());
    job.state.envelope = RunEnvelopeSweep(setup, &job.file, {});
    job.state.envelope_methods = setup.layout().methods;
    for (const std::string& failure : job.state.envelope->failures) {
      job.Fail(ToString(kind()), failure);
    }
    int failing = 0;
    for (const EnvelopePointResult& p : job.state.envelope->points) {
      const RequirementVerdict v = p.overall();
      failing += v == RequirementVerdict::kFail || v == RequirementVerdict::kInconclusive;
    }
    if (failing > 0) {
      job.Find(ToString(kind()), std::to_string(failing) + " point(s) fail a requirement or "
                                 "are inconclusive (/envelope/points/verdict)");
    }
  }

  void Write(JobContext& job) const override {
    job.file.FinishEnvelope(job.state.envelope->matched, job.state.envelope->points);
  }

  void Report(JobContext& job) const override {
    job.out << FormatEnvelopeTable(job.state.envelope->points, job.state.envelope_methods,
                                   job.state.envelope->matched, job.deck.plant.units)
            << "\n";
  }
};

}  // namespace

const Analysis& EnvelopeAnalysis() {
  static const ThisAnalysis analysis;
  return analysis;
}

}  // namespace adam::cli
