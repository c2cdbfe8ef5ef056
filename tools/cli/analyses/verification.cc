// adam verify: every root-locus (or z-plane) crossing of the loop the deck defines simulated
// just below and just above its speed; a crossing its time histories do not confirm is a
// finding.
#include "tools/cli/analysis.h"

namespace adam::cli {
namespace {

class ThisAnalysis final : public Analysis {
 public:
  AnalysisKind kind() const override { return AnalysisKind::kVerification; }
  bool Wanted(const Deck& deck, const JobRequest& request) const override {
    return request.verify_margin > 0.0 && deck.flutter;
  }
  std::vector<AnalysisKind> needs() const override {
    return {AnalysisKind::kFits, AnalysisKind::kFlutter, AnalysisKind::kClosedLoopFlutter};
  }

  // Streaming: each simulation goes to the file as it runs.
  void Run(JobContext& job) const override {
    JobState& state = job.state;
    state.verification =
        Verify(job.deck, state.fits, state.Loops(), job.request.verify_margin, job.file, job.details);
    const long disagreements = CountDisagreements(state.verification);
    if (disagreements > 0) {
      job.Find(ToString(kind()), std::to_string(disagreements) + " of " +
                                     std::to_string(state.verification.size()) +
                                     " crossings are not confirmed by their time histories "
                                     "(see the table)");
    }
  }
  void Write(JobContext&) const override {}
  void Report(JobContext& job) const override {
    job.out << "\n"
            << FormatVerification(job.state.verification, job.request.verify_margin,
                                  job.deck.plant.units)
            << "\n";
  }
};

}  // namespace

const Analysis& VerificationAnalysis() {
  static const ThisAnalysis analysis;
  return analysis;
}

}  // namespace adam::cli
