#include "components.hpp"

#include <stdexcept>

namespace scole {

namespace {
const char* unit_of_dir(int dir) { return dir < 3 ? "ft" : "rad"; }
const char* force_unit(int dir) { return dir < 3 ? "lbf" : "ftlbf"; }
}  // namespace

PlantComponent::PlantComponent(const RunSetup& s) : s_(s), plant_(make_plant(s)) {
  out_ = plant_->output();
}

std::string PlantComponent::advance(const ActuatorStep& a) {
  if (a.step != k_)
    throw std::logic_error("plant at step " + std::to_string(k_) + " given actuator step " +
                           std::to_string(a.step));
  try {
    plant_->advance(a.profile);
  } catch (const std::exception& e) {
    return e.what();
  }
  PlantOutput next = plant_->output();
  const std::string bad = check_state(s_, next);
  if (!bad.empty()) return bad;
  out_ = std::move(next);
  ++k_;
  return "";
}

SensorComponent::SensorComponent(const RunSetup& s) : s_(s), bank_(s.sensors, s.sc.seed) {}

Eigen::VectorXd SensorComponent::measure(long long k, const PlantOutput& o) const {
  return bank_.measure(k, sensor_truth(s_, o));
}

ActuatorComponent::ActuatorComponent(const RunSetup& s) : s_(s), bank_(s.actuators) {}

ActuatorStep ActuatorComponent::step(long long k, const Eigen::VectorXd& maneuver,
                                     const Eigen::VectorXd& feedback) {
  const int p = static_cast<int>(s_.actuators.size());
  if (feedback.size() != p || !feedback.allFinite())
    throw std::invalid_argument("feedback command of step " + std::to_string(k) + ": expected " +
                                std::to_string(p) + " finite values");
  if (maneuver.size() != p || !maneuver.allFinite())
    throw std::invalid_argument("maneuver command of step " + std::to_string(k) + ": expected " +
                                std::to_string(p) + " finite values");
  ActuatorStep a;
  a.step = k;
  // Sec. VI.a: a command computed at t_k acts from t_{k+delay}.
  delay_.push_back(feedback);
  if (static_cast<int>(delay_.size()) > s_.sc.command_delay_steps) {
    a.feedback = delay_.front();
    delay_.pop_front();
  } else {
    a.feedback = Eigen::VectorXd::Zero(p);
  }
  a.command = maneuver + a.feedback;
  a.profile = with_disturbance(s_, k, bank_.step(k, actuator_input(s_, a.command), s_.sc.dt_s()));
  a.force_end = bank_.force();
  return a;
}

RecordComponent::RecordComponent(const RunSetup& s, const std::string& out_dir, bool dofs)
    : s_(s), dir_(out_dir), dofs_(dofs) {
  const int p = static_cast<int>(s.actuators.size());
  last_cmd_ = last_force_ = Eigen::VectorXd::Zero(p);
  if (dir_.empty()) return;
  std::vector<std::string> cols = {"step", "t_s", "theta_ref_rad", "theta_dot_ref_rad_per_s",
                                   "energy_total_ftlbf", "energy_elastic_ftlbf",
                                   "effort_lbf_s", "effort_total_lbf_s",
                                   "antenna_rot_x0_rad", "antenna_rot_y0_rad",
                                   "antenna_rot_z0_rad", "shuttle_rot_x0_rad",
                                   "shuttle_rot_y0_rad", "shuttle_rot_z0_rad"};
  // cmd_*: the command in force over [t_{k-1}, t_k]; force_*: the actuator output at t_k.
  for (const auto& a : s.actuators) cols.push_back("cmd_" + a.name + "_" + force_unit(a.dir));
  for (const auto& a : s.actuators) cols.push_back("force_" + a.name + "_" + force_unit(a.dir));
  const int nm = s.sc.plant.order == PlantOrder::Full ? std::min<int>(s.sc.plant.modes, s.fe.dof())
                                                      : s.sc.plant.modes;
  for (int r = 0; r < nm; ++r) cols.push_back("u" + std::to_string(r + 1));
  for (int r = 0; r < nm; ++r) cols.push_back("E_mode" + std::to_string(r + 1) + "_ftlbf");
  if (dofs_)
    for (const auto& nd : s.fe.structure.nodes)
      for (int d = 0; d < 6; ++d)
        cols.push_back("x_" + nd.name + "_" + dir_name(d) + "_" + unit_of_dir(d));
  csv_ = std::make_unique<CsvWriter>(dir_ + "/record.csv", cols);
}

void RecordComponent::add(long long k, const PlantOutput& o, const ActuatorStep* a) {
  const double dt = s_.sc.dt_s();
  if (a) {
    // Effort: the integral of the summed absolute commands (output units), Fig. 7b; `effort`
    // counts the vibration control's commands, `effort_total` the maneuver's too.
    // Both count the commands as applied (after saturation and failures).
    const Eigen::VectorXd applied = a->profile.Fc_applied.head(a->command.size());
    effort_ += (applied - (a->command - a->feedback)).cwiseAbs().sum() * dt;
    effort_total_ += applied.cwiseAbs().sum() * dt;
    last_cmd_ = a->command;
    last_force_ = a->force_end;
  }
  sha_.update(o.x);
  sha_.update(o.x_dot);
  peak_ = std::max(peak_, o.energy_total);
  if (rows_ > 0) energy_integral_ += 0.5 * (final_ + o.energy_total) * dt;  // trapezoid
  final_ = o.energy_total;
  final_elastic_ = o.energy_elastic;
  const Eigen::Vector3d rot = antenna_rotation(s_, o.x);
  rot_peak_ = rot_peak_.cwiseMax(rot.cwiseAbs());
  ++rows_;
  if (!csv_) return;
  const double t = k * dt;
  const int sh = 6 * s_.shuttle;
  row_.assign({double(k), t, s_.reference.theta(t), s_.reference.theta_dot(t), o.energy_total,
               o.energy_elastic, effort_, effort_total_, rot(0), rot(1), rot(2), o.x(sh + 3),
               o.x(sh + 4), o.x(sh + 5)});
  for (int i = 0; i < last_cmd_.size(); ++i) row_.push_back(last_cmd_(i));
  for (int i = 0; i < last_force_.size(); ++i) row_.push_back(last_force_(i));
  for (int r = 0; r < o.u.size(); ++r) row_.push_back(o.u(r));
  for (int r = 0; r < o.energy_mode.size(); ++r) row_.push_back(o.energy_mode(r));
  if (dofs_)
    for (int i = 0; i < o.x.size(); ++i) row_.push_back(o.x(i));
  csv_->row(row_);
}

nlohmann::json RecordComponent::finish(const nlohmann::json& failure, double wall_s,
                                       const nlohmann::json& extra) {
  const Scenario& sc = s_.sc;
  nlohmann::json j;
  j["scenario"] = sc.name;
  j["scenario_file"] = sc.source_path;
  j["steps"] = rows_ > 0 ? rows_ - 1 : 0;
  j["dt_s"] = sc.dt_s();
  j["wall_s"] = wall_s;
  j["final_energy"] = final_;
  j["final_energy_elastic"] = final_elastic_;
  j["peak_energy"] = peak_;
  j["energy_integral"] = energy_integral_;
  j["effort"] = effort_;
  j["effort_total"] = effort_total_;
  j["antenna_rotation_peak"] = {{"x0", rot_peak_(0)}, {"y0", rot_peak_(1)}, {"z0", rot_peak_(2)}};
  j["maneuver_s"] = sc.maneuver.enabled ? s_.command.duration() : 0.0;
  j["swaps"] = nlohmann::json::array();
  j["failure"] = failure;
  j["digest"] = sha_.hex();
  for (const auto& [k, v] : extra.items()) j[k] = v;
  if (!dir_.empty()) write_json(dir_ + "/summary.json", j);
  return j;
}

}  // namespace scole
