// The vibration controllers of Sec. VI as `Controller`s, built from the design model alone.
//
//   natural          natural control (IMSC) with actuator dynamics, Eq. 32-44 (or the classical
//                    law without them); modal estimation: modal filter (Eq. 51, distributed
//                    sensors) or pseudo-inverse of the sensor rows (Eq. 54, discrete sensors);
//                    modal actuation: projection (Eq. 50 at the actuator DOFs) or inversion
//   pole_allocation  the same structure with the gains of Eq. 48
//   udc              uniform damping control, centralized (Eq. 60 with the mass block at the
//                    actuator DOFs; every DOF with distributed actuators and sensors)
//   udc_decentralized  Eq. 64, one collocated node and direction at a time
//
// Parameters ([controller] in a scenario): R, q, q_rigid, modes_controlled,
// actuator_dynamics (0/1), estimation ("modal_filter" | "pseudo_inverse"), actuation
// ("projection" | "inversion"), alpha_per_s, beta_rigid_per_s, gamma_per_s; UDC: alpha_per_s,
// or R through Eq. 63; channel (per-node UDC: the one actuator it drives).
#pragma once

#include <array>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "controllers/controller.hpp"

namespace scole {

struct ControllerParams {
  std::string type = "none";
  std::map<std::string, double> numbers;
  std::map<std::string, std::string> words;
  std::string key = "controller";  // the scenario table it came from, for messages
};

// The parameters a law type takes, with their kind and range: what a scenario is checked
// against before any law is built.
enum class LawParamKind { Real, Integer, Flag, Word };
struct LawParam {
  std::string key;
  LawParamKind kind = LawParamKind::Real;
  double lo = 0, hi = 0;  // Real, Integer: the range
  bool lo_open = false, hi_open = false;
  std::vector<std::string> words;  // Word: the values allowed
  bool admits(double v) const {
    return (lo_open ? v > lo : v >= lo) && (hi_open ? v < hi : v <= hi);
  }
  std::string range() const;  // "(0, 1e+12]"
};
// The law types the project builds ("none" included, with no parameter), in order.
const std::vector<std::string>& law_types();
// The parameters of `type`, or null for a type the project does not build.
const std::vector<LawParam>* law_params(const std::string& type);

// Throws std::invalid_argument naming the parameter when it is missing, out of range, or when
// the sensor and actuator sets cannot serve the law.
std::unique_ptr<Controller> make_law(const DesignModel& d, const ControllerParams& p);

// The decay rate alpha (< 0) of uniform damping control: the parameter alpha_per_s, or
// Eq. 63 inverted from R: alpha = -|b| / (|a| sqrt(2 R)).
double udc_alpha(const DesignModel& d, const ControllerParams& p);

// For each actuator, its collocated sensor channels {displacement, velocity, acceleration}
// (the channels at the actuator's DOF); throws std::invalid_argument naming an actuator that
// lacks one.
std::vector<std::array<int, 3>> collocated_channels(const DesignModel& d);

// The design model seen by a controller that reads only `sensors` and drives only `actuators`
// (indices into d's channels, kept in the order given).
DesignModel sub_design(const DesignModel& d, const std::vector<int>& sensors,
                       const std::vector<int>& actuators);

}  // namespace scole
