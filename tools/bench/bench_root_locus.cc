// Times a velocity root locus (models/velocity_root_locus.h) of a 100-state model over 100
// velocities: 25 modes with a Roger fit of 2 lags (2 x 25 + 2 x 25 states). The aerodynamic
// matrices are random but small against the structure, so that the locus looks like a wing's.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "models/velocity_root_locus.h"

int main() {
  constexpr int kModes = 25;
  constexpr double kPi = 3.14159265358979323846;
  std::srand(2);
  adam::AeroelasticPlant plant;
  adam::ModalStructure& s = plant.structure;
  for (int i = 0; i < kModes; ++i) s.coordinates.push_back("mode" + std::to_string(i + 1));
  s.mass = Eigen::MatrixXd::Identity(kModes, kModes);
  s.damping = Eigen::MatrixXd::Zero(kModes, kModes);
  Eigen::VectorXd omega(kModes);
  for (int i = 0; i < kModes; ++i) omega(i) = 2.0 * kPi * (2.0 + 1.5 * i);
  s.stiffness = omega.cwiseAbs2().asDiagonal();
  plant.reference.semichord = 1.0;
  plant.reference.reference_area = 1e-3;
  adam::RogerFit fit;
  fit.lags = {0.2, 0.6};
  for (int j = 0; j < 5; ++j) fit.coefficients.push_back(Eigen::MatrixXd::Random(kModes, kModes));

  adam::FlutterOptions options;
  options.density = 1.225;
  for (int i = 0; i < 100; ++i) options.velocities.push_back(20.0 + 3.0 * i);
  const auto start = std::chrono::steady_clock::now();
  const adam::VelocityRootLocus locus = adam::ComputeVelocityRootLocus(plant, fit, options);
  const std::chrono::duration<double> elapsed = std::chrono::steady_clock::now() - start;
  std::printf("root locus: %d states, %zu velocities, %zu branches kept, %zu crossings: %.3f s\n",
              4 * kModes, options.velocities.size(), locus.branch_names.size(),
              locus.crossings.size(), elapsed.count());
  return 0;
}
