#include "nodes/actuators/actuator_samples.hpp"

#include <cmath>

#include "common/lockstep/eigen_copy.hpp"
#include "common/lockstep/lockstep.hpp"

namespace scole {

namespace {
// The field list of ActuatorStep <-> ActuatorForce, for both directions: f(step's, sample's).
template <class Step, class Sample, class F>
void each_field(Step& a, Sample& s, F f) {
  f(a.profile.dt_s, s.dt_s);
  f(a.profile.F_start, s.F_start);
  f(a.profile.Fc_applied, s.Fc);
  f(a.profile.a_per_s, s.a);
  f(a.profile.b, s.b);
  f(a.command, s.command_total);
  f(a.feedback, s.feedback);
  f(a.force_end, s.force_end);
}
}  // namespace

void to_sample(const std::string& run_id, const ActuatorStep& a, dds::ActuatorForceSample& s) {
  s.run_id = run_id;
  s.step = a.step;
  each_field(a, s, [](const auto& from, auto& to) { lockstep::assign(from, to); });
}

void from_sample(const dds::ActuatorForceSample& s, ActuatorStep& a) {
  a.step = s.step;
  each_field(a, s, [](auto& to, const auto& from) { lockstep::assign(from, to); });
}

dds::ActuatorForceSample to_sample(const std::string& run_id, const ActuatorStep& a) {
  dds::ActuatorForceSample s;
  to_sample(run_id, a, s);
  return s;
}

ActuatorStep from_sample(const dds::ActuatorForceSample& s) {
  ActuatorStep a;
  from_sample(s, a);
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
