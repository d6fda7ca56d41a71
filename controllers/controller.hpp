// The controller interface and the design model a controller is built from. A controller
// knows nothing of the FE code or of DDS: the plant publishes the design model once.
//
//   in   y(k)   one value per sensor channel, in the order of DesignModel::sensors
//               (ft, rad, ft/s, rad/s, ft/s^2, rad/s^2)
//   out  F_c(k) one command per actuator, in the order of DesignModel::actuators
//               (lbf or ft-lbf, output units: the steady-state force asked for)
#pragma once

#include <Eigen/Dense>
#include <memory>
#include <string>
#include <vector>

namespace scole {

struct DesignModel {
  struct Channel {
    std::string name;
    int dof = 0;   // 6 node + dir
    int kind = 0;  // sensors: 0 displacement, 1 velocity, 2 acceleration; actuators: 0
  };
  std::vector<Channel> sensors, actuators;
  Eigen::VectorXd omega_rad_s;           // the design's modes (rigid-body modes first, 0)
  Eigen::MatrixXd X_sensor;              // mode rows at the sensor channels' DOF (channels x modes)
  Eigen::MatrixXd MX_sensor;             // rows of M X at those DOF (modal filter, Eq. 51)
  Eigen::MatrixXd X_actuator;            // mode rows at the actuators' DOF (actuators x modes)
  Eigen::MatrixXd MX_actuator;           // rows of M X at those DOF (projection, Eq. 50)
  Eigen::MatrixXd M_actuator;            // the mass matrix block at the actuators' DOF (Eq. 60)
  Eigen::VectorXd m_sensor, m_actuator;  // diagonal mass entries (Eq. 64)
  double act_a_per_s = -10, act_b = 1;   // Eq. (27)
  double dt_s = 0.01;
};

class Controller {
 public:
  virtual ~Controller() = default;
  virtual std::string name() const = 0;
  // The feedback command of step k from the measurements of step k.
  virtual Eigen::VectorXd command(long long k, const Eigen::VectorXd& y) = 0;
};

}  // namespace scole
