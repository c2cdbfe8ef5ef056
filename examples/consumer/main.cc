// Uses adam as an installed library: a damped oscillator simulated by CVODE against its closed
// form, then a shipped deck read and its flutter speed found by p-k. Usage:
//   adam_consumer models/hodges_pierce/hodges_pierce.yaml
// Exit 0 when both numbers agree with their references, 1 otherwise.
#include <cmath>
#include <cstdio>
#include <exception>
#include <vector>

#include <adam/engine/simulator.h>
#include <adam/engine/state_space.h>
#include <adam/inputs/deck.h>
#include <adam/models/pk_method.h>

namespace {

// The sink keeps the last sample: x(t_final).
class LastSample : public adam::OutputSink {
 public:
  void Append(double t, const Eigen::VectorXd& x, const Eigen::VectorXd&) override {
    t_ = t;
    x_ = x;
  }
  double t() const { return t_; }
  const Eigen::VectorXd& x() const { return x_; }

 private:
  double t_ = 0.0;
  Eigen::VectorXd x_;
};

// x'' + 2 zeta w x' + w^2 x = 0 from x(0) = 1, x'(0) = 0; returns |x_cvode(1) - x_exact(1)|.
double OscillatorError() {
  const double w = 10.0, zeta = 0.05;
  adam::StateSpace system;
  system.A.resize(2, 2);
  system.A << 0.0, 1.0, -w * w, -2.0 * zeta * w;
  system.B = Eigen::MatrixXd::Zero(2, 1);
  system.C = Eigen::MatrixXd::Identity(2, 2);
  system.D = Eigen::MatrixXd::Zero(2, 1);
  system.state_names = {"x", "xdot"};
  system.input_names = {"u"};
  system.output_names = {"x", "xdot"};
  adam::SimulationOptions options;
  options.t_final = 1.0;
  options.output_step = 0.01;
  options.rtol = 1e-10;
  options.atol = 1e-12;
  LastSample sink;
  adam::SimulateLti(system, Eigen::Vector2d(1.0, 0.0), nullptr, options, sink);
  const double wd = w * std::sqrt(1.0 - zeta * zeta), t = sink.t();
  const double exact = std::exp(-zeta * w * t) *
                       (std::cos(wd * t) + zeta * w / wd * std::sin(wd * t));
  return std::abs(sink.x()(0) - exact);
}

// The lowest p-k flutter speed of the deck's plant on its first table, with its own sweep.
double PkFlutterSpeed(const char* deck_path) {
  const adam::Deck deck = adam::ReadDeck(deck_path);
  adam::FlutterOptions options;
  options.density = deck.flutter->density;
  options.velocities = deck.flutter->velocities;
  const adam::PkResult pk = adam::RunPkAnalysis(deck.plant, deck.plant.tables.front(), options);
  for (const adam::Crossing& crossing : pk.crossings) {
    if (crossing.kind == adam::Crossing::Kind::kFlutter) return crossing.speed;
  }
  return NAN;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: adam_consumer DECK\n");
    return 2;
  }
  try {
    // CVODE at rtol 1e-10, atol 1e-12 over 1.6 periods: the error is far below 1e-7.
    const double error = OscillatorError();
    // Hodges & Pierce, exact Theodorsen (models/hodges_pierce/README.md): 218.3915 m/s; p-k
    // on the deck's table lands within 0.001 % of it, 0.01 % is allowed.
    const double speed = PkFlutterSpeed(argv[1]), reference = 218.3915;
    const double relative = std::abs(speed - reference) / reference;
    std::printf("oscillator |x - x_exact| at 1 s: %.3g; p-k flutter speed %.4f m/s (%.2g from %.4f)\n",
                error, speed, relative, reference);
    return error < 1e-7 && relative < 1e-4 ? 0 : 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "adam_consumer: %s\n", e.what());
    return 1;
  }
}
