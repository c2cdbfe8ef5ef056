#pragma once
// The self-describing HDF5 result file of a run (docs/hdf5-layout.md lists every group,
// dataset and attribute). Every physical quantity carries a "unit" attribute; strings are
// variable-length UTF-8, which h5py, MATLAB's h5read and h5dump all read.
//
// A failed run must never leave a file that looks complete (docs/STYLE.md, "Errors"): the file
// is written as "<path>.tmp-<pid>" and renamed to <path> only by Commit(); a ResultFile
// destroyed without Commit() deletes its temporary.
//
//   ResultFile file("case.h5", plant.units);
//   file.WriteProvenance(provenance);
//   file.WriteModel(plant);
//   ...
//   TimeHistoryWriter sink = file.StartTimeHistory(spec);
//   SolverStatistics stats = SimulateLti(system, x0, input, options, sink);
//   sink.Finish(stats);
//   file.Commit();
//
// Failures of the HDF5 library throw std::runtime_error naming the file, the object and
// HDF5's own message; inconsistent arguments throw std::invalid_argument with the sizes.
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "engine/frequency_response.h"
#include "engine/simulator.h"
#include "models/aeroelastic_plant.h"
#include "models/closed_loop_analysis.h"
#include "models/flutter_analysis.h"
#include "models/pk_method.h"
#include "models/rational_fit.h"

namespace adam {

struct Provenance {
  std::string deck_path;
  std::string deck_text;      // the whole deck, stored verbatim in /provenance/deck
  std::string command_line;
};

// p-k curves on a velocity sweep as plain matrices: one row per mode, one column per velocity
// (for sweeps that do not come from RunPkAnalysis).
struct PkCurves {
  double density = 0.0;                   // [mass/length^3]
  std::vector<double> velocities;         // [length/time]
  std::vector<std::string> mode_names;
  Eigen::MatrixXd damping_ratio;          // zeta = -Re(s) / |s|  (modes x velocities)
  Eigen::MatrixXd frequency_hz;           // Im(s) / 2 pi          (modes x velocities)
};

// What a time history is and how its columns are labelled.
struct TimeHistorySpec {
  std::string name;                       // group /simulations/<name>
  std::string fit;                        // the fit whose state space was simulated
  double velocity = 0.0;                  // [length/time]
  double density = 0.0;                   // [mass/length^3]
  std::vector<std::string> state_names, state_units;    // n_x each
  std::vector<std::string> output_names, output_units;  // n_y each
};

// What a frequency response is, for the attributes of /frequency_responses/<name>.
struct FrequencyResponseInfo {
  std::string what;                   // "closed loop", "closed loop opened at ...", "segment ..."
  std::string fit;                    // the fit of the plant inside (empty for a segment alone)
  double velocity = 0.0;              // [length/time]
  double density = 0.0;               // [mass/length^3]
  // The loop cuts. A channel whose input and output are both named by a cut is a broken loop
  // G with loop transfer L = -G (engine/interconnection.h).
  std::vector<std::string> open_at;
};

class ResultFile;

// Streams simulation samples into /simulations/<name>: rows are buffered one chunk at a time
// and appended to extendible, chunked, deflate-compressed datasets, so memory stays flat
// however long the run. The group's attribute "complete" is 0 until Finish().
class TimeHistoryWriter : public OutputSink {
 public:
  TimeHistoryWriter(TimeHistoryWriter&&) noexcept;
  TimeHistoryWriter& operator=(TimeHistoryWriter&&) noexcept;
  ~TimeHistoryWriter() override;

  // Throws std::invalid_argument if x or y has the wrong size, or after Finish().
  void Append(double t, const Eigen::VectorXd& x, const Eigen::VectorXd& y) override;

  // Writes the buffered rows and the solver statistics, sets complete = 1 and closes the
  // datasets. Appending afterwards is an error.
  void Finish(const SolverStatistics& statistics);

  long rows_written() const;   // rows in the file plus those still buffered
  int chunk_rows() const;      // rows per HDF5 chunk (and per buffered block)

 private:
  friend class ResultFile;
  struct Impl;
  explicit TimeHistoryWriter(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

class ResultFile {
 public:
  // Creates "<path>.tmp-<pid>" (truncating a stale one). `units` labels every quantity.
  ResultFile(const std::string& path, const UnitSystem& units);
  ResultFile(const ResultFile&) = delete;
  ResultFile& operator=(const ResultFile&) = delete;
  // Without Commit(): closes and deletes the temporary file.
  ~ResultFile();

  const std::string& path() const;
  const std::string& temporary_path() const;

  // Root attributes adam_version, created (UTC ISO 8601), deck_path, command_line, the unit
  // system; dataset /provenance/deck.
  void WriteProvenance(const Provenance& provenance);

  // /model: coordinate and control-surface names, M, C, K (and the coupling matrices), the
  // aerodynamic reference.
  void WriteModel(const AeroelasticPlant& plant);

  // /fits/<name>: the table the fit was made from, the fit evaluated at the table's k, its
  // coefficients and FitErrors.
  void WriteFit(const std::string& name, const AeroFit& fit, const AeroTable& table);
  // /fits/<name> for a Pade fit made on several k sub-ranges: the table once, then one group
  // /fits/<name>/range_<i> per sub-range.
  void WritePadeRanges(const std::string& name, const std::vector<PadeFit>& ranges,
                       const AeroTable& table);

  // /flutter/<locus.fit>: velocities, eigenvalues, damping ratio and frequency per branch.
  void WriteRootLocus(const VelocityRootLocus& locus);

  // /pk: the p-k sweep.
  void WritePk(const PkCurves& curves);
  // /pk from RunPkAnalysis: the curves above (damping ratio from s, frequency from |Im s|) plus
  // the eigenvalues, the p-k damping g, the frequency in rad/time and the reduced frequency.
  // The crossings go to WriteCrossings with the others.
  void WritePk(const PkResult& pk);

  // /crossings: one column per field of Crossing (all methods and fits together).
  void WriteCrossings(const std::vector<Crossing>& crossings);

  // The same three with the flight control system closed: /closed_loop/root_locus/<locus.fit>,
  // /closed_loop/pk and /closed_loop/crossings, laid out as /flutter/<fit>, /pk, /crossings.
  void WriteClosedLoopRootLocus(const VelocityRootLocus& locus);
  void WriteClosedLoopPk(const PkResult& pk);
  void WriteClosedLoopCrossings(const std::vector<Crossing>& crossings);

  // /closed_loop/z_plane/<fit>: a sampled-data loop's z-roots over speed (branches x
  // velocities, as z and as the principal s = ln(z) / T), the frame period T, and its crossings
  // of |z| = 1 with z, the unaliased s and whether the mode had aliased.
  void WriteSampledRootLocus(const std::string& fit, const SampledRootLocus& locus);

  // /closed_loop/gain_sweeps/<name>: the multipliers, each multiplier's crossings as
  // crossings_<i> (columns as /crossings), and the lowest destabilizing flutter speed per
  // multiplier and method.
  void WriteGainSweep(const std::string& name, const GainSweep& sweep);

  // /closed_loop/gain_root_loci/<name>: eigenvalues over the multipliers at a fixed flight
  // condition, and the critical multipliers (a sampled loop's: z_real, z_imag and the frame
  // period as well; the eigenvalue datasets then hold the principal s = ln(z) / T, and the
  // crossings' eigenvalue z).
  void WriteGainRootLocus(const std::string& name, const GainRootLocus& locus);

  // /closed_loop/margins: per loop and velocity the loop-at-a-time margins and the verdict
  // against the requirement, per velocity the closed loop's stability and the multiloop
  // measures, and every crossover as a flat table indexed by loop and velocity.
  void WriteMarginSurvey(const MarginSurvey& survey);

  // /frequency_responses/<name>: the response, its Bode curves (phase unwrapped along the
  // grid, engine/frequency_response.h ToBode) and its channel names.
  void WriteFrequencyResponse(const std::string& name, const FrequencyResponse& response,
                              const FrequencyResponseInfo& info);

  // Creates /simulations/<spec.name>. The writer shares the open file; Commit() requires every
  // writer to have been finished.
  TimeHistoryWriter StartTimeHistory(const TimeHistorySpec& spec);

  // Flushes, closes and renames the temporary to path(). Throws std::logic_error if a time
  // history is still streaming, std::runtime_error if closing or renaming fails.
  void Commit();

 private:
  struct Impl;
  std::shared_ptr<Impl> impl_;
};

}  // namespace adam
