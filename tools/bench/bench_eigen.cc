// Times the two eigen backends (engine/eigen_analysis.h) on random matrices of 100 and 400
// states, with eigenvectors as the root locus needs them, and prints Eigen / LAPACK.
#include <chrono>
#include <cstdio>
#include <cstdlib>

#include "engine/eigen_analysis.h"

namespace {

double SecondsPerDecomposition(const Eigen::MatrixXd& a, adam::EigenBackend backend, int repeats) {
  double checksum = 0.0;
  const auto start = std::chrono::steady_clock::now();
  for (int r = 0; r < repeats; ++r) {
    checksum += adam::ComputeEigenDecomposition(a, backend).values.real().sum();
  }
  const std::chrono::duration<double> elapsed = std::chrono::steady_clock::now() - start;
  if (checksum != checksum) std::printf("NaN checksum\n");  // keeps the work observable
  return elapsed.count() / repeats;
}

}  // namespace

int main() {
  std::srand(1);
  std::printf("%8s %14s %14s %14s\n", "states", "LAPACK [ms]", "Eigen [ms]", "Eigen/LAPACK");
  for (int n : {100, 400}) {
    const Eigen::MatrixXd a = Eigen::MatrixXd::Random(n, n);
    const int repeats = n <= 100 ? 50 : 5;
    SecondsPerDecomposition(a, adam::EigenBackend::kLapack, 1);  // warm-up (thread pool, pages)
    const double lapack = SecondsPerDecomposition(a, adam::EigenBackend::kLapack, repeats);
    const double eigen = SecondsPerDecomposition(a, adam::EigenBackend::kEigen, repeats);
    std::printf("%8d %14.3f %14.3f %14.2f\n", n, 1e3 * lapack, 1e3 * eigen, eigen / lapack);
  }
  return 0;
}
