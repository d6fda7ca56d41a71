#include "actuator_samples.hpp"

#include <cmath>

#include "lockstep/eigen_copy.hpp"
#include "lockstep/lockstep.hpp"

namespace scole {

using lockstep::vec;

dds::ActuatorForceSample to_sample(const std::string& run_id, const ActuatorStep& a) {
  dds::ActuatorForceSample s;
  s.run_id = run_id;
  s.step = a.step;
  s.dt_s = a.profile.dt_s;
  s.F_start = vec(a.profile.F_start);
  s.Fc = vec(a.profile.Fc_applied);
  s.a = vec(a.profile.a_per_s);
  s.b = vec(a.profile.b);
  s.command_total = vec(a.command);
  s.feedback = vec(a.feedback);
  s.force_end = vec(a.force_end);
  return s;
}

ActuatorStep from_sample(const dds::ActuatorForceSample& s) {
  ActuatorStep a;
  a.step = s.step;
  a.profile.dt_s = s.dt_s;
  a.profile.F_start = vec(s.F_start);
  a.profile.Fc_applied = vec(s.Fc);
  a.profile.a_per_s = vec(s.a);
  a.profile.b = vec(s.b);
  a.command = vec(s.command_total);
  a.feedback = vec(s.feedback);
  a.force_end = vec(s.force_end);
  return a;
}

std::string check_actuator_force(const dds::ActuatorForceSample& s, int actuators) {
  using lockstep::check_values;
  const size_t p = static_cast<size_t>(actuators);
  std::string e = check_values(s.F_start, p + 1, "F_start");
  if (e.empty()) e = check_values(s.Fc, p + 1, "Fc");
  if (e.empty()) e = check_values(s.a, p + 1, "a");
  if (e.empty()) e = check_values(s.b, p + 1, "b");
  if (e.empty()) e = check_values(s.command_total, p, "command_total");
  if (e.empty()) e = check_values(s.feedback, p, "feedback");
  if (e.empty()) e = check_values(s.force_end, p, "force_end");
  if (e.empty() && !(std::isfinite(s.dt_s) && s.dt_s > 0)) e = "dt_s: not a positive number";
  return e;
}

}  // namespace scole
