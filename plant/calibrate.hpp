// Model updating: fit the SCOLE parameters that the paper does not give to the ten Table 1
// frequencies by least squares (Levenberg-Marquardt), subject to
//   - tube walls thinner than a quarter of the diameter,
//   - positive joint masses and plate sides,
//   - a roll inertia about the centre of mass low enough that the 180 deg rest-to-rest bang-bang
//     roll at M_max = 60 ft-lb takes under 4 s: T = 2 sqrt(theta I_xx / M_max) (Sec. VII).
// The constraints are built into the parameterization (walls, positivity) and a penalty
// residual (roll time).
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "plant/scole_model.hpp"

namespace scole {

struct CalibrationOptions {
  int max_iterations = 200;
  double roll_angle_rad = 3.14159265358979323846;  // 180 deg
  double roll_M_max_ftlb = 60.0;
  double roll_time_bound_s = 4.0;
  double roll_time_margin_s = 0.05;  // the fit aims below bound - margin
  double tolerance = 1e-12;          // stop when the cost decreases less than this (relative)
  std::function<void(int, double, double)> progress;  // (iteration, cost, max |rel err|)
};

struct CalibrationResult {
  ModelFile model;               // parameters fitted, provenance filled in
  std::vector<double> model_hz;  // first elastic frequencies of the fitted model
  double max_abs_rel_err = 0;
  double roll_time_s = 0;
  int iterations = 0;
  bool converged = false;
  // Mesh check: the fitted parameters at twice the elements (mast and every antenna tube).
  std::vector<double> refined_hz;
  double mesh_change = 0;              // max |f_refined / f - 1|
  double refined_max_abs_rel_err = 0;  // max |f_refined / target - 1|
};

// The names of the fitted parameters, as model-file keys.
const std::vector<std::string>& calibration_keys();

// Roll time of a model: 2 sqrt(theta I_xx,cm / M_max).
double roll_time_s(const ScoleParams& p, double theta_rad, double M_max_ftlb);

// The first elastic frequencies (as many as targets) of the model built from p, Hz.
std::vector<double> elastic_frequencies_hz(const ScoleParams& p, int count);

CalibrationResult calibrate(const ModelFile& start, const CalibrationOptions& opt = {});

}  // namespace scole
