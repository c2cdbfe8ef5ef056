#pragma once
// Whether a long time history ends in a settled oscillation (a limit cycle, e.g. of a loop with
// a rate-limited actuator or hinge freeplay), and its amplitude and frequency. Method, on the
// last part of the record (LimitCycleOptions::analysed_fraction):
//  - level: the midrange (max + min) / 2 of that part;
//  - cycles: between successive upward crossings of the level (linearly interpolated);
//  - amplitude of each cycle: (max - min) / 2 over it, the extremes refined by a parabola
//    through the largest sample and its neighbours;
//  - period: (last crossing - first crossing) / cycles, so it is an average over all of them;
//  - a limit cycle if every cycle's amplitude is within amplitude_tolerance (relative) of their
//    mean, else decaying or growing by the last cycle's amplitude against the first's.
// No model of the signal is assumed (no sinusoid): a freeplay oscillation's flattened waveform
// is measured as it is.
#include <Eigen/Dense>
#include <string>

namespace adam {

enum class OscillationKind { kLimitCycle, kDecaying, kGrowing, kNoOscillation };

// "limit cycle", "decaying", "growing", "no oscillation".
const char* OscillationKindName(OscillationKind kind);

struct LimitCycleOptions {
  double analysed_fraction = 0.5;     // the last part of the record, in (0, 1]
  int min_cycles = 4;                 // full cycles needed, >= 2
  double amplitude_tolerance = 0.01;  // relative spread of the cycles' amplitudes, > 0
  // Half-ranges at or below this are no oscillation; 0 means 1e-9 of the record's max |y|.
  double amplitude_floor = 0.0;
};

struct OscillationAssessment {
  OscillationKind kind = OscillationKind::kNoOscillation;
  // Limit cycle: the mean of the cycles' amplitudes; decaying or growing: the last cycle's;
  // no oscillation: the half-range of the analysed part.
  double amplitude = 0.0;
  double level = 0.0;         // the level oscillated about (midrange)
  double period_s = 0.0;      // 0 when no cycle was found
  double frequency_hz = 0.0;  // 1 / period_s, or 0
  int cycles = 0;             // full cycles in the analysed part (also when too few)
  // Largest |a_c - mean a| / mean a over the cycles, and (a_last / a_first)^(1 / (cycles - 1)).
  double amplitude_spread = 0.0;
  double amplitude_ratio_per_cycle = 1.0;

  std::string Describe() const;  // e.g. "limit cycle: amplitude 0.1234, 2.5 Hz over 12 cycles"
};

// samples y(t_0 + k sample_step_s). Throws std::invalid_argument for a step that is not > 0,
// fewer than 8 samples, a non-finite sample, or options out of range (naming the field).
OscillationAssessment AssessOscillation(const Eigen::VectorXd& samples, double sample_step_s,
                                        const LimitCycleOptions& options = {});

}  // namespace adam
