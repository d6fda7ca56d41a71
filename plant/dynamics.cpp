#include "plant/dynamics.hpp"

#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>
#include <sunnonlinsol/sunnonlinsol_fixedpoint.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <unsupported/Eigen/MatrixFunctions>

namespace scole {

ReferenceMotion ReferenceMotion::rest() {
  return {[](double) { return 0.0; }, [](double) { return 0.0; }, {}, [](double) { return 0.0; }};
}

// RAII owner of every SUNDIALS handle.
struct Plant::Cvode {
  SUNContext ctx = nullptr;
  N_Vector y = nullptr;
  void* mem = nullptr;
  SUNMatrix A = nullptr;
  SUNLinearSolver LS = nullptr;
  SUNNonlinearSolver NLS = nullptr;
  std::string last_error;
  ~Cvode() {
    if (mem) CVodeFree(&mem);
    if (LS) SUNLinSolFree(LS);
    if (A) SUNMatDestroy(A);
    if (NLS) SUNNonlinSolFree(NLS);
    if (y) N_VDestroy(y);
    if (ctx) SUNContext_Free(&ctx);
  }
};

namespace {

int rhs_cb(realtype t, N_Vector y, N_Vector ydot, void* data) {
  try {
    return static_cast<const Plant*>(data)->rhs(t, N_VGetArrayPointer(y), N_VGetArrayPointer(ydot));
  } catch (...) {
    return -1;  // nothing throws across the C callback
  }
}

int jac_cb(realtype t, N_Vector, N_Vector, SUNMatrix J, void* data, N_Vector, N_Vector, N_Vector) {
  try {
    const sunindextype n = SM_ROWS_D(J);
    Eigen::Map<Eigen::MatrixXd> Jm(SM_DATA_D(J), n, n);
    static_cast<const Plant*>(data)->jacobian(t, Jm);
    return 0;
  } catch (...) {
    return -1;
  }
}

void err_cb(int code, const char* module, const char* function, char* msg, void* data) {
  auto* s = static_cast<std::string*>(data);
  *s = std::string(module ? module : "CVODE") + " " + (function ? function : "") + " (" +
       std::to_string(code) + "): " + (msg ? msg : "");
}

void check(int flag, const char* what, const std::string& detail = "") {
  if (flag < 0)
    throw std::runtime_error(std::string("CVODE ") + what + " failed (" + std::to_string(flag) +
                             ")" + (detail.empty() ? "" : ": " + detail));
}

}  // namespace

Plant::Plant(const FEModel& fe, const ModalAnalysis& ma, const RotatingTerms& rt,
             const PlantOptions& opt, Eigen::MatrixXd B, const Eigen::VectorXd& Va,
             const Eigen::VectorXd& Vc, ReferenceMotion ref)
    : opt_(opt), ref_(std::move(ref)) {
  n_dof_ = fe.dof();
  if (opt.modes < 6 || opt.modes > ma.X.cols())
    throw std::invalid_argument("plant.modes = " + std::to_string(opt.modes) +
                                ": expected 6 (the rigid-body modes) to " +
                                std::to_string(ma.X.cols()));
  if (!(opt.rtol > 0) || !(opt.atol > 0))
    throw std::invalid_argument("plant tolerances must be positive");
  if (B.rows() != n_dof_ || Va.size() != n_dof_ || Vc.size() != n_dof_)
    throw std::invalid_argument("plant input sizes do not match the model's DOF");
  // Eq. (19)'s right side: the applied load less the inertial load of the rigid rotation.
  const Eigen::VectorXd Wa = Va - rt.Fa, Wc = Vc - rt.Fcen;
  n_modes_ = opt.order == PlantOrder::Full ? std::min<int>(opt.modes, ma.X.cols()) : opt.modes;
  Xk_ = ma.X.leftCols(n_modes_);
  lam_k_ = ma.lambda.head(n_modes_);
  for (int r = 0; r < 6; ++r) lam_k_(r) = 0.0;  // rigid-body modes: exactly zero frequency
  Xr_ = ma.X.leftCols(6);
  M_full_ = fe.M;  // u = X^T M x (set_state); the stiffness is K_ where the output needs it
  modal_full_ =
      opt.order == PlantOrder::Full && opt.full_integrator == FullOrderIntegrator::Exponential;
  if (modal_full_) {
    if (!(opt.exponential_max_step_s > 0) || !std::isfinite(opt.exponential_max_step_s))
      throw std::invalid_argument("plant: the exponential integrator's step must be positive");
    // The complete modal basis: every mode of the mesh (the dense solver's, if `ma` holds
    // fewer), the rigid-body modes at exactly zero frequency.
    ModalOptions mo;
    mo.solver = EigenSolver::Dense;
    const ModalAnalysis all = ma.X.cols() == n_dof_ ? ModalAnalysis{} : modal_analysis(fe, -1, mo);
    const ModalAnalysis& m = ma.X.cols() == n_dof_ ? ma : all;
    Xall_ = m.X;
    lam_diag_ = m.lambda;
    for (int r = 0; r < 6; ++r) lam_diag_(r) = 0.0;
    nq_ = n_dof_;
    project_on_modes(Xall_, rt, B, Wa, Wc);
  } else if (opt.order == PlantOrder::QuasiModal) {
    // Eq. (23)-(24): X^T M X = I, X^T K X = Lambda, G_bar = X^T G X, K_bar = X^T K_t X.
    nq_ = n_modes_;
    lam_diag_ = lam_k_;
    project_on_modes(Xk_, rt, B, Wa, Wc);
  } else {
    nq_ = n_dof_;
    Minv_ = fe.M.llt().solve(Eigen::MatrixXd::Identity(n_dof_, n_dof_));
    K_ = fe.K;
    G1_ = rt.G1;
    Kc1_ = rt.Kc1;
    Kns1_ = rt.Kns1;
    B_ = B;
    Fa_ = Wa;
    Fcen_ = Wc;
  }
  if (opt.orbit_rate2_per_s2 < 0 || !std::isfinite(opt.orbit_rate2_per_s2))
    throw std::invalid_argument("plant: the orbital rate squared must be >= 0");
  if (opt.orbit_rate2_per_s2 > 0) set_gravity_gradient(fe, rt);
  y_ = Eigen::VectorXd::Zero(2 * nq_);
  profile_.F_start = profile_.Fc_applied = profile_.a_per_s = profile_.b =
      Eigen::VectorXd::Zero(B.cols());
  profile_.dt_s = 0;
  if (modal_full_) return;  // no CVODE
  start_cvode();
}

void Plant::project_on_modes(const Eigen::MatrixXd& X, const RotatingTerms& rt,
                             const Eigen::MatrixXd& B, const Eigen::VectorXd& Wa,
                             const Eigen::VectorXd& Wc) {
  identity_mass_ = true;
  Minv_ = Eigen::MatrixXd::Identity(nq_, nq_);
  K_ = lam_diag_.asDiagonal();
  G1_ = X.transpose() * rt.G1 * X;
  Kc1_ = X.transpose() * rt.Kc1 * X;
  Kns1_ = X.transpose() * rt.Kns1 * X;
  B_ = X.transpose() * B;    // Eq. (26)
  Fa_ = X.transpose() * Wa;  // Eq. (24f)
  Fcen_ = X.transpose() * Wc;
}

void Plant::set_gravity_gradient(const FEModel& fe, const RotatingTerms& rt) {
  gg_ = true;
  gg_axis_ = rt.axis;
  if (!(opt_.local_vertical.norm() > 0))
    throw std::invalid_argument("plant: the local vertical must not be zero");
  if (!ref_.theta) throw std::invalid_argument("plant: the gravity gradient needs theta(t)");
  const GravityGradientBasis g = gravity_gradient_basis(fe, rt.centre_ft);
  const bool modal = opt_.order == PlantOrder::QuasiModal || modal_full_;
  const Eigen::MatrixXd& X = modal_full_ ? Xall_ : Xk_;
  for (int j = 0; j < 6; ++j) {
    GGK_[j] = modal ? Eigen::MatrixXd(X.transpose() * g.K[j] * X) : g.K[j];
    GGF_[j] = modal ? Eigen::VectorXd(X.transpose() * g.F[j]) : g.F[j];
  }
  GGKI_ = modal ? Eigen::MatrixXd(X.transpose() * g.K_I * X) : g.K_I;
  GGFI_ = modal ? Eigen::VectorXd(X.transpose() * g.F_I) : g.F_I;
}

void Plant::start_cvode() {
  cv_ = std::make_unique<Cvode>();
  check(SUNContext_Create(nullptr, &cv_->ctx), "SUNContext_Create");
  cv_->y = N_VNew_Serial(2 * nq_, cv_->ctx);
  const bool stiff = opt_.order == PlantOrder::Full || opt_.stiff;
  cv_->mem = CVodeCreate(stiff ? CV_BDF : CV_ADAMS, cv_->ctx);
  if (!cv_->y || !cv_->mem) throw std::runtime_error("CVODE allocation failed");
  check(CVodeSetErrHandlerFn(cv_->mem, err_cb, &cv_->last_error), "SetErrHandlerFn");
  std::copy(y_.data(), y_.data() + y_.size(), N_VGetArrayPointer(cv_->y));
  check(CVodeInit(cv_->mem, rhs_cb, 0.0, cv_->y), "CVodeInit");
  check(CVodeSStolerances(cv_->mem, opt_.rtol, opt_.atol), "SStolerances");
  check(CVodeSetUserData(cv_->mem, this), "SetUserData");
  check(CVodeSetMaxNumSteps(cv_->mem, opt_.max_internal_steps), "SetMaxNumSteps");
  if (stiff) {
    // Full order: frequencies up to ~1e4 Hz make the system stiff; BDF, Newton, dense
    // analytic Jacobian.
    cv_->A = SUNDenseMatrix(2 * nq_, 2 * nq_, cv_->ctx);
    cv_->LS = SUNLinSol_Dense(cv_->y, cv_->A, cv_->ctx);
    check(CVodeSetLinearSolver(cv_->mem, cv_->LS, cv_->A), "SetLinearSolver");
    check(CVodeSetJacFn(cv_->mem, jac_cb), "SetJacFn");
  } else {
    cv_->NLS = SUNNonlinSol_FixedPoint(cv_->y, 0, cv_->ctx);
    check(CVodeSetNonlinearSolver(cv_->mem, cv_->NLS), "SetNonlinearSolver");
  }
}

Plant::~Plant() = default;

void Plant::set_state(const Eigen::VectorXd& x, const Eigen::VectorXd& x_dot) {
  if (x.size() != n_dof_ || x_dot.size() != n_dof_)
    throw std::invalid_argument("plant state: expected " + std::to_string(n_dof_) + " DOF");
  started_ = false;
  if (opt_.order == PlantOrder::QuasiModal || modal_full_) {
    const Eigen::MatrixXd& X = modal_full_ ? Xall_ : Xk_;
    y_.head(nq_) = X.transpose() * (M_full_ * x);  // Eq. (51): u = X^T M x
    y_.tail(nq_) = X.transpose() * (M_full_ * x_dot);
  } else {
    y_.head(nq_) = x;
    y_.tail(nq_) = x_dot;
  }
}

void Plant::actuator_force(double tau, Eigen::VectorXd& F) const {
  // Eq. (27) with the command held: F = e^{a tau} F0 + b Fc (e^{a tau} - 1) / a (a = 0: F0).
  const ForceProfile& p = profile_;
  const int n = static_cast<int>(p.F_start.size());
  F.resize(n);
  for (int i = 0; i < n; ++i) {
    const double a = p.a_per_s(i);
    if (a == 0.0) {
      F(i) = p.F_start(i) + p.b(i) * p.Fc_applied(i) * tau;
    } else {
      const double em1 = std::expm1(a * tau);
      F(i) = p.F_start(i) + em1 * p.F_start(i) + p.b(i) * p.Fc_applied(i) * em1 / a;
    }
  }
}

void Plant::accel(double t, const Eigen::Ref<const Eigen::VectorXd>& q,
                  const Eigen::Ref<const Eigen::VectorXd>& qd, const Eigen::VectorXd& f_act,
                  Eigen::Ref<Eigen::VectorXd> qdd) const {
  const double w = ref_.theta_dot(t), wd = ref_.theta_ddot(t);
  // Eq. (19) / (23): M q'' = F* - G q' - (K_S + K_NS) q.
  Eigen::VectorXd& f = scratch_f_;
  f.noalias() = B_ * f_act;
  f.noalias() += wd * Fa_;
  f.noalias() += (w * w) * Fcen_;
  if (w != 0.0) {
    f.noalias() -= w * (G1_ * qd);
    f.noalias() -= (w * w) * (Kc1_ * q);
  }
  if (wd != 0.0) f.noalias() -= wd * (Kns1_ * q);
  if (gg_) {
    // Tidal load and stiffness: w_o^2 [(3 sum P_j F_j - F_I) + (3 sum P_j K_j - K_I) q].
    Eigen::Matrix<double, 6, 1> P;
    gravity_terms(t, P);
    const double w2 = opt_.orbit_rate2_per_s2;
    for (int j = 0; j < 6; ++j) {
      f.noalias() += (3 * w2 * P(j)) * GGF_[j];
      f.noalias() += (3 * w2 * P(j)) * (GGK_[j] * q);
    }
    f.noalias() -= w2 * GGFI_;
    f.noalias() -= w2 * (GGKI_ * q);
  }
  if (identity_mass_)
    f.noalias() -= lam_diag_.cwiseProduct(q);
  else
    f.noalias() -= K_ * q;
  if (identity_mass_)
    qdd = f;
  else
    qdd.noalias() = Minv_ * f;
}

int Plant::rhs(double t, const double* y, double* ydot) const {
  Eigen::Map<const Eigen::VectorXd> q(y, nq_), qd(y + nq_, nq_);
  Eigen::Map<Eigen::VectorXd> dq(ydot, nq_), dqd(ydot + nq_, nq_);
  actuator_force(t - t_interval_, scratch_act_);
  dq = qd;
  accel(t, q, qd, scratch_act_, dqd);
  return dqd.allFinite() ? 0 : 1;  // recoverable: CVODE retries with a smaller step
}

void Plant::gravity_terms(double t, Eigen::Matrix<double, 6, 1>& P) const {
  // The vertical fixed in inertial space seen from the frame turned by theta about n.
  const Eigen::Matrix3d R = Eigen::AngleAxisd(ref_.theta(t), gg_axis_).toRotationMatrix();
  P = dyad_entries(R.transpose() * opt_.local_vertical.normalized());
}

void Plant::jacobian(double t, Eigen::Ref<Eigen::MatrixXd> J) const {
  const double w = ref_.theta_dot(t), wd = ref_.theta_ddot(t);
  J.setZero();
  J.topRightCorner(nq_, nq_).setIdentity();
  Eigen::MatrixXd Keff = K_ + (w * w) * Kc1_ + wd * Kns1_;
  if (gg_) {
    Eigen::Matrix<double, 6, 1> P;
    gravity_terms(t, P);
    const double w2 = opt_.orbit_rate2_per_s2;
    Keff += w2 * GGKI_;
    for (int j = 0; j < 6; ++j) Keff -= (3 * w2 * P(j)) * GGK_[j];
  }
  J.bottomLeftCorner(nq_, nq_).noalias() = -(Minv_ * Keff);
  J.bottomRightCorner(nq_, nq_).noalias() = -w * (Minv_ * G1_);
}

void Plant::advance(const ForceProfile& profile) {
  profile.validate();
  if (profile.F_start.size() != B_.cols())
    throw std::invalid_argument("actuator profile has " + std::to_string(profile.F_start.size()) +
                                " actuators, the plant " + std::to_string(B_.cols()));
  // The integrator carries on across a sample instant when the input is continuous there (the
  // force of Eq. 27 is; only its derivative jumps); it restarts when the input jumps (ideal or
  // failed actuators, a disturbance switched on or off) and at the reference motion's
  // breakpoints, where theta_ddot jumps.
  if (modal_full_) {
    advance_exponential(profile);
    return;
  }
  if (opt_.exact_when_constant && !gg_ && constant_over(t_, t_ + profile.dt_s)) {
    advance_exact(profile);
    return;
  }
  bool restart = !started_;
  if (!restart) {
    const Eigen::VectorXd before = profile_.force_at(t_ - t_interval_);
    const double scale = 1.0 + before.cwiseAbs().maxCoeff();
    restart = (profile.F_start - before).cwiseAbs().maxCoeff() > 1e-12 * scale;
  }
  profile_ = profile;
  t_interval_ = t_;
  const double t_end = t_ + profile.dt_s;
  std::vector<double> cuts;
  for (double b : ref_.breakpoints_s) {
    if (std::abs(b - t_) <= 1e-12) restart = true;
    if (b > t_ + 1e-12 && b < t_end - 1e-12) cuts.push_back(b);
  }
  std::sort(cuts.begin(), cuts.end());
  cuts.push_back(t_end);
  double* yv = N_VGetArrayPointer(cv_->y);
  double t0 = t_;
  for (size_t i = 0; i < cuts.size(); ++i) {
    const double t1 = cuts[i];
    if (restart || i > 0) {
      std::copy(y_.data(), y_.data() + y_.size(), yv);
      check(CVodeReInit(cv_->mem, t0, cv_->y), "ReInit", cv_->last_error);
      restart = false;
    }
    check(CVodeSetStopTime(cv_->mem, t1), "SetStopTime", cv_->last_error);
    long nfe0 = 0, nst0 = 0, nfe = 0, nst = 0;
    CVodeGetNumRhsEvals(cv_->mem, &nfe0);
    CVodeGetNumSteps(cv_->mem, &nst0);
    double tret = t0;
    const int flag = CVode(cv_->mem, t1, cv_->y, &tret, CV_NORMAL);
    CVodeGetNumRhsEvals(cv_->mem, &nfe);
    CVodeGetNumSteps(cv_->mem, &nst);
    total_rhs_ += nfe - nfe0;
    total_steps_ += nst - nst0;
    check(flag, "integration", cv_->last_error);
    std::copy(yv, yv + y_.size(), y_.data());
    t0 = t1;
  }
  started_ = true;
  t_ = t_end;
}

bool Plant::constant_over(double t0, double t1) const {
  for (double b : ref_.breakpoints_s)
    if (b > t0 + 1e-12 && b < t1 - 1e-12) return false;
  const double tm = 0.5 * (t0 + t1);
  return ref_.theta_dot(t0) == 0.0 && ref_.theta_ddot(tm) == 0.0 && ref_.theta_dot(t1) == 0.0;
}

// The first-order system y' = A y + Bc F(t) with A = [[0, I], [-M^-1 K, 0]], Bc = [0; M^-1 B].
// Van Loan: exp([[A, Bc], [0, a I]] dt) holds int_0^dt e^{A (dt - s)} Bc e^{a s} ds in its
// top-right block; with a = 0 the constant-input response; with the chain [[A, Bc, 0],
// [0, 0, I], [0, 0, 0]] the response to Bc s.
const Eigen::MatrixXd& Plant::exact_input(double a) const {
  for (const auto& g : G_exp_)
    if (g.first == a) return g.second;
  const int n2 = 2 * nq_, p = static_cast<int>(B_.cols());
  Eigen::MatrixXd Z = Eigen::MatrixXd::Zero(n2 + p, n2 + p);
  Z.topLeftCorner(nq_, nq_).setZero();
  Z.block(0, nq_, nq_, nq_).setIdentity();
  if (identity_mass_)
    Z.block(nq_, 0, nq_, nq_) = -Eigen::MatrixXd(K_);
  else
    Z.block(nq_, 0, nq_, nq_) = -(Minv_ * K_);
  Z.block(nq_, n2, nq_, p) = identity_mass_ ? B_ : Eigen::MatrixXd(Minv_ * B_);
  Z.bottomRightCorner(p, p) = a * Eigen::MatrixXd::Identity(p, p);
  const Eigen::MatrixXd E = (Z * exact_dt_).exp();
  G_exp_.emplace_back(a, E.topRightCorner(n2, p));
  return G_exp_.back().second;
}

void Plant::advance_exact(const ForceProfile& pr) {
  const int n2 = 2 * nq_, p = static_cast<int>(B_.cols());
  if (pr.dt_s != exact_dt_) {
    exact_dt_ = pr.dt_s;
    G_exp_.clear();
    Eigen::MatrixXd Z = Eigen::MatrixXd::Zero(n2 + 2 * p, n2 + 2 * p);
    Z.block(0, nq_, nq_, nq_).setIdentity();
    if (identity_mass_)
      Z.block(nq_, 0, nq_, nq_) = -Eigen::MatrixXd(K_);
    else
      Z.block(nq_, 0, nq_, nq_) = -(Minv_ * K_);
    Z.block(nq_, n2 + p, nq_, p) = identity_mass_ ? B_ : Eigen::MatrixXd(Minv_ * B_);
    Z.block(n2 + p, n2, p, p).setIdentity();
    const Eigen::MatrixXd E = (Z * exact_dt_).exp();
    Phi_ = E.topLeftCorner(n2, n2);
    G_const_ = E.block(0, n2 + p, n2, p);  // int e^{A (dt - s)} Bc ds
    G_lin_ = E.block(0, n2, n2, p);        // int e^{A (dt - s)} Bc s ds
  }
  // Eq. (27) held: F_i(s) = P_i e^{a_i s} + Q_i, with P = F0 + (b/a) Fc, Q = -(b/a) Fc;
  // a_i = 0: F_i = F0_i + b_i Fc_i s.
  Eigen::VectorXd y = Phi_ * y_;
  Eigen::VectorXd Q = Eigen::VectorXd::Zero(p), S = Eigen::VectorXd::Zero(p);
  std::vector<double> rates;
  for (int i = 0; i < p; ++i) {
    const double a = pr.a_per_s(i);
    if (a == 0.0) {
      Q(i) = pr.F_start(i);
      S(i) = pr.b(i) * pr.Fc_applied(i);
    } else {
      Q(i) = -pr.b(i) / a * pr.Fc_applied(i);
      if (std::find(rates.begin(), rates.end(), a) == rates.end()) rates.push_back(a);
    }
  }
  y.noalias() += G_const_ * Q;
  y.noalias() += G_lin_ * S;
  for (double a : rates) {
    Eigen::VectorXd P = Eigen::VectorXd::Zero(p);
    for (int i = 0; i < p; ++i)
      if (pr.a_per_s(i) == a) P(i) = pr.F_start(i) + pr.b(i) / a * pr.Fc_applied(i);
    y.noalias() += exact_input(a) * P;
  }
  y_ = y;
  profile_ = pr;
  t_interval_ = t_;
  t_ += pr.dt_s;
  started_ = false;  // CVODE restarts from here if it is needed again
  ++exact_steps_;
}

PlantOutput Plant::output() const {
  PlantOutput o;
  output(o);
  return o;
}

void Plant::output(PlantOutput& o) const {
  o.t_s = t_;
  const auto q = y_.head(nq_), qd = y_.tail(nq_);
  Eigen::VectorXd& qdd = out_qdd_;
  qdd.resize(nq_);
  const double tau = t_ - t_interval_;
  actuator_force(tau, out_f_act_);
  accel(t_, q, qd, out_f_act_, qdd);
  if (opt_.order == PlantOrder::QuasiModal) {
    o.x.noalias() = Xk_ * q;  // Eq. (24c)
    o.x_dot.noalias() = Xk_ * qd;
    o.x_ddot.noalias() = Xk_ * qdd;
    o.u = q;
    o.u_dot = qd;
  } else if (modal_full_) {
    o.x.noalias() = Xall_ * q;
    o.x_dot.noalias() = Xall_ * qd;
    o.x_ddot.noalias() = Xall_ * qdd;
    o.u = q.head(n_modes_);
    o.u_dot = qd.head(n_modes_);
  } else {
    o.x = q;
    o.x_dot = qd;
    o.x_ddot = qdd;
    o.u = Xk_.transpose() * (M_full_ * q);
    o.u_dot = Xk_.transpose() * (M_full_ * qd);
  }
  o.energy_mode.resize(n_modes_);
  for (int r = 0; r < n_modes_; ++r)
    o.energy_mode(r) = 0.5 * (o.u_dot(r) * o.u_dot(r) + lam_k_(r) * o.u(r) * o.u(r));
  if (opt_.order == PlantOrder::QuasiModal) {
    o.energy_total = o.energy_mode.sum();
    o.energy_elastic = o.energy_mode.tail(n_modes_ - 6).sum();
  } else if (modal_full_) {
    // 1/2 x'^T M x' + 1/2 x^T K x in the complete basis.
    o.energy_total = 0.5 * (qd.squaredNorm() + lam_diag_.dot(q.cwiseProduct(q)));
    o.energy_elastic = o.energy_total - 0.5 * o.u_dot.head(6).squaredNorm();
  } else {
    o.energy_total = 0.5 * o.x_dot.dot(M_full_ * o.x_dot) + 0.5 * o.x.dot(K_ * o.x);  // K_ = fe.K
    o.energy_elastic = o.energy_total - 0.5 * o.u_dot.head(6).squaredNorm();
  }
}

// The exponential integrator. Per mode r, with A_r = [[0, 1], [-w_r^2, 0]] and the coupling
// entering the velocity row only, the phi-functions are needed on e_2 alone:
// exp([[hA, I, 0, 0], [0, 0, I, 0], [0, 0, 0, I], [0, 0, 0, 0]]) = [[e^{hA}, phi_1, phi_2,
// phi_3], ...] (phi_k(z) = (e^z - sum_{j<k} z^j / j!) / z^k), the same at h / 2 for the stages.
struct Plant::PhiSet {
  double h = 0;
  Eigen::MatrixXd E, Eh;       // n x 4: e^{hA_r}, e^{hA_r/2} row-major (11, 12, 21, 22)
  Eigen::MatrixXd ph;          // n x 2: phi_1(hA_r/2) e_2
  Eigen::MatrixXd f1, f2, f3;  // n x 2: Cox-Matthews weights times e_2
};

const Plant::PhiSet& Plant::phi_set(double h) {
  for (const auto& p : phi_)
    if (p->h == h) return *p;
  if (phi_.size() > 16) phi_.clear();  // breakpoints make a few odd lengths per maneuver
  auto ps = std::make_unique<PhiSet>();
  ps->h = h;
  const int n = nq_;
  ps->E.resize(n, 4);
  ps->Eh.resize(n, 4);
  ps->ph.resize(n, 2);
  ps->f1.resize(n, 2);
  ps->f2.resize(n, 2);
  ps->f3.resize(n, 2);
  for (int r = 0; r < n; ++r) {
    Eigen::Matrix2d A;
    A << 0, 1, -lam_diag_(r), 0;
    Eigen::Matrix<double, 8, 8> Z = Eigen::Matrix<double, 8, 8>::Zero();
    Z.topLeftCorner<2, 2>() = h * A;
    Z.block<2, 2>(0, 2).setIdentity();
    Z.block<2, 2>(2, 4).setIdentity();
    Z.block<2, 2>(4, 6).setIdentity();
    const Eigen::Matrix<double, 8, 8> F = Z.exp();
    Eigen::Matrix<double, 4, 4> Zh = Eigen::Matrix<double, 4, 4>::Zero();
    Zh.topLeftCorner<2, 2>() = 0.5 * h * A;
    Zh.block<2, 2>(0, 2).setIdentity();
    const Eigen::Matrix<double, 4, 4> Fh = Zh.exp();
    ps->E.row(r) << F(0, 0), F(0, 1), F(1, 0), F(1, 1);
    ps->Eh.row(r) << Fh(0, 0), Fh(0, 1), Fh(1, 0), Fh(1, 1);
    const Eigen::Vector2d p1 = F.block<2, 1>(0, 3), p2 = F.block<2, 1>(0, 5),
                          p3 = F.block<2, 1>(0, 7);
    ps->ph.row(r) = Fh.block<2, 1>(0, 3).transpose();
    ps->f1.row(r) = (p1 - 3 * p2 + 4 * p3).transpose();
    ps->f2.row(r) = (p2 - 2 * p3).transpose();
    ps->f3.row(r) = (4 * p3 - p2).transpose();
  }
  phi_.push_back(std::move(ps));
  return *phi_.back();
}

// n(t, y): the modal acceleration less -Lambda u, i.e. everything but the constant part.
void Plant::coupling(double t, const Eigen::VectorXd& y, Eigen::VectorXd& n) const {
  actuator_force(t - t_interval_, scratch_act_);
  n.resize(nq_);
  accel(t, y.head(nq_), y.tail(nq_), scratch_act_, n);
  n.noalias() += lam_diag_.cwiseProduct(y.head(nq_));
}

namespace {
// y_r <- E_r y_r (2 x 2 per mode; E as PhiSet's rows), then += c W_r n_r.
void modal_apply(const Eigen::MatrixXd& E, const Eigen::VectorXd& y, Eigen::VectorXd& out) {
  const Eigen::Index n = E.rows();
  out.resize(2 * n);
  for (Eigen::Index r = 0; r < n; ++r) {
    const double u = y(r), v = y(n + r);
    out(r) = E(r, 0) * u + E(r, 1) * v;
    out(n + r) = E(r, 2) * u + E(r, 3) * v;
  }
}
void modal_add(const Eigen::MatrixXd& W, double c, const Eigen::VectorXd& f, Eigen::VectorXd& out) {
  const Eigen::Index n = W.rows();
  for (Eigen::Index r = 0; r < n; ++r) {
    out(r) += c * W(r, 0) * f(r);
    out(n + r) += c * W(r, 1) * f(r);
  }
}
}  // namespace

// Cox & Matthews (2002), ETDRK4, with the coupling in the velocity row:
//   a = e^{hL/2} y + h/2 phi_1(hL/2) N(y, t)
//   b = e^{hL/2} y + h/2 phi_1(hL/2) N(a, t + h/2)
//   c = e^{hL/2} a + h/2 phi_1(hL/2) (2 N(b, t + h/2) - N(y, t))
//   y+ = e^{hL} y + h [f1 N(y) + 2 f2 (N(a) + N(b)) + f3 N(c, t + h)].
// t_last: where the last stage is evaluated (t0 + h, or just before it at a breakpoint, where
// theta_ddot takes its value from the right).
void Plant::etd_step(double t0, double h, double t_last) {
  const PhiSet& P = phi_set(h);
  Eigen::VectorXd &Ny = etd_n_[0], &Na = etd_n_[1], &Nb = etd_n_[2], &Nc = etd_n_[3];
  Eigen::VectorXd &a = etd_s_[0], &b = etd_s_[1], &c = etd_s_[2];
  coupling(t0, y_, Ny);
  modal_apply(P.Eh, y_, a);
  modal_add(P.ph, 0.5 * h, Ny, a);
  coupling(t0 + 0.5 * h, a, Na);
  modal_apply(P.Eh, y_, b);
  modal_add(P.ph, 0.5 * h, Na, b);
  coupling(t0 + 0.5 * h, b, Nb);
  modal_apply(P.Eh, a, c);
  Nc = 2 * Nb - Ny;  // scratch: the stage's combination
  modal_add(P.ph, 0.5 * h, Nc, c);
  coupling(t_last, c, Nc);
  modal_apply(P.E, y_, b);  // b is free now: the new state
  modal_add(P.f1, h, Ny, b);
  Na += Nb;
  modal_add(P.f2, 2 * h, Na, b);
  modal_add(P.f3, h, Nc, b);
  y_.swap(b);
  total_rhs_ += 4;
  ++total_steps_;
}

void Plant::advance_exponential(const ForceProfile& pr) {
  profile_ = pr;
  t_interval_ = t_;
  const double t_end = t_ + pr.dt_s;
  // Pieces between the reference motion's breakpoints (theta_ddot jumps there), each in equal
  // steps of at most exponential_max_step_s.
  std::vector<double> cuts;
  for (double b : ref_.breakpoints_s)
    if (b > t_ + 1e-12 && b < t_end - 1e-12) cuts.push_back(b);
  std::sort(cuts.begin(), cuts.end());
  cuts.push_back(t_end);
  double t0 = t_;
  for (double t1 : cuts) {
    const double len = t1 - t0;
    const int m =
        std::max(1, static_cast<int>(std::ceil(len / opt_.exponential_max_step_s - 1e-9)));
    const double h = len / m;
    for (int i = 0; i < m; ++i) {
      const double ts = t0 + i * h;
      etd_step(ts, h, i + 1 < m ? ts + h : std::nextafter(t1, t0));
    }
    t0 = t1;
  }
  t_ = t_end;
}

long Plant::rhs_evaluations() const { return total_rhs_; }
long Plant::internal_steps() const { return total_steps_; }

}  // namespace scole
