#include "actuators/actuator.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>
#include <utility>

#include "common/text/number.hpp"

namespace scole {
namespace {

std::string who(const ActuatorSpec& s, std::size_t i) {
  return "actuator \"" + s.name + "\" (index " + std::to_string(i) + ")";
}

[[noreturn]] void bad(const std::string& field, const std::string& value,
                      const std::string& expected) {
  throw std::invalid_argument(field + " = " + value + "; expected " + expected);
}

void check_length(const char* field, const Eigen::VectorXd& v, int n) {
  if (v.size() != n) {
    bad(std::string(field) + ".size()", std::to_string(v.size()),
        std::to_string(n) + " (one entry per actuator)");
  }
}

void check_finite(const char* field, const Eigen::VectorXd& v,
                  const std::vector<ActuatorSpec>* specs = nullptr) {
  for (Eigen::Index i = 0; i < v.size(); ++i) {
    if (!std::isfinite(v[i])) {
      std::string f = std::string(field) + "[" + std::to_string(i) + "]";
      if (specs) f += " (" + who((*specs)[static_cast<std::size_t>(i)], i) + ")";
      bad(f, num(v[i]), "a finite number");
    }
  }
}

void validate_spec(const ActuatorSpec& s, std::size_t i) {
  const std::string w = who(s, i) + ": ";
  if (s.node < 0) bad(w + "node", std::to_string(s.node), ">= 0");
  if (s.dir < 0 || s.dir > 5) {
    bad(w + "dir", std::to_string(s.dir), "0..5 (x, y, z, rx, ry, rz)");
  }
  if (std::isnan(s.a_per_s)) bad(w + "a_per_s", num(s.a_per_s), "a finite number < 0");
  if (std::isnan(s.b)) bad(w + "b", num(s.b), "a finite number != 0");
  if (!s.ideal) {
    if (!(s.a_per_s < 0.0) || !std::isfinite(s.a_per_s)) {
      bad(w + "a_per_s", num(s.a_per_s), "a finite number < 0 (a stable first-order lag, Eq. 27)");
    }
    if (s.b == 0.0 || !std::isfinite(s.b)) {
      bad(w + "b", num(s.b), "a finite number != 0 (Eq. 27 input gain)");
    }
  }
  if (!(s.saturation > 0.0)) {  // also catches NaN; +inf = no limit
    bad(w + "saturation", num(s.saturation), "> 0 (|F_c| limit; +inf for none)");
  }
  if (s.failure != ActuatorSpec::Failure::None && s.failure != ActuatorSpec::Failure::Dead &&
      s.failure != ActuatorSpec::Failure::Stuck) {
    bad(w + "failure", std::to_string(static_cast<int>(s.failure)), "None, Dead or Stuck");
  }
  if (s.fail_step < -1) {
    bad(w + "fail_step", std::to_string(s.fail_step), ">= 0, or -1 for never");
  }
}

// phi1(x) = (e^x - 1) / x, with phi1(0) = 1. expm1 keeps full relative accuracy near 0.
double phi1(double x) { return x == 0.0 ? 1.0 : std::expm1(x) / x; }

// phi2(x) = (e^x - 1 - x) / x^2 = sum_n x^n / (n + 2)!, with phi2(0) = 1/2.
// The direct form cancels for small |x|; below 0.5 use the series in nested (Horner) form
// 1/2 (1 + x/3 (1 + x/4 (1 + ...))), truncated after x^24 / 26! (< 1e-33 relative).
double phi2(double x) {
  if (std::fabs(x) >= 0.5) return (std::expm1(x) - x) / (x * x);
  double p = 1.0;
  for (int m = 26; m >= 3; --m) p = 1.0 + x * p / m;
  return 0.5 * p;
}

}  // namespace

void ForceProfile::validate() const {
  const int n = static_cast<int>(F_start.size());
  check_length("ForceProfile.Fc_applied", Fc_applied, n);
  check_length("ForceProfile.a_per_s", a_per_s, n);
  check_length("ForceProfile.b", b, n);
  check_finite("ForceProfile.F_start", F_start);
  check_finite("ForceProfile.Fc_applied", Fc_applied);
  check_finite("ForceProfile.a_per_s", a_per_s);
  check_finite("ForceProfile.b", b);
  for (int i = 0; i < n; ++i) {
    if (a_per_s[i] > 0.0) {
      bad("ForceProfile.a_per_s[" + std::to_string(i) + "]", num(a_per_s[i]), "<= 0");
    }
  }
  if (!(dt_s > 0.0) || !std::isfinite(dt_s))
    bad("ForceProfile.dt_s", num(dt_s), "a finite number > 0");
}

Eigen::VectorXd ForceProfile::force_at(double tau_s) const {
  if (!std::isfinite(tau_s)) bad("tau_s", num(tau_s), "a finite time since t_k, s");
  const int n = static_cast<int>(F_start.size());
  check_length("ForceProfile.Fc_applied", Fc_applied, n);
  check_length("ForceProfile.a_per_s", a_per_s, n);
  check_length("ForceProfile.b", b, n);
  Eigen::VectorXd F(n);
  for (int i = 0; i < n; ++i) {
    const double x = a_per_s[i] * tau_s;
    // Eq. (27) solved for a held command:
    // F(tau) = e^{a tau} F_k + (b/a)(e^{a tau} - 1) F_c = e^{a tau} F_k + b F_c tau phi1(a tau)
    F[i] = std::exp(x) * F_start[i] + b[i] * Fc_applied[i] * tau_s * phi1(x);
  }
  return F;
}

Eigen::VectorXd ForceProfile::integral(double tau_s) const {
  if (!std::isfinite(tau_s)) bad("tau_s", num(tau_s), "a finite time since t_k, s");
  const int n = static_cast<int>(F_start.size());
  check_length("ForceProfile.Fc_applied", Fc_applied, n);
  check_length("ForceProfile.a_per_s", a_per_s, n);
  check_length("ForceProfile.b", b, n);
  Eigen::VectorXd J(n);
  for (int i = 0; i < n; ++i) {
    const double x = a_per_s[i] * tau_s;
    // Integral of Eq. (27)'s solution from 0 to tau:
    // F_k (e^{a tau} - 1)/a + (b/a) F_c ((e^{a tau} - 1)/a - tau)
    //   = F_k tau phi1(a tau) + b F_c tau^2 phi2(a tau)
    J[i] = F_start[i] * tau_s * phi1(x) + b[i] * Fc_applied[i] * tau_s * tau_s * phi2(x);
  }
  return J;
}

ActuatorBank::ActuatorBank(std::vector<ActuatorSpec> specs)
    : ActuatorBank(specs, Eigen::VectorXd::Zero(static_cast<Eigen::Index>(specs.size()))) {}

ActuatorBank::ActuatorBank(std::vector<ActuatorSpec> specs, const Eigen::VectorXd& F0)
    : specs_(std::move(specs)) {
  for (std::size_t i = 0; i < specs_.size(); ++i) validate_spec(specs_[i], i);
  set_force(F0);
}

void ActuatorBank::set_force(const Eigen::VectorXd& F) {
  check_length("F", F, size());
  check_finite("F", F, &specs_);
  F_ = F;
}

Eigen::VectorXd ActuatorBank::saturate(const Eigen::VectorXd& Fc) const {
  check_length("Fc", Fc, size());
  check_finite("Fc", Fc, &specs_);
  Eigen::VectorXd out(size());
  for (int i = 0; i < size(); ++i) {
    const double lim = specs_[static_cast<std::size_t>(i)].saturation;
    out[i] = Fc[i] > lim ? lim : (Fc[i] < -lim ? -lim : Fc[i]);
  }
  return out;
}

ForceProfile ActuatorBank::step(long long k, const Eigen::VectorXd& Fc, double dt_s) {
  if (k < 0) bad("k", std::to_string(k), "a step index >= 0");
  if (!(dt_s > 0.0) || !std::isfinite(dt_s))
    bad("dt_s", num(dt_s), "a finite sample period > 0, s");
  const Eigen::VectorXd Fc_sat = saturate(Fc);  // validates length and NaN

  const int n = size();
  ForceProfile p;
  p.F_start.resize(n);
  p.Fc_applied.resize(n);
  p.a_per_s.resize(n);
  p.b.resize(n);
  p.dt_s = dt_s;
  for (int i = 0; i < n; ++i) {
    const ActuatorSpec& s = specs_[static_cast<std::size_t>(i)];
    const bool failed =
        s.failure != ActuatorSpec::Failure::None && s.fail_step >= 0 && k >= s.fail_step;
    if (failed && s.failure == ActuatorSpec::Failure::Dead) {
      p.F_start[i] = 0.0;  // output 0 from t_{fail_step} on
      p.Fc_applied[i] = 0.0;
      p.a_per_s[i] = 0.0;
      p.b[i] = 0.0;
    } else if (failed) {  // Stuck: output frozen at its current value
      p.F_start[i] = F_[i];
      p.Fc_applied[i] = 0.0;
      p.a_per_s[i] = 0.0;
      p.b[i] = 0.0;
    } else if (s.ideal) {  // no dynamics: F = F_c over the interval
      p.F_start[i] = Fc_sat[i];
      p.Fc_applied[i] = Fc_sat[i];
      p.a_per_s[i] = 0.0;
      p.b[i] = 0.0;
    } else {  // Eq. (27): F_dot = a F + b F_c
      p.F_start[i] = F_[i];
      p.Fc_applied[i] = Fc_sat[i];
      p.a_per_s[i] = s.a_per_s;
      p.b[i] = s.b;
    }
  }
  F_ = p.force_at(dt_s);
  return p;
}

}  // namespace scole
