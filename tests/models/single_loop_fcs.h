#pragma once
// The paper's Eq. 9 loop with one of each segment, shared by the flight-control tests:
//   sensors.<measurement>  ->  control: cmd = controller(sign * <measurement>)
//   -> actuator: angle = actuator(cmd [+ pilot.cmd])  ->  plant.<surface>
// Without an actuator block, control.cmd drives the surface directly.
#include <optional>
#include <string>

#include "models/fitting.h"
#include "models/flight_control_system.h"

namespace adam::test_cases {

inline BlockSpec MakeBlock(const std::string& name, BlockSpec::Kind kind, double gain = 1.0) {
  BlockSpec b;
  b.name = name;
  b.kind = kind;
  b.gain = gain;
  return b;
}

struct SingleLoop {
  Measurement measurement;
  BlockSpec controller;          // SISO, ports "in" and "out"
  double feedback_sign = 1.0;    // on the measurement at the controller's input
  std::optional<BlockSpec> actuator;
  std::string surface;
  bool pilot_input = false;      // external input "pilot.cmd" added to the actuator command
};

inline FlightControlSystem MakeSingleLoop(const SingleLoop& spec) {
  const std::string& sensed = spec.measurement.name;
  Segment sensors;
  sensors.name = "sensors";
  sensors.kind = SegmentKind::kSensor;
  sensors.measurements = {spec.measurement};
  Segment control;
  control.name = "control";
  control.kind = SegmentKind::kController;
  control.inputs = {sensed};
  control.blocks = {spec.controller};
  control.connections = {{spec.controller.name + ".in", {{sensed, spec.feedback_sign}}}};
  control.outputs = {{"cmd", {{spec.controller.name + ".out", 1.0}}}};
  FlightControlSystem fcs;
  fcs.segments = {sensors, control};
  fcs.loop = {{"control." + sensed, {{"sensors." + sensed, 1.0}}}};
  LinearCombination command = {{"control.cmd", 1.0}};
  if (spec.pilot_input) {
    fcs.external_inputs = {"pilot.cmd"};
    command.push_back({"pilot.cmd", 1.0});
  }
  if (!spec.actuator) {
    fcs.loop.push_back({"plant." + spec.surface, command});
    return fcs;
  }
  Segment actuator;
  actuator.name = "actuator";
  actuator.kind = SegmentKind::kActuator;
  actuator.inputs = {"cmd"};
  actuator.blocks = {*spec.actuator};
  actuator.connections = {{spec.actuator->name + ".in", {{"cmd", 1.0}}}};
  actuator.outputs = {{"angle", {{spec.actuator->name + ".out", 1.0}}}};
  fcs.segments.push_back(actuator);
  fcs.loop.push_back({"actuator.cmd", command});
  fcs.loop.push_back({"plant." + spec.surface, {{"actuator.angle", 1.0}}});
  return fcs;
}

// A plant without air (density 0) m x'' + c x' + k x = d with m = 1, c = 3, k = 2, i.e.
// 1/((s + 1)(s + 2)), closed by x -> -K/s -> d: the textbook loop L(s) = K / (s (s + 1)(s + 2)),
// gain margin 6/K at the phase crossover sqrt(2) rad/s, critical gain 6.
struct TextbookLoop {
  AeroelasticPlant plant;
  AeroFit fit;
  FlightControlSystem fcs;
};

inline TextbookLoop MakeTextbookLoop(double gain) {
  TextbookLoop t;
  ModalStructure& s = t.plant.structure;
  s.coordinates = {"x"};
  s.control_surfaces = {"force"};
  s.mass = Eigen::MatrixXd::Ones(1, 1);
  s.damping = Eigen::MatrixXd::Constant(1, 1, 3.0);
  s.stiffness = Eigen::MatrixXd::Constant(1, 1, 2.0);
  s.mass_sc = s.damping_sc = Eigen::MatrixXd::Zero(1, 1);
  s.stiffness_sc = -Eigen::MatrixXd::Ones(1, 1);
  AeroTable table;
  table.reduced_frequencies = {0.0, 0.5, 1.0};
  table.matrices.assign(3, Eigen::MatrixXcd::Zero(1, 2));
  t.plant.tables = {table};
  RogerOptions options;
  options.lags = {0.5};
  t.fit = FitRoger(table, options);

  SingleLoop loop;
  loop.measurement = {"x", 0, Eigen::VectorXd::Ones(1), "m"};
  loop.controller = MakeBlock("i", BlockSpec::Kind::kIntegrator, gain);
  loop.feedback_sign = -1.0;
  loop.surface = "force";
  t.fcs = MakeSingleLoop(loop);
  return t;
}

}  // namespace adam::test_cases
