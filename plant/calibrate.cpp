#include "plant/calibrate.hpp"

#include <Eigen/Dense>
#include <cmath>
#include <stdexcept>

#include "plant/fem.hpp"
#include "plant/modes.hpp"

namespace scole {

namespace {

constexpr int kNumParams = 9;
using Vec = Eigen::VectorXd;

double sigmoid(double x) { return 1.0 / (1.0 + std::exp(-x)); }
double logit(double y) { return std::log(y / (1.0 - y)); }

// Unconstrained vector s <-> parameters. Walls: t = (D/4) sigmoid(s), so 0 < t < D/4.
Vec to_unconstrained(const ScoleParams& p) {
  Vec s(kNumParams);
  auto wall = [](const TubeSection& sec, const std::string& key) {
    const double y = sec.wall_ft / (sec.outer_diameter_ft / 4);
    if (!(y > 0 && y < 1))
      throw std::invalid_argument("calibration start: '" + key +
                                  "' must be thinner than a quarter of the diameter");
    return logit(y);
  };
  auto positive = [](double v, const std::string& key) {
    if (!(v > 0)) throw std::invalid_argument("calibration start: '" + key + "' must be positive");
    return std::log(v);
  };
  s(0) = std::log(p.mast_section.outer_diameter_ft);
  s(1) = wall(p.mast_section, "mast.wall_ft");
  s(2) = std::log(p.antenna_section.outer_diameter_ft);
  s(3) = wall(p.antenna_section, "antenna.wall_ft");
  s(4) = positive(p.joint_mass_mast_tip_slug, "joints.mast_tip_mass_slug");
  s(5) = positive(p.joint_mass_hub_slug, "joints.hub_mass_slug");
  s(6) = std::log(p.plate_length_x_ft);
  s(7) = std::log(p.plate_width_y_ft);
  s(8) = p.orientation_deg / 30.0;  // scaled so that a unit step is a sizeable change
  return s;
}

ScoleParams from_unconstrained(ScoleParams p, const Vec& s) {
  p.mast_section.outer_diameter_ft = std::exp(s(0));
  p.mast_section.wall_ft = p.mast_section.outer_diameter_ft / 4 * sigmoid(s(1));
  p.antenna_section.outer_diameter_ft = std::exp(s(2));
  p.antenna_section.wall_ft = p.antenna_section.outer_diameter_ft / 4 * sigmoid(s(3));
  p.joint_mass_mast_tip_slug = std::exp(s(4));
  p.joint_mass_hub_slug = std::exp(s(5));
  p.plate_length_x_ft = std::exp(s(6));
  p.plate_width_y_ft = std::exp(s(7));
  p.orientation_deg = 30.0 * s(8);
  return p;
}

}  // namespace

const std::vector<std::string>& calibration_keys() {
  static const std::vector<std::string> k = {
      "mast.outer_diameter_ft",    "mast.wall_ft",
      "antenna.outer_diameter_ft", "antenna.wall_ft",
      "joints.mast_tip_mass_slug", "joints.hub_mass_slug",
      "shuttle.plate_length_x_ft", "shuttle.plate_width_y_ft",
      "antenna.orientation_deg"};
  return k;
}

double roll_time_s(const ScoleParams& p, double theta_rad, double M_max_ftlb) {
  const FEModel fe = assemble(build_structure(p));
  const MassProperties mp = mass_properties(fe);
  return 2.0 * std::sqrt(theta_rad * mp.inertia_cm_slugft2(0, 0) / M_max_ftlb);
}

namespace {
// The fit's eigen-analysis: sparse at every mesh (10 ms at 666 DOF against 0.4 s dense; the
// two agree to 1e-9).
ModalAnalysis fit_modes(const ScoleParams& p, int count) {
  ModalOptions o;
  o.solver = EigenSolver::Sparse;
  return modal_analysis(assemble_sparse(build_structure(p)), 6 + count, o);
}
}  // namespace

std::vector<double> elastic_frequencies_hz(const ScoleParams& p, int count) {
  const ModalAnalysis ma = fit_modes(p, count);
  std::vector<double> out(count);
  for (int i = 0; i < count; ++i) out[i] = ma.freq_hz(6 + i);
  return out;
}

namespace {

// Residuals: relative frequency errors, then the roll-time penalty (zero when satisfied).
struct FitResidual {
  const ScoleParams& p0;
  const std::vector<double>& target;
  const CalibrationOptions& opt;
  int nt;
  double t_aim;
  void operator()(const Vec& s, Vec& r, double* t_roll) const {
    const ScoleParams p = from_unconstrained(p0, s);
    const ModalAnalysis ma = fit_modes(p, nt);
    r.resize(nt + 1);
    for (int i = 0; i < nt; ++i) r(i) = (ma.freq_hz(6 + i) - target[i]) / target[i];
    const double T = 2.0 * std::sqrt(opt.roll_angle_rad * ma.mass.inertia_cm_slugft2(0, 0) /
                                     opt.roll_M_max_ftlb);
    r(nt) = T > t_aim ? (T - t_aim) : 0.0;
    if (t_roll) *t_roll = T;
  }
};

// The point of the fit: parameters s, their residuals r and roll time T, the cost |r|^2 and
// the Levenberg-Marquardt damping mu.
struct FitPoint {
  Vec s, r;
  double T = 0;
  double cost = 0;
  double mu = 1e-3;
};

// Forward-difference Jacobian of the residuals at x.
Eigen::MatrixXd forward_jacobian(const FitResidual& residual, const FitPoint& x) {
  Eigen::MatrixXd J(x.r.size(), kNumParams);
  for (int j = 0; j < kNumParams; ++j) {
    Vec sp = x.s;
    const double h = 1e-6 * std::max(1.0, std::abs(x.s(j)));
    sp(j) += h;
    Vec rp;
    residual(sp, rp, nullptr);
    J.col(j) = (rp - x.r) / h;
  }
  return J;
}

// One iteration: damped steps, the damping raised until the cost drops (at most 12 tries).
// Returns whether it dropped; `converged` is set when the drop is below the tolerance.
bool levenberg_marquardt_step(const FitResidual& residual, double tolerance, FitPoint& x,
                              bool& converged) {
  const Eigen::MatrixXd J = forward_jacobian(residual, x);
  const Eigen::MatrixXd JtJ = J.transpose() * J;
  const Vec g = J.transpose() * x.r;
  for (int tries = 0; tries < 12; ++tries) {
    Eigen::MatrixXd A = JtJ;
    for (int j = 0; j < kNumParams; ++j) A(j, j) += x.mu * std::max(JtJ(j, j), 1e-12);
    const Vec delta = A.ldlt().solve(-g);
    const Vec s_new = x.s + delta;
    Vec r_new;
    double T_new = 0;
    bool ok = true;
    try {
      residual(s_new, r_new, &T_new);
    } catch (const std::exception&) {
      ok = false;  // a step into an invalid model: shorten it
    }
    if (ok && r_new.allFinite() && r_new.squaredNorm() < x.cost) {
      const double rel_drop = (x.cost - r_new.squaredNorm()) / std::max(x.cost, 1e-300);
      x.s = s_new;
      x.r = r_new;
      x.T = T_new;
      x.cost = x.r.squaredNorm();
      x.mu = std::max(x.mu / 3, 1e-12);
      if (rel_drop < tolerance) converged = true;
      return true;
    }
    x.mu *= 4;
  }
  return false;
}

// Mesh convergence: the same parameters with twice the elements on the mast and on every
// antenna tube (within the model file's limits).
void check_mesh(const std::vector<double>& target, int nt, CalibrationResult& res) {
  ScoleParams fine = res.model.params;
  fine.mast_elements = std::min(200, 2 * fine.mast_elements);
  fine.antenna_elements_per_tube = std::min(50, 2 * fine.antenna_elements_per_tube);
  const std::vector<double> f2 = elastic_frequencies_hz(fine, nt);
  res.refined_hz = f2;
  for (int i = 0; i < nt; ++i) {
    res.mesh_change = std::max(res.mesh_change, std::abs(f2[i] / res.model_hz[i] - 1));
    res.refined_max_abs_rel_err =
        std::max(res.refined_max_abs_rel_err, std::abs(f2[i] / target[i] - 1));
  }
}

// The provenance the fitted model file records.
Calibration provenance(const CalibrationResult& res, const FitPoint& x, int nt, int it,
                       const CalibrationOptions& opt) {
  Calibration c;
  c.method = "Levenberg-Marquardt least squares on relative frequency errors (first " +
             std::to_string(nt) + " elastic modes, sorted) with a roll-time penalty";
  c.fitted = calibration_keys();
  c.residual_rel.assign(x.r.data(), x.r.data() + nt);
  c.max_abs_rel_err = res.max_abs_rel_err;
  c.mesh_change_rel = res.mesh_change;
  c.refined_max_abs_rel_err = res.refined_max_abs_rel_err;
  c.roll_180deg_time_s = x.T;
  c.roll_time_bound_s = opt.roll_time_bound_s;
  c.iterations = it;
  return c;
}

}  // namespace

CalibrationResult calibrate(const ModelFile& start, const CalibrationOptions& opt) {
  const ScoleParams& p0 = start.params;
  validate(p0);
  const std::vector<double> target =
      p0.target_elastic_hz.empty() ? table1_hz() : p0.target_elastic_hz;
  const int nt = static_cast<int>(target.size());
  if (nt < 1) throw std::invalid_argument("targets.elastic_hz: no target frequency");
  const double t_aim = opt.roll_time_bound_s - opt.roll_time_margin_s;
  const FitResidual residual{p0, target, opt, nt, t_aim};

  FitPoint x;
  x.s = to_unconstrained(p0);
  residual(x.s, x.r, &x.T);
  x.cost = x.r.squaredNorm();
  CalibrationResult res;
  int it = 0;
  for (; it < opt.max_iterations; ++it) {
    const bool improved = levenberg_marquardt_step(residual, opt.tolerance, x, res.converged);
    if (opt.progress) opt.progress(it, x.cost, x.r.head(nt).cwiseAbs().maxCoeff());
    if (!improved || res.converged || x.cost < 1e-20) {
      res.converged = true;
      break;
    }
  }

  res.model = start;
  res.model.params = from_unconstrained(p0, x.s);
  res.iterations = it;
  res.roll_time_s = x.T;
  res.model_hz = elastic_frequencies_hz(res.model.params, nt);
  res.max_abs_rel_err = x.r.head(nt).cwiseAbs().maxCoeff();
  check_mesh(target, nt, res);
  res.model.calibration = provenance(res, x, nt, it, opt);
  return res;
}

}  // namespace scole
