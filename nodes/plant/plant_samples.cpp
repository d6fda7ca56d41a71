#include "nodes/plant/plant_samples.hpp"

#include "common/lockstep/eigen_copy.hpp"
#include "common/lockstep/lockstep.hpp"

namespace scole {

using lockstep::rows;
using lockstep::vec;

namespace {
// PlantOutput and PlantState name their fields alike: one list serves both directions.
template <class From, class To>
void copy_state(const From& a, To& b) {
  using lockstep::assign;
  assign(a.t_s, b.t_s);
  assign(a.x, b.x);
  assign(a.x_dot, b.x_dot);
  assign(a.x_ddot, b.x_ddot);
  assign(a.u, b.u);
  assign(a.u_dot, b.u_dot);
  assign(a.energy_total, b.energy_total);
  assign(a.energy_elastic, b.energy_elastic);
  assign(a.energy_mode, b.energy_mode);
}
}  // namespace

void to_sample(const std::string& run_id, long long k, const PlantOutput& o,
               dds::PlantStateSample& s) {
  s.run_id = run_id;
  s.step = k;
  copy_state(o, s);
}

void from_sample(const dds::PlantStateSample& s, PlantOutput& o) { copy_state(s, o); }

dds::PlantStateSample to_sample(const std::string& run_id, long long k, const PlantOutput& o) {
  dds::PlantStateSample s;
  to_sample(run_id, k, o, s);
  return s;
}

PlantOutput from_sample(const dds::PlantStateSample& s) {
  PlantOutput o;
  from_sample(s, o);
  return o;
}

dds::DesignModelSampleData to_sample(const std::string& run_id, const DesignModel& d) {
  dds::DesignModelSampleData s;
  s.run_id = run_id;
  for (const auto& c : d.sensors) {
    s.sensor_names.push_back(c.name);
    s.sensor_dof.push_back(c.dof);
    s.sensor_kind.push_back(c.kind);
  }
  for (const auto& c : d.actuators) {
    s.actuator_names.push_back(c.name);
    s.actuator_dof.push_back(c.dof);
  }
  s.n_modes = static_cast<std::int32_t>(d.omega_rad_s.size());
  s.omega_rad_s = vec(d.omega_rad_s);
  s.X_sensor = rows(d.X_sensor);
  s.MX_sensor = rows(d.MX_sensor);
  s.X_actuator = rows(d.X_actuator);
  s.MX_actuator = rows(d.MX_actuator);
  s.M_block = rows(d.M_actuator);
  s.m_sensor_diag = vec(d.m_sensor);
  s.m_actuator_diag = vec(d.m_actuator);
  s.act_a_per_s = d.act_a_per_s;
  s.act_b = d.act_b;
  s.dt_s = d.dt_s;
  return s;
}

DesignModel from_sample(const dds::DesignModelSampleData& s) {
  DesignModel d;
  const size_t ns = s.sensor_names.size(), p = s.actuator_names.size();
  if (s.n_modes < 0) throw std::invalid_argument("design model: negative n_modes");
  const size_t nm = static_cast<size_t>(s.n_modes);
  if (s.sensor_dof.size() != ns || s.sensor_kind.size() != ns || s.actuator_dof.size() != p ||
      s.omega_rad_s.size() != nm || s.m_sensor_diag.size() != ns || s.m_actuator_diag.size() != p)
    throw std::invalid_argument("design model: inconsistent channel or mode counts");
  for (size_t i = 0; i < ns; ++i)
    d.sensors.push_back({s.sensor_names[i], s.sensor_dof[i], s.sensor_kind[i]});
  for (size_t i = 0; i < p; ++i) d.actuators.push_back({s.actuator_names[i], s.actuator_dof[i], 0});
  d.omega_rad_s = vec(s.omega_rad_s);
  d.X_sensor = rows(s.X_sensor, ns, nm, "X_sensor");
  d.MX_sensor = rows(s.MX_sensor, ns, nm, "MX_sensor");
  d.X_actuator = rows(s.X_actuator, p, nm, "X_actuator");
  d.MX_actuator = rows(s.MX_actuator, p, nm, "MX_actuator");
  d.M_actuator = rows(s.M_block, p, p, "M_actuator");
  d.m_sensor = vec(s.m_sensor_diag);
  d.m_actuator = vec(s.m_actuator_diag);
  d.act_a_per_s = s.act_a_per_s;
  d.act_b = s.act_b;
  d.dt_s = s.dt_s;
  return d;
}

std::string check_plant_state(const dds::PlantStateSample& s, int dof) {
  using lockstep::check_values;
  const size_t n = static_cast<size_t>(dof);
  std::string e = check_values(s.x, n, "x");
  if (e.empty()) e = check_values(s.x_dot, n, "x_dot");
  if (e.empty()) e = check_values(s.x_ddot, n, "x_ddot");
  if (e.empty() && (s.u.size() != s.u_dot.size() || s.u.size() != s.energy_mode.size() ||
                    !lockstep::all_finite(s.u) || !lockstep::all_finite(s.u_dot) ||
                    !lockstep::all_finite(s.energy_mode)))
    e = "modal coordinates: wrong length or non-finite";
  return e;
}

}  // namespace scole
