#include "controllers/laws.hpp"

#include <array>
#include <cmath>
#include <map>
#include <set>
#include <stdexcept>
#include <vector>

#include "common/text/number.hpp"
#include "controllers/control_laws.hpp"
#include "controllers/modal_estimation.hpp"

namespace scole {

namespace {

double num(const ControllerParams& p, const std::string& key, double def) {
  auto it = p.numbers.find(key);
  if (it == p.numbers.end()) return def;
  if (!std::isfinite(it->second))
    throw std::invalid_argument("'" + p.key + "." + key + "' = " + scole::num(it->second) +
                                ": must be finite");
  return it->second;
}
// The text of the parameters (and the actuator lag they are combined with) for a message.
std::string given(const ControllerParams& p, std::initializer_list<const char*> keys,
                  const DesignModel& d) {
  std::string s;
  for (const char* k : keys) {
    auto it = p.numbers.find(k);
    if (it != p.numbers.end())
      s += (s.empty() ? "" : ", ") + ("'" + p.key + "." + k + "' = " + scole::num(it->second));
  }
  s += (s.empty() ? "" : ", ") + ("'actuators.a_per_s' = " + scole::num(d.act_a_per_s) +
                                  ", 'actuators.b' = " + scole::num(d.act_b));
  return s;
}
bool finite_gains(const ModalGains& g) {
  return std::isfinite(g.g1) && std::isfinite(g.g2) && std::isfinite(g.g3);
}
std::string word(const ControllerParams& p, const std::string& key, const std::string& def) {
  auto it = p.words.find(key);
  return it == p.words.end() ? def : it->second;
}
void only(const ControllerParams& p, std::initializer_list<const char*> keys) {
  std::set<std::string> ok(keys.begin(), keys.end());
  for (const auto& [k, v] : p.numbers)
    if (!ok.count(k))
      throw std::invalid_argument("unknown key '" + p.key + "." + k + "' for " + p.type);
  for (const auto& [k, v] : p.words)
    if (!ok.count(k))
      throw std::invalid_argument("unknown key '" + p.key + "." + k + "' for " + p.type);
}

// The sensor channels of one kind (0 displacement, 1 velocity, 2 acceleration).
std::vector<int> channels_of_kind(const DesignModel& d, int kind) {
  std::vector<int> c;
  for (size_t i = 0; i < d.sensors.size(); ++i)
    if (d.sensors[i].kind == kind) c.push_back(static_cast<int>(i));
  return c;
}

std::vector<std::array<int, 3>> collocated(const DesignModel& d) { return collocated_channels(d); }

// Modal control (natural control or pole allocation): estimate u, u', u'' of the controlled
// modes, form f_c = -(g1 u + g2 u' + g3 u'') per mode (Eq. 43), realize it with the actuators.
class ModalController : public Controller {
 public:
  ModalController(const DesignModel& d, const ControllerParams& p) : type_(p.type) {
    const int n = static_cast<int>(d.omega_rad_s.size());
    const int c = static_cast<int>(num(p, "modes_controlled", n));
    if (c < 1 || c > n)
      throw std::invalid_argument("'" + p.key + ".modes_controlled' = " + std::to_string(c) +
                                  ": expected 1 to the " + std::to_string(n) + " modes modeled");
    if (d.actuators.empty()) throw std::invalid_argument(p.type + " needs actuators");
    with_dynamics_ = num(p, "actuator_dynamics", 1) != 0;
    gains_.resize(c);
    for (int r = 0; r < c; ++r)
      gains_[r] = p.type == "natural" ? natural_mode_gains(d, p, r) : pole_mode_gains(d, p, r);
    const std::string est = set_estimation(d, p, c);
    const std::string act = set_actuation(d, p, c);
    name_ = p.type + (with_dynamics_ ? "" : "_classical") + "(" + est + "," + act + "," +
            std::to_string(c) + " modes)";
  }
  std::string name() const override { return name_; }
  Eigen::VectorXd command(long long, const Eigen::VectorXd& y) override {
    auto pick = [&](const std::vector<int>& idx) {
      Eigen::VectorXd v(idx.size());
      for (size_t i = 0; i < idx.size(); ++i) v(i) = y(idx[i]);
      return v;
    };
    const Eigen::VectorXd u = est_[0] * pick(disp_);
    const Eigen::VectorXd ud = est_[1] * pick(vel_);
    const Eigen::VectorXd udd =
        acc_.empty() ? Eigen::VectorXd::Zero(u.size()) : Eigen::VectorXd(est_[2] * pick(acc_));
    Eigen::VectorXd fc(u.size());
    for (int r = 0; r < u.size(); ++r)
      fc(r) = modal_command(gains_[r], u(r), ud(r), with_dynamics_ ? udd(r) : 0.0);  // Eq. 43
    return T_ * fc;
  }

 private:
  // Natural control of mode r: Eq. 36's weights, the gains with or without actuator dynamics.
  ModalGains natural_mode_gains(const DesignModel& d, const ControllerParams& p, int r) const {
    const double a = d.act_a_per_s, b = d.act_b;
    const double w = d.omega_rad_s(r);
    const double R = num(p, "R", 0.01), q = num(p, "q", 1.0), qr = num(p, "q_rigid", 1.0);
    if (!(R > 0)) throw std::invalid_argument("'" + p.key + ".R' must be positive");
    if (!(q > 0) || !(qr > 0))
      throw std::invalid_argument("'" + p.key + ".q' and '" + p.key + ".q_rigid' must be positive");
    // Eq. 36: q_r = omega_r^2 for elastic modes (times the scenario's q), q_rigid for the
    // rigid-body modes.
    const double q_r = w > 0 ? q * w * w : qr;
    ModalGains g;
    try {
      if (with_dynamics_) {
        g = natural_gains_closed_form(w, a, b, q_r, R);
      } else {
        const ClassicalGains cg = classical_natural_gains(w, q_r, R);
        g = {cg.g1, cg.g2, 0.0};
      }
    } catch (const std::exception& e) {
      throw std::invalid_argument(given(p, {"R", "q", "q_rigid"}, d) + ": mode " +
                                  std::to_string(r + 1) + ": " + e.what());
    }
    if (!finite_gains(g))
      throw std::invalid_argument(given(p, {"R", "q", "q_rigid"}, d) + ": the gains of mode " +
                                  std::to_string(r + 1) + " are not finite");
    return g;
  }

  // Pole allocation of mode r (Eq. 48).
  static ModalGains pole_mode_gains(const DesignModel& d, const ControllerParams& p, int r) {
    const double a = d.act_a_per_s, b = d.act_b;
    const double w = d.omega_rad_s(r);
    const double alpha = num(p, "alpha_per_s", -1.0), gamma = num(p, "gamma_per_s", a);
    const double beta = w > 0 ? w : num(p, "beta_rigid_per_s", 1.0);
    ModalGains g;
    try {
      g = pole_allocation_gains(w, a, b, alpha, beta, gamma);
    } catch (const std::exception& e) {
      throw std::invalid_argument(given(p, {"alpha_per_s", "beta_rigid_per_s", "gamma_per_s"}, d) +
                                  ": mode " + std::to_string(r + 1) + ": " + e.what());
    }
    if (!finite_gains(g))
      throw std::invalid_argument(given(p, {"alpha_per_s", "beta_rigid_per_s", "gamma_per_s"}, d) +
                                  ": the gains of mode " + std::to_string(r + 1) +
                                  " are not finite");
    return g;
  }

  // The sensor channels of each kind and their estimators of the c modes; returns the
  // estimation's name.
  std::string set_estimation(const DesignModel& d, const ControllerParams& p, int c) {
    disp_ = channels_of_kind(d, 0);
    vel_ = channels_of_kind(d, 1);
    acc_ = channels_of_kind(d, 2);
    if (disp_.empty() || vel_.empty())
      throw std::invalid_argument("'" + p.key + ".type' = \"" + p.type +
                                  "\" needs displacement and velocity sensors ('sensors.set', "
                                  "[[sensor]])");
    if (with_dynamics_ && acc_.empty())
      throw std::invalid_argument("'" + p.key + ".type' = \"" + p.type +
                                  "\" with actuator dynamics needs acceleration sensors "
                                  "('sensors.set', [[sensor]]; or '" +
                                  p.key + ".actuator_dynamics' = 0)");
    const std::string est = word(p, "estimation", "modal_filter");
    auto rows = [](const Eigen::MatrixXd& A, const std::vector<int>& idx, int cols) {
      Eigen::MatrixXd B(idx.size(), cols);
      for (size_t i = 0; i < idx.size(); ++i) B.row(i) = A.row(idx[i]).head(cols);
      return B;
    };
    for (const auto* set : {&disp_, &vel_, &acc_}) {
      if (set->empty()) {
        est_.push_back(Eigen::MatrixXd::Zero(c, 0));
        continue;
      }
      if (est == "modal_filter") {
        // Eq. 51: u = X^T M x = sum over the measured DOF of (M X)_i^T x_i; exact with a
        // sensor at every DOF ("distributed" sensing).
        est_.push_back(rows(d.MX_sensor, *set, c).transpose());
      } else if (est == "pseudo_inverse") {
        // Eq. 54: u = B_s^+ x_s from the rows of X at the sensors.
        est_.push_back(PseudoInverseEstimator(rows(d.X_sensor, *set, c)).pseudo_inverse());
      } else {
        throw std::invalid_argument("'" + p.key + ".estimation' = \"" + est +
                                    "\": expected \"modal_filter\" or \"pseudo_inverse\"");
      }
    }
    return est;
  }

  // The actuation matrix T_ of the c modes; returns the actuation's name.
  std::string set_actuation(const DesignModel& d, const ControllerParams& p, int c) {
    const std::string act = word(p, "actuation", "projection");
    const int pa = static_cast<int>(d.actuators.size());
    if (act == "projection") {
      T_ = d.MX_actuator.leftCols(c);  // Eq. 50 at the actuator DOFs
    } else if (act == "inversion") {
      std::vector<Eigen::Index> dofs(pa), modes(c);
      for (int i = 0; i < pa; ++i) dofs[i] = i;
      for (int r = 0; r < c; ++r) modes[r] = r;
      T_ = InversionActuation(d.X_actuator, dofs, modes).matrix();
    } else {
      throw std::invalid_argument("'" + p.key + ".actuation' = \"" + act +
                                  "\": expected \"projection\" or \"inversion\"");
    }
    return act;
  }

  std::string type_, name_;
  bool with_dynamics_ = true;
  std::vector<ModalGains> gains_;
  std::vector<int> disp_, vel_, acc_;
  std::vector<Eigen::MatrixXd> est_;  // c x channels, per kind
  Eigen::MatrixXd T_;                 // actuators x c
};

class UdcController : public Controller {
 public:
  UdcController(const DesignModel& d, const ControllerParams& p, bool decentralized)
      : decentralized_(decentralized) {
    const double alpha = udc_alpha(d, p);
    try {
      g_ = udc_uniform_gains(alpha, d.act_a_per_s, d.act_b);  // Eq. 62 (gamma = a)
    } catch (const std::exception& e) {
      throw std::invalid_argument(given(p, {"alpha_per_s", "R"}, d) + ": " + e.what());
    }
    if (!finite_gains(g_))
      throw std::invalid_argument(given(p, {"alpha_per_s", "R"}, d) + ": the gains are not finite");
    ch_ = collocated(d);
    M_ = decentralized ? Eigen::MatrixXd(d.m_actuator.asDiagonal()) : d.M_actuator;
    name_ = std::string(decentralized ? "udc_decentralized" : "udc") +
            "(alpha=" + std::to_string(alpha) + ")";
  }
  std::string name() const override { return name_; }
  Eigen::VectorXd command(long long, const Eigen::VectorXd& y) override {
    const int p = static_cast<int>(ch_.size());
    Eigen::VectorXd x(p), xd(p), xdd(p);
    for (int i = 0; i < p; ++i) {
      x(i) = y(ch_[i][0]);
      xd(i) = y(ch_[i][1]);
      xdd(i) = y(ch_[i][2]);
    }
    if (decentralized_) {
      Eigen::VectorXd F(p);
      for (int i = 0; i < p; ++i) F(i) = udc_decentralized(M_(i, i), x(i), xd(i), xdd(i), g_);
      return F;  // Eq. 64
    }
    return udc_centralized(M_, x, xd, xdd, g_);  // Eq. 60
  }

 private:
  bool decentralized_;
  ModalGains g_;
  std::vector<std::array<int, 3>> ch_;
  Eigen::MatrixXd M_;
  std::string name_;
};

}  // namespace

std::string LawParam::range() const {
  return std::string(lo_open ? "(" : "[") + scole::num(lo) + ", " + scole::num(hi) +
         (hi_open ? ")" : "]");
}

const std::vector<std::string>& law_types() {
  static const std::vector<std::string> t = {"none", "natural", "pole_allocation", "udc",
                                             "udc_decentralized"};
  return t;
}

const std::vector<LawParam>* law_params(const std::string& type) {
  using K = LawParamKind;
  // Ranges wide enough for any design, narrow enough that the gains stay finite.
  const LawParam R{"R", K::Real, 0, 1e12, true, false, {}};
  const LawParam q{"q", K::Real, 0, 1e12, true, false, {}};
  const LawParam q_rigid{"q_rigid", K::Real, 0, 1e12, true, false, {}};
  const LawParam modes{"modes_controlled", K::Integer, 1, 100000, false, false, {}};
  const LawParam dyn{"actuator_dynamics", K::Flag, 0, 1, false, false, {}};
  const LawParam est{"estimation", K::Word, 0, 0, false, false, {"modal_filter", "pseudo_inverse"}};
  const LawParam act{"actuation", K::Word, 0, 0, false, false, {"projection", "inversion"}};
  const LawParam alpha{"alpha_per_s", K::Real, -1e6, 0, false, true, {}};
  const LawParam beta{"beta_rigid_per_s", K::Real, 0, 1e6, true, false, {}};
  const LawParam gamma{"gamma_per_s", K::Real, -1e6, 0, false, true, {}};
  static const std::map<std::string, std::vector<LawParam>> all = {
      {"none", {}},
      {"natural", {R, q, q_rigid, modes, dyn, est, act}},
      {"pole_allocation", {alpha, beta, gamma, modes, est, act}},
      {"udc", {alpha, R}},
      {"udc_decentralized", {alpha, R}}};
  auto it = all.find(type);
  return it == all.end() ? nullptr : &it->second;
}

// For each actuator, the sensor channel of each kind at the same DOF (collocation).
std::vector<std::array<int, 3>> collocated_channels(const DesignModel& d) {
  std::vector<std::array<int, 3>> out;
  for (const auto& a : d.actuators) {
    std::array<int, 3> ch{-1, -1, -1};
    for (size_t i = 0; i < d.sensors.size(); ++i)
      if (d.sensors[i].dof == a.dof && d.sensors[i].kind >= 0 && d.sensors[i].kind < 3)
        ch[d.sensors[i].kind] = static_cast<int>(i);
    for (int k = 0; k < 3; ++k)
      if (ch[k] < 0)
        throw std::invalid_argument(
            "uniform damping control needs displacement, velocity and "
            "acceleration sensors collocated with actuator '" +
            a.name + "' (sensors.set = \"collocated\")");
    out.push_back(ch);
  }
  return out;
}

DesignModel sub_design(const DesignModel& d, const std::vector<int>& sensors,
                       const std::vector<int>& actuators) {
  const Eigen::Index nm = d.omega_rad_s.size();
  DesignModel s;
  s.omega_rad_s = d.omega_rad_s;
  s.act_a_per_s = d.act_a_per_s;
  s.act_b = d.act_b;
  s.dt_s = d.dt_s;
  const auto ns = static_cast<Eigen::Index>(sensors.size());
  const auto na = static_cast<Eigen::Index>(actuators.size());
  s.X_sensor.resize(ns, nm);
  s.MX_sensor.resize(ns, nm);
  s.m_sensor.resize(ns);
  for (Eigen::Index i = 0; i < ns; ++i) {
    const int c = sensors[static_cast<size_t>(i)];
    if (c < 0 || c >= static_cast<int>(d.sensors.size()))
      throw std::invalid_argument("sub_design: sensor channel " + std::to_string(c) +
                                  " out of range");
    s.sensors.push_back(d.sensors[static_cast<size_t>(c)]);
    s.X_sensor.row(i) = d.X_sensor.row(c);
    s.MX_sensor.row(i) = d.MX_sensor.row(c);
    s.m_sensor(i) = d.m_sensor(c);
  }
  s.X_actuator.resize(na, nm);
  s.MX_actuator.resize(na, nm);
  s.m_actuator.resize(na);
  s.M_actuator.resize(na, na);
  for (Eigen::Index i = 0; i < na; ++i) {
    const int a = actuators[static_cast<size_t>(i)];
    if (a < 0 || a >= static_cast<int>(d.actuators.size()))
      throw std::invalid_argument("sub_design: actuator " + std::to_string(a) + " out of range");
    s.actuators.push_back(d.actuators[static_cast<size_t>(a)]);
    s.X_actuator.row(i) = d.X_actuator.row(a);
    s.MX_actuator.row(i) = d.MX_actuator.row(a);
    s.m_actuator(i) = d.m_actuator(a);
    for (Eigen::Index j = 0; j < na; ++j)
      s.M_actuator(i, j) = d.M_actuator(a, actuators[static_cast<size_t>(j)]);
  }
  return s;
}

double udc_alpha(const DesignModel& d, const ControllerParams& p) {
  if (p.numbers.count("alpha_per_s")) {
    const double alpha = num(p, "alpha_per_s", -1);
    if (!(alpha < 0))
      throw std::invalid_argument("'" + p.key + ".alpha_per_s' must be negative (decay)");
    return alpha;
  }
  const double R = num(p, "R", 0.01);
  if (!(R > 0)) throw std::invalid_argument("'" + p.key + ".R' must be positive");
  // Eq. 63: R = b^2 / (2 a^2 alpha^2).
  return -std::abs(d.act_b) / (std::abs(d.act_a_per_s) * std::sqrt(2 * R));
}

std::unique_ptr<Controller> make_law(const DesignModel& d, const ControllerParams& p) {
  if (p.type == "natural") {
    only(p,
         {"R", "q", "q_rigid", "modes_controlled", "actuator_dynamics", "estimation", "actuation"});
    return std::make_unique<ModalController>(d, p);
  }
  if (p.type == "pole_allocation") {
    only(p, {"alpha_per_s", "beta_rigid_per_s", "gamma_per_s", "modes_controlled", "estimation",
             "actuation"});
    return std::make_unique<ModalController>(d, p);
  }
  if (p.type == "udc" || p.type == "udc_decentralized") {
    only(p, {"alpha_per_s", "R"});
    return std::make_unique<UdcController>(d, p, p.type == "udc_decentralized");
  }
  throw std::invalid_argument("'" + p.key + ".type' = \"" + p.type +
                              "\": expected none, natural, pole_allocation, udc or "
                              "udc_decentralized");
}

}  // namespace scole
