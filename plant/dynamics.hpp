// The maneuvering flexible spacecraft (Sec. III and V): the first-order perturbation equations
// about a rest-to-rest single-axis rotation, quasi-modal (Eq. 23-24, premaneuver eigenvectors)
// or full order (every FE DOF, the truth model), integrated with SUNDIALS CVODE between samples
// (quasi-modal) or, full order, by an exponential integrator in the complete modal basis (below).
//
//   inputs   ReferenceMotion  theta_dot(t), theta_ddot(t) of the nominal frame about axis n
//                             through the centre of mass, with its breakpoints (s)
//            maneuver load    V(t) = theta_ddot Va + theta_dot^2 Vc applied to the structure by
//                             the maneuver (Va = Fa, Vc = Fcen for the distributed Eq. 22
//                             realization, which cancels the inertial load exactly)
//            ForceProfile     the actuator forces over [t_k, t_k + dt] (lbf, ft-lbf), mapped to
//                             DOF by B (one column per actuator)
//   state    q, q_dot         modal coordinates u (quasi-modal) or node DOF x (full order)
//   outputs  x, x_dot, x_ddot at every node DOF (ft, rad; /s; /s^2), u and u_dot of the first
//            n_modes premaneuver modes, energies (ft lbf)
#pragma once

#include <Eigen/Dense>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "actuators/actuator.hpp"
#include "plant/fem.hpp"
#include "plant/modes.hpp"
#include "plant/rotating.hpp"

namespace scole {

enum class PlantOrder { QuasiModal, Full };

// How the full-order plant is integrated.
//   Exponential  the same equations in the complete modal basis (every mode of the mesh, so
//                nothing is truncated: x = X u with X^T M X = I is a change of variables),
//                u'' + Lambda u = n(t, u, u'), where n holds the time-varying maneuver coupling
//                (theta_dot G, theta_dot^2 K_c, theta_ddot K_NS, the maneuver and gravity
//                loads) and the actuator forces. The constant part is stepped exactly, mode by
//                mode (e^{hA_r} and the phi-functions of each 2 x 2 block, from 8 x 8 matrix
//                exponentials), and n by the fourth-order exponential Runge-Kutta of Cox and
//                Matthews (four evaluations a step). The modes' frequencies up to 1e4 Hz cost
//                nothing (no stiffness: n is bounded, ||theta_dot G|| <= 2 |theta_dot|), the
//                steps are fixed (deterministic), the reference motion's breakpoints are steps'
//                ends.
//   Cvode        BDF with a dense analytic Jacobian in node DOF (about 840 right-hand sides a
//                step of 0.01 s at 144 DOF): the reference the exponential one is checked on.
enum class FullOrderIntegrator { Exponential, Cvode };

struct PlantOptions {
  PlantOrder order = PlantOrder::QuasiModal;
  int modes = 15;       // premaneuver modes kept, rigid-body modes included (quasi-modal)
  double rtol = 1e-8;   // CVODE relative tolerance
  double atol = 1e-10;  // CVODE absolute tolerance (ft, rad, ft/s, rad/s)
  long max_internal_steps = 200000;  // per sample interval
  // Integrator: BDF with a dense Jacobian (stiff) or Adams with fixed-point iteration. The
  // full-order plant is stiff (modes up to ~1e4 Hz) and always uses BDF; the quasi-modal one
  // uses Adams unless this is set.
  bool stiff = false;
  // Where the coefficients are constant (no maneuver under way) the interval can be stepped
  // exactly instead: y(t+dt) = e^{A dt} y + the exact response to Eq. 27's exponential force
  // (matrix exponentials of augmented matrices, computed once per actuator decay rate).
  // CVODE integrates every interval of the maneuver either way.
  bool exact_when_constant = false;
  // Full order only.
  FullOrderIntegrator full_integrator = FullOrderIntegrator::Exponential;
  double exponential_max_step_s = 0.01;  // the exponential integrator's longest step (s)
  // Gravity gradient in orbit (zero gravity, as Table 1, when orbit_rate2 = 0): mu / R^3 in
  // 1/s^2, and the local vertical in body axes at t = 0 (it turns with the maneuver).
  double orbit_rate2_per_s2 = 0;
  Eigen::Vector3d local_vertical = Eigen::Vector3d::UnitZ();
};

struct ReferenceMotion {
  std::function<double(double)> theta_dot;   // rad/s
  std::function<double(double)> theta_ddot;  // rad/s^2
  std::vector<double> breakpoints_s;         // where theta_ddot jumps
  std::function<double(double)> theta;       // rad (the gravity gradient's turning vertical)
  static ReferenceMotion rest();
};

struct PlantOutput {
  double t_s = 0;
  Eigen::VectorXd x, x_dot, x_ddot;  // every node DOF
  Eigen::VectorXd u, u_dot;          // the first n_modes premaneuver modal coordinates
  double energy_total = 0;           // 1/2 x'^T M x' + 1/2 x^T K x (ft lbf)
  double energy_elastic = 0;         // the same less the rigid-body modes' kinetic energy
  Eigen::VectorXd energy_mode;       // 1/2 (u_dot_r^2 + w_r^2 u_r^2), first n_modes
};

class Plant {
 public:
  // B: dof x p, actuator r acts on DOF B.col(r) (unit entries). Va, Vc: the maneuver's applied
  // load per unit theta_ddot and theta_dot^2 (dof).
  Plant(const FEModel& fe, const ModalAnalysis& ma, const RotatingTerms& rt,
        const PlantOptions& opt, Eigen::MatrixXd B, const Eigen::VectorXd& Va,
        const Eigen::VectorXd& Vc, ReferenceMotion ref);
  ~Plant();
  Plant(const Plant&) = delete;
  Plant& operator=(const Plant&) = delete;

  // State from node DOF displacements and velocities (projected on the kept modes when
  // quasi-modal).
  void set_state(const Eigen::VectorXd& x, const Eigen::VectorXd& x_dot);
  // Integrates from t to t + profile.dt_s under the actuator forces of `profile`. Throws
  // std::runtime_error with CVODE's message if the integrator fails.
  void advance(const ForceProfile& profile);
  PlantOutput output() const;
  // The same into `o`, reusing its storage (no allocation once sized).
  void output(PlantOutput& o) const;

  double time() const { return t_; }
  int state_size() const { return static_cast<int>(y_.size()); }
  long rhs_evaluations() const;
  long internal_steps() const;
  long exact_steps() const { return exact_steps_; }  // intervals stepped exactly
  int dof() const { return n_dof_; }
  int n_modes() const { return n_modes_; }
  PlantOrder order() const { return opt_.order; }
  const Eigen::MatrixXd& modes_kept() const { return Xk_; }  // dof x n_modes
  const Eigen::VectorXd& omega2_kept() const { return lam_k_; }

  // For the CVODE callbacks.
  int rhs(double t, const double* y, double* ydot) const;
  void jacobian(double t, Eigen::Ref<Eigen::MatrixXd> J) const;

 private:
  // Construction: the system matrices in the modal coordinates of X (nq_ and lam_diag_ set),
  // the gravity-gradient terms, the CVODE integrator.
  void project_on_modes(const Eigen::MatrixXd& X, const RotatingTerms& rt, const Eigen::MatrixXd& B,
                        const Eigen::VectorXd& Wa, const Eigen::VectorXd& Wc);
  void set_gravity_gradient(const FEModel& fe, const RotatingTerms& rt);
  void start_cvode();

  void accel(double t, const Eigen::Ref<const Eigen::VectorXd>& q,
             const Eigen::Ref<const Eigen::VectorXd>& qd, const Eigen::VectorXd& f_act,
             Eigen::Ref<Eigen::VectorXd> qdd) const;

  void actuator_force(double tau, Eigen::VectorXd& F) const;
  // The exponential integrator (full order in the complete modal basis).
  struct PhiSet;
  const PhiSet& phi_set(double h);
  void coupling(double t, const Eigen::VectorXd& y, Eigen::VectorXd& n) const;
  void advance_exponential(const ForceProfile& p);
  void etd_step(double t0, double h, double t_last);
  bool constant_over(double t0, double t1) const;
  void advance_exact(const ForceProfile& p);
  const Eigen::MatrixXd& exact_input(double a) const;  // 2n x p response to B e^{a s}

  PlantOptions opt_;
  Eigen::VectorXd lam_diag_;
  mutable Eigen::VectorXd scratch_f_, scratch_act_;
  mutable Eigen::VectorXd out_qdd_, out_f_act_;  // output()'s
  int n_dof_ = 0, n_modes_ = 0, nq_ = 0;
  // System matrices in the integrated coordinates q (modal or DOF).
  Eigen::MatrixXd Minv_, K_, G1_, Kc1_, Kns1_, B_;
  Eigen::VectorXd Fa_, Fcen_;  // applied less inertial maneuver load (projected when modal)
  bool identity_mass_ = false;
  bool modal_full_ = false;  // full order integrated in the complete modal basis Xall_
  Eigen::MatrixXd Xall_;
  std::vector<std::unique_ptr<PhiSet>> phi_;
  mutable Eigen::VectorXd etd_n_[4], etd_s_[3];
  // For outputs.
  Eigen::MatrixXd M_full_, Xk_, Xr_;  // Xr_: rigid-body modes (dof x 6)
  Eigen::VectorXd lam_k_;
  ReferenceMotion ref_;
  double t_ = 0;
  Eigen::VectorXd y_;
  ForceProfile profile_;
  double t_interval_ = 0;
  long total_rhs_ = 0, total_steps_ = 0;
  bool started_ = false;
  // Exact stepping (exact_when_constant): e^{A dt}, the responses to constant and linear
  // inputs, and to e^{a s} per decay rate a.
  double exact_dt_ = -1;
  Eigen::MatrixXd Phi_, G_const_, G_lin_;
  mutable std::vector<std::pair<double, Eigen::MatrixXd>> G_exp_;
  long exact_steps_ = 0;
  // Gravity gradient (projected on the kept modes when quasi-modal).
  bool gg_ = false;
  Eigen::MatrixXd GGK_[6], GGKI_;
  Eigen::VectorXd GGF_[6], GGFI_;
  Eigen::Vector3d gg_axis_;
  void gravity_terms(double t, Eigen::Matrix<double, 6, 1>& P) const;

  struct Cvode;
  std::unique_ptr<Cvode> cv_;
};

// Helpers to build the inputs.
// B for actuators at (node, dir): actuator_matrix (fem.hpp).

}  // namespace scole
