// The components of a run, each the whole logic of one process of the distributed
// co-simulation, and the samples that pass between them at step k:
//
//   plant     --PlantOutput(k)-->  sensors   --y(k)-->  controller  --fb(k)-->  actuators
//     ^                                         maneuver_command --m(k)-------->  |
//     +------------------------ ActuatorStep(k): force profile over [t_k, t_k+1] -+
//
// The recorder joins as an observer of PlantOutput(k) and ActuatorStep(k-1). The in-process
// runner chains the same objects in the same order, so a distributed run computes the same
// doubles and gives the same digest.
#pragma once

#include <Eigen/Dense>
#include <deque>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "record.hpp"
#include "simulation.hpp"

namespace scole {

// What the actuators did over [t_k, t_k+1].
struct ActuatorStep {
  long long step = 0;
  ForceProfile profile;       // actuators, then the disturbance column: what the plant applies
  Eigen::VectorXd command;    // maneuver + applied feedback, output units (lbf, ft-lbf)
  Eigen::VectorXd feedback;   // the feedback applied at this step (after the command delay)
  Eigen::VectorXd force_end;  // actuator outputs at t_{k+1}
};

class PlantComponent {
 public:
  explicit PlantComponent(const RunSetup& s);
  const PlantOutput& output() const { return out_; }  // at the current step
  long long step() const { return k_; }
  // Advances from step k (the current one) to k + 1. Returns "" or the failure's cause (the
  // integrator failed, or the state broke the small-motion limits); on failure the output is
  // left at step k.
  std::string advance(const ActuatorStep& a);
  const Plant& plant() const { return *plant_; }

 private:
  const RunSetup& s_;
  std::unique_ptr<Plant> plant_;
  PlantOutput out_;
  long long k_ = 0;
};

class SensorComponent {
 public:
  explicit SensorComponent(const RunSetup& s);
  Eigen::VectorXd measure(long long k, const PlantOutput& o) const;

 private:
  const RunSetup& s_;
  SensorBank bank_;
};

class ActuatorComponent {
 public:
  explicit ActuatorComponent(const RunSetup& s);
  // Applies the command delay to `feedback`, adds it to `maneuver` (maneuver_command(s, k),
  // from the maneuver process in a distributed run), runs Eq. (27).
  ActuatorStep step(long long k, const Eigen::VectorXd& maneuver, const Eigen::VectorXd& feedback);

 private:
  const RunSetup& s_;
  ActuatorBank bank_;
  std::deque<Eigen::VectorXd> delay_;
};

class RecordComponent {
 public:
  // out_dir empty: digest and summary only, no files.
  RecordComponent(const RunSetup& s, const std::string& out_dir, bool record_dofs);
  // Step k's plant output; `a` is the actuator step k-1 that led to it (null for k = 0).
  void add(long long k, const PlantOutput& o, const ActuatorStep* a);
  // Writes summary.json (when there is an out_dir) and returns it.
  nlohmann::json finish(const nlohmann::json& failure, double wall_s, const nlohmann::json& extra);
  long long steps_recorded() const { return rows_; }

 private:
  const RunSetup& s_;
  std::string dir_;
  bool dofs_;
  std::unique_ptr<CsvWriter> csv_;
  Sha256 sha_;
  double effort_ = 0, effort_total_ = 0, peak_ = 0, final_ = 0, final_elastic_ = 0;
  double energy_integral_ = 0;  // int E dt, ft lbf s
  Eigen::Vector3d rot_peak_ = Eigen::Vector3d::Zero();
  Eigen::VectorXd last_cmd_, last_force_;
  std::vector<double> row_;
  long long rows_ = 0;
};

}  // namespace scole
