// Actuator dynamics of the SCOLE co-simulation: first-order lag (Eq. 27), saturation, failures.
//
// Inputs and outputs (one call of ActuatorBank::step per lock-step k, t_k = k * dt_s):
//   in   k          step index, integer, >= 0
//   in   Fc         command per actuator, lbf (dir 0..2) or ft-lbf (dir 3..5), held constant
//                   over [t_k, t_k + dt_s]; entry i belongs to specs()[i]
//   in   dt_s       sample period, s, > 0
//   out  ForceProfile  the exact force over [t_k, t_k + dt_s] (lbf or ft-lbf per actuator):
//                   F(tau) = e^{a tau} F_start + b Fc_applied (e^{a tau} - 1) / a,  tau = t - t_k
//                   plus its exact integral; the plant integrates this profile exactly.
//   state           F (lbf or ft-lbf), the actuator outputs; after step() it is F(t_k + dt_s).
//
// Each actuator acts at one finite-element node `node` in one DOF `dir`
// (0..5 = x, y, z, rx, ry, rz of the x0y0z0 frame). Nothing here knows about DDS.
//
// Conventions decided here (read before wiring):
//   * Eq. (27) per actuator: F_dot = a F + b F_c with a < 0 (stable lag) and b != 0; the
//     steady state for a constant command is F = -(b/a) F_c (a = -10, b = 1 gives F = F_c/10;
//     choose b = -a for unit DC gain).
//   * Saturation clips the command F_c to [-saturation, +saturation] before Eq. (27).
//   * `ideal` actuators have no dynamics: F = saturate(F_c) over the whole interval, jumping
//     at t_k (a_per_s and b are then ignored).
//   * Failure Dead: from step fail_step on, the output is 0 (the force drops to 0 at
//     t_{fail_step}). Failure Stuck: from step fail_step on, the output stays at the value F
//     had when the bank entered the first step k >= fail_step (a stuck actuator's state no
//     longer changes, so a bank restarted later from a recorded state keeps the same value).
//     fail_step = -1: never.
//   * An interval on which the force is constant (ideal, dead, stuck) is described by
//     a_per_s = 0 and b = 0 in the ForceProfile, so F(tau) = F_start; the formulas below are
//     exact for a = 0 as well (limit a -> 0).
//   * F_start is the right limit F(t_k+): it differs from the state F(t_k-) only for ideal and
//     dead actuators, whose output jumps at t_k.
#pragma once

#include <Eigen/Dense>
#include <limits>
#include <string>
#include <vector>

namespace scole {

struct ActuatorSpec {
  enum class Failure { None, Dead, Stuck };

  std::string name;
  int node = 0;            // finite-element node index, >= 0
  int dir = 0;             // 0..5 = x, y, z, rx, ry, rz
  double a_per_s = -10.0;  // Eq. (27) a, 1/s, < 0 (Sec. VII uses a = -10)
  double b = 1.0;          // Eq. (27) b, 1/s, != 0 (Sec. VII uses b = 1)
  double saturation = std::numeric_limits<double>::infinity();  // |F_c| limit, lbf or ft-lbf, > 0
  Failure failure = Failure::None;
  long long fail_step = -1;  // step at which the failure starts, -1 = never
  bool ideal = false;        // true: no dynamics, F = saturate(F_c) instantly
};

// Exact force history of N actuators over one interval [t_k, t_k + dt_s] with the command
// held: F_i(tau) = e^{a_i tau} F_start_i + b_i Fc_applied_i (e^{a_i tau} - 1) / a_i  (Eq. 27).
// A plain struct so that it can be rebuilt from a transport sample on the plant's side.
struct ForceProfile {
  Eigen::VectorXd F_start;     // F(t_k+), lbf or ft-lbf
  Eigen::VectorXd Fc_applied;  // command entering Eq. (27) after saturation/failure, lbf or ft-lbf
  Eigen::VectorXd a_per_s;     // Eq. (27) a per actuator, 1/s (0 for a constant force)
  Eigen::VectorXd b;           // Eq. (27) b per actuator, 1/s (0 for a constant force)
  double dt_s = 0.0;           // interval length, s

  // F(t_k + tau), lbf or ft-lbf. tau (s) is meant to lie in [0, dt_s]; any finite tau gives the
  // exact solution of Eq. (27) with the command held. Throws on a non-finite tau or on
  // inconsistent vector lengths.
  Eigen::VectorXd force_at(double tau_s) const;
  // Integral of F from t_k to t_k + tau, lbf s or ft-lbf s (exact).
  Eigen::VectorXd integral(double tau_s) const;
  // Integral of F over the whole interval, lbf s or ft-lbf s (exact).
  Eigen::VectorXd integral() const { return integral(dt_s); }
  // F(t_k + dt_s).
  Eigen::VectorXd force_end() const { return force_at(dt_s); }
  // Throws std::invalid_argument if lengths differ, dt_s <= 0, a > 0 or anything is NaN.
  void validate() const;
};

// What the actuators did over [t_k, t_k+1]: what the plant applies and the record shows.
struct ActuatorStep {
  long long step = 0;
  ForceProfile profile;       // actuators, then the disturbance column: what the plant applies
  Eigen::VectorXd command;    // maneuver + applied feedback, output units (lbf, ft-lbf)
  Eigen::VectorXd feedback;   // the feedback applied at this step (after the command delay)
  Eigen::VectorXd force_end;  // actuator outputs at t_{k+1}
};

class ActuatorBank {
 public:
  // Validates every spec; throws std::invalid_argument naming the actuator and field.
  // Initial state F = 0.
  explicit ActuatorBank(std::vector<ActuatorSpec> specs);
  // Initial state F = F0 (length N, finite).
  ActuatorBank(std::vector<ActuatorSpec> specs, const Eigen::VectorXd& F0);

  int size() const { return static_cast<int>(specs_.size()); }
  const std::vector<ActuatorSpec>& specs() const { return specs_; }
  // Current outputs F (lbf or ft-lbf): after step(k, ...), F(t_k + dt).
  const Eigen::VectorXd& force() const { return F_; }
  // Overwrite the state (length N, finite), e.g. to restart from a recorded step.
  void set_force(const Eigen::VectorXd& F);

  // Clip each command to [-saturation_i, +saturation_i]. Throws on length or NaN.
  Eigen::VectorXd saturate(const Eigen::VectorXd& Fc) const;

  // Advance over [t_k, t_k + dt_s] with command Fc held (saturated, failures applied) and
  // return the exact profile of that interval. Throws on k < 0, dt_s <= 0 or non-finite,
  // wrong length or NaN in Fc.
  ForceProfile step(long long k, const Eigen::VectorXd& Fc, double dt_s);

 private:
  std::vector<ActuatorSpec> specs_;
  Eigen::VectorXd F_;  // F(t_k-) before step k, F(t_k + dt) after it
};

}  // namespace scole
