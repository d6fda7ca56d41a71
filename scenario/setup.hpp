// A run's setup, built from a scenario: the FE model and its modes, the maneuver, the actuator
// and sensor specs, the input matrices and the design model the controllers are built from.
// Every node builds its part from it (the plant node its Plant, the sensors node its SensorBank
// on sensor_truth, the actuators node its ActuatorBank, the maneuver node maneuver_command);
// a process of its own builds only the parts it uses (SetupParts); no DDS here. Everything here
// is deterministic.
#pragma once

#include <Eigen/Dense>
#include <memory>
#include <string>
#include <vector>

#include "actuators/actuator.hpp"
#include "controllers/controller.hpp"
#include "maneuver/maneuver.hpp"
#include "plant/dynamics.hpp"
#include "plant/fem.hpp"
#include "plant/modes.hpp"
#include "plant/rotating.hpp"
#include "scenario/scenario.hpp"
#include "sensors/sensor.hpp"

namespace scole {

// What a setup holds. Full: everything below. Placement: what the sensors, actuators and
// maneuver nodes use, and no more: the scenario, the FE model (its structure, M and K), the
// mass properties (ma.mass alone: no modes), the maneuver and its Eq. (22) loads (rt.Fa,
// rt.Fcen: no rotating-frame matrices), the actuator and sensor specs and the maneuver's
// actuators; no input matrix B, Va, Vc, Xr, MXr or design model. Every value it has is the one
// Full gives, bit for bit. A process that needs no modes does not build them: on the
// mesh-converged model the modes and the rotating-frame matrices are five dof x dof matrices.
enum class SetupParts { Full, Placement };

struct RunSetup {
  SetupParts parts = SetupParts::Full;
  Scenario sc;
  FEModel fe;
  ModalAnalysis ma;
  RotatingTerms rt;
  Maneuver reference = Maneuver::rest();  // continuous profile followed by the nominal frame
  Maneuver command = Maneuver::rest();    // the profile the maneuver command issues
  std::vector<ActuatorSpec> actuators;    // Eq. (27) per actuator, saturation in command units
  std::vector<SensorSpec> sensors;
  Eigen::MatrixXd B;       // dof x (actuators + 1): the last column is the disturbance
  Eigen::VectorXd Va, Vc;  // the maneuver's applied load per theta_ddot, theta_dot^2
  DesignModel design;
  // The Eq. (22) loads per theta_ddot and theta_dot^2 as the distributed maneuver computes
  // them: rt.Fa and rt.Fcen with each node's share off by the scenario's
  // maneuver.distribution_mass_error (equal to them when it is 0).
  Eigen::VectorXd Fa_dist, Fcen_dist;
  std::vector<int> maneuver_actuators;  // moment node's rx, ry, rz in `actuators`, -1 if absent
  int moment_node = 0;                  // maneuver.moment_node (the shuttle by default)
  std::vector<int> dof_actuator;        // distributed maneuver: the actuator at each DOF
  int shuttle = 0, hub = 0;
  double I_axis = 0;        // n^T I_cm n, slug ft^2
  Eigen::MatrixXd Xr, MXr;  // rigid-body modes and M times them (elastic part of x)
};

// Throws std::invalid_argument naming what is wrong.
RunSetup make_setup(const Scenario& sc, SetupParts parts = SetupParts::Full);
// make_setup(load_for_run(path, steps), parts), shared by the parts of one node.
std::shared_ptr<const RunSetup> load_setup(const std::string& path, long long steps,
                                           SetupParts parts = SetupParts::Full);
// The true value of each sensor channel from the plant's output.
Eigen::VectorXd sensor_truth(const RunSetup& s, const PlantOutput& o);
// The same from the displacements, velocities and accelerations of every DOF.
Eigen::VectorXd sensor_truth(const RunSetup& s, const double* x, const double* x_dot,
                             const double* x_ddot);
// The maneuver's command per actuator at step k, output units (zero unless the maneuver is
// switched at samples through the shuttle's moment actuators).
Eigen::VectorXd maneuver_command(const RunSetup& s, long long k);
// The input F_c of Eq. (27): the maneuver's command plus the feedback.
Eigen::VectorXd actuator_input(const RunSetup& s, const Eigen::VectorXd& command_output_units);
// Appends the disturbance column to an actuator profile (a constant force over the step).
ForceProfile with_disturbance(const RunSetup& s, long long k, ForceProfile p);
// Antenna (hub) rotation relative to the shuttle, rad about x0, y0, z0 (Fig. 8).
Eigen::Vector3d antenna_rotation(const RunSetup& s, const Eigen::VectorXd& x);

// A small-motion or numerical failure of the plant at a step, or "" when the state is fine.
std::string check_state(const RunSetup& s, const PlantOutput& o);

}  // namespace scole
