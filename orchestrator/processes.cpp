#include "processes.hpp"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <deque>
#include <iostream>
#include <map>

#include "dds/config.hpp"
#include "roster.hpp"

namespace scole::distributed {

namespace {

using namespace std::chrono_literals;
using lockstep::Inbox;

std::vector<double> vec(const Eigen::VectorXd& v) { return {v.data(), v.data() + v.size()}; }
Eigen::VectorXd vec(const std::vector<double>& v) {
  Eigen::VectorXd e(static_cast<Eigen::Index>(v.size()));
  for (size_t i = 0; i < v.size(); ++i) e(static_cast<Eigen::Index>(i)) = v[i];
  return e;
}
std::vector<double> rows(const Eigen::MatrixXd& m) {
  std::vector<double> v;
  v.reserve(static_cast<size_t>(m.size()));
  for (Eigen::Index i = 0; i < m.rows(); ++i)
    for (Eigen::Index j = 0; j < m.cols(); ++j) v.push_back(m(i, j));
  return v;
}
Eigen::MatrixXd rows(const std::vector<double>& v, size_t r, size_t c, const char* what) {
  if (v.size() != r * c)
    throw std::invalid_argument(std::string("design model ") + what + ": " +
                                std::to_string(v.size()) + " values, expected " +
                                std::to_string(r * c));
  Eigen::MatrixXd m(static_cast<Eigen::Index>(r), static_cast<Eigen::Index>(c));
  for (size_t i = 0; i < r; ++i)
    for (size_t j = 0; j < c; ++j)
      m(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j)) = v[i * c + j];
  return m;
}

// Shorter than the orchestrator's startup timeout (30 s), so that the component names the
// endpoint that did not match before the orchestrator gives up on it.
constexpr std::chrono::seconds kMatchTimeout{20};

void require(bool ok, const std::string& what) {
  if (!ok) throw std::runtime_error("discovery: " + what + " not matched in 20 s");
}

// Takes the swap list of the latest grant into `roster` when it changed since `version`;
// returns whether it did.
bool follow_swaps(const lockstep::Participant& ls, Roster& roster, int& version) {
  if (version == ls.swaps_version()) return false;
  version = ls.swaps_version();
  const auto& g = ls.last_grant();
  roster.set(g.swap_step, g.swap_from, g.swap_to);
  return true;
}

// Endpoints matched, durable inputs in: tell the orchestrator.
void ready(lockstep::Participant& ls) {
  require(ls.wait_matched(kMatchTimeout), "grant/status");
  ls.status(lockstep::Ready, -1, 0);
}

void finish(lockstep::Participant& ls, long long step, long long rejected) {
  ls.status(lockstep::Done, step, rejected);
  ls.await_finish();
}

int run_plant(const lockstep::ProcessOptions& o) {
  const Scenario sc = load_for_run(o.scenario_path, o.steps);
  const RunSetup s = make_setup(sc);
  lockstep::Participant ls(o);
  auto w_state = ls.dds().make_writer<dds::PlantStateSample>(lockstep::kTopicPlantState);
  auto w_design = ls.dds().make_writer<dds::DesignModelSampleData>(lockstep::kTopicDesign,
                                                                   {true});
  const int p = static_cast<int>(s.actuators.size());
  Inbox<dds::ActuatorForceSample> forces(
      ls.dds().make_reader<dds::ActuatorForceSample>(lockstep::kTopicActuatorForce), o.run_id,
      sc.steps - 1, [p](const dds::ActuatorForceSample& f) { return check_actuator_force(f, p); });
  w_design->write(to_sample(o.run_id, s.design));  // durable: a late controller gets it too
  require(w_state->wait_for_readers(2, kMatchTimeout), "plant_state (sensors, recorder)");
  require(w_design->wait_for_readers(1, kMatchTimeout), "design_model (controller)");
  require(forces.reader().wait_for_writers(1, kMatchTimeout), "actuator_force (actuators)");
  ready(ls);

  PlantComponent plant(s);
  long long k = 0;
  try {
    ls.await_grant(0);
    std::string bad = check_state(s, plant.output());
    if (!bad.empty()) {
      ls.status(lockstep::Failed, 0, forces.rejected(), bad);
      ls.await_finish();
      return 0;
    }
    w_state->write(to_sample(o.run_id, 0, plant.output()));
    k = ls.drive(forces, 0, sc.steps - 1, [&](long long j, const dds::ActuatorForceSample& f) {
      bad = plant.advance(from_sample(f));
      if (!bad.empty()) return false;
      w_state->write(to_sample(o.run_id, j + 1, plant.output()));
      return true;
    });
    if (!bad.empty()) {
      ls.status(lockstep::Failed, k + 1, forces.rejected(), bad);
      ls.await_finish();
      return 0;
    }
    finish(ls, k, forces.rejected());
  } catch (const lockstep::Finished&) {
  }
  return 0;
}

int run_sensors(const lockstep::ProcessOptions& o) {
  const Scenario sc = load_for_run(o.scenario_path, o.steps);
  const RunSetup s = make_setup(sc);
  lockstep::Participant ls(o);
  // Who reads what: the full measurement for every centralized controller, one topic per
  // actuator for the per-node ones. TRANSIENT_LOCAL: a controller that joins late (swapped
  // in, restarted) gets the step in flight.
  bool full = false;
  std::vector<int> node_acts;
  for (const auto& d : sc.controllers) {
    if (!d.per_node) full = true;
    else
      for (int a : d.actuators)
        if (std::find(node_acts.begin(), node_acts.end(), a) == node_acts.end()) node_acts.push_back(a);
  }
  std::sort(node_acts.begin(), node_acts.end());
  size_t full_readers = 0;
  std::map<int, size_t> node_readers;
  for (const auto& c : startup_instances(sc)) {
    if (c.per_node) ++node_readers[c.actuators[0]];
    else ++full_readers;
  }
  std::unique_ptr<dds::Writer<dds::MeasurementSample>> w_meas;
  if (full) w_meas = ls.dds().make_writer<dds::MeasurementSample>(lockstep::kTopicMeasurement, {true});
  struct Node {
    std::vector<int> channels;
    std::unique_ptr<dds::Writer<dds::MeasurementSample>> w;
  };
  std::vector<Node> nodes;
  for (int a : node_acts)
    nodes.push_back({node_channels(s.design, a),
                     ls.dds().make_writer<dds::MeasurementSample>(
                         lockstep::node_measurement_topic(sc.actuators[static_cast<size_t>(a)].name), {true})});
  const int dof = s.fe.dof();
  Inbox<dds::PlantStateSample> states(
      ls.dds().make_reader<dds::PlantStateSample>(lockstep::kTopicPlantState), o.run_id,
      sc.steps, [dof](const dds::PlantStateSample& x) { return check_plant_state(x, dof); });
  if (w_meas) require(w_meas->wait_for_readers(full_readers, kMatchTimeout), "measurement (controllers)");
  for (size_t i = 0; i < nodes.size(); ++i)
    require(nodes[i].w->wait_for_readers(node_readers[node_acts[i]], kMatchTimeout),
            "measurement of " + sc.actuators[static_cast<size_t>(node_acts[i])].name);
  require(states.reader().wait_for_writers(1, kMatchTimeout), "plant_state (plant)");
  ready(ls);

  SensorComponent sensors(s);
  long long k = 0;
  try {
    dds::MeasurementSample m, mn;
    m.run_id = mn.run_id = o.run_id;
    k = ls.drive(states, 0, sc.steps - 1, [&](long long j, const dds::PlantStateSample& x) {
      const Eigen::VectorXd y = sensors.measure(j, from_sample(x));
      m.step = mn.step = j;
      if (w_meas) {
        m.values = vec(y);
        w_meas->write(m);
      }
      for (const auto& n : nodes) {
        mn.values.resize(n.channels.size());
        for (size_t i = 0; i < n.channels.size(); ++i) mn.values[i] = y(n.channels[i]);
        n.w->write(mn);
      }
      return true;
    });
    finish(ls, k, states.rejected());
  } catch (const lockstep::Finished&) {
  }
  return 0;
}

// One controller instance (a whole controller or one node of a per-node one). It computes
// the command of every step it gets a measurement for; the roster (scenario + the grants'
// swap list) says whether that command drives the actuators (scole/command), is a shadow
// (scole/shadow_command, recorded only), or whether the instance has retired (exit).
int run_controller(const lockstep::ProcessOptions& o) {
  // No FE code here: the design model comes from the plant over DDS.
  const Scenario sc = load_for_run(o.scenario_path, o.steps);
  const ControllerInstance inst = find_instance(sc, o.name);
  Roster roster(sc);
  lockstep::Participant ls(o);
  auto w_cmd = ls.dds().make_writer<dds::CommandSample>(lockstep::kTopicCommand, {true});
  auto w_shadow = ls.dds().make_writer<dds::CommandSample>(lockstep::kTopicShadowCommand);
  auto r_design =
      ls.dds().make_reader<dds::DesignModelSampleData>(lockstep::kTopicDesign, {true});
  const std::string in_topic =
      inst.per_node ? lockstep::node_measurement_topic(sc.actuators[static_cast<size_t>(inst.actuators[0])].name)
                    : std::string(lockstep::kTopicMeasurement);
  auto r_meas = ls.dds().make_reader<dds::MeasurementSample>(in_topic, {true});
  require(w_cmd->wait_for_readers(1, kMatchTimeout), "command (actuators)");
  require(w_shadow->wait_for_readers(1, kMatchTimeout), "shadow_command (recorder)");
  require(r_meas->wait_for_writers(1, kMatchTimeout), in_topic + " (sensors)");
  require(r_design->wait_for_writers(1, kMatchTimeout), "design_model (plant)");
  std::vector<dds::DesignModelSampleData> got;
  const auto t0 = std::chrono::steady_clock::now();
  DesignModel design;
  bool have = false;
  while (!have) {
    got.clear();
    r_design->take(got, 100ms);
    for (const auto& d : got)
      if (d.run_id == o.run_id) {
        design = from_sample(d);
        have = true;
      }
    if (!have && std::chrono::steady_clock::now() - t0 > kMatchTimeout)
      throw std::runtime_error("no design model from the plant in 30 s");
  }
  InstanceLaw law = make_instance_law(design, sc, inst);
  const size_t ns = law.sensors.size(), p = inst.actuators.size();
  Inbox<dds::MeasurementSample> meas(std::move(r_meas), o.run_id, sc.steps - 1,
                                     [ns](const dds::MeasurementSample& m) {
                                       return check_values(m.values, ns, "measurement");
                                     });
  require(ls.wait_matched(kMatchTimeout), "grant/status");
  ls.status(lockstep::Ready, -1, 0, law.law->name());

  // Commands computed and not yet known to be final: a fallback swap can make this instance
  // active at a step it computed in shadow; those are then sent to the actuators.
  struct Computed {
    long long step;
    std::vector<double> values;
    bool sent_active;
  };
  std::deque<Computed> history;
  int version = 0;  // Participant::swaps_version() before any grant
  auto update_roster = [&]() {
    if (!follow_swaps(ls, roster, version)) return;
    dds::CommandSample c{o.run_id, o.name, 0, {}};
    for (auto& h : history)
      if (!h.sent_active && roster.active(inst.def, h.step)) {
        c.step = h.step;
        c.values = h.values;
        w_cmd->write(c);
        h.sent_active = true;
      }
  };

  long long k = -1, last_done = -1;
  try {
    dds::CommandSample c;
    c.run_id = o.run_id;
    c.controller = o.name;
    auto last_input = std::chrono::steady_clock::now();
    auto waiting_since = last_input;
    bool reported = false;
    for (;;) {
      update_roster();
      if (k < 0 && meas.first() >= 0) k = meas.first();
      if (k >= 0 && !meas.has(k) && meas.first() > k && !roster.active(inst.def, k))
        k = meas.first();  // a shadow that fell behind skips ahead; an active one never does
      if (k >= 0 && ls.granted() >= k && meas.has(k)) {
        if (k > 0 && roster.active(inst.def, k - 1) && !roster.active(inst.def, k) &&
            last_done == k - 1) {
          ls.status(lockstep::Done, k - 1, meas.rejected(), "retired at step " + std::to_string(k));
          return 0;  // swapped out: the new controller drives from step k
        }
        const dds::MeasurementSample m = meas.pop(k);
        const Eigen::VectorXd fb = law.law->command(k, vec(m.values));
        if (static_cast<size_t>(fb.size()) != p)
          throw std::logic_error("controller gave " + std::to_string(fb.size()) + " commands");
        c.step = k;
        c.values = vec(fb);
        const bool on = roster.active(inst.def, k);
        (on ? w_cmd : w_shadow)->write(c);
        history.push_back({k, c.values, on});
        if (history.size() > 512) history.pop_front();
        last_done = k;
        ++k;
        reported = false;
        waiting_since = last_input = std::chrono::steady_clock::now();
        if (k == sc.steps) break;
        continue;
      }
      const auto now = std::chrono::steady_clock::now();
      if (!reported && k >= 0 && ls.granted() >= k && now - waiting_since > lockstep::kWaitReport) {
        ls.status(lockstep::Waiting, k, meas.rejected(), "waiting for the input of step " + std::to_string(k));
        reported = true;
      }
      bool any;
      if (k < 0 || ls.granted() >= k) {
        // Step k is granted, so its roster is settled (a live swap always lands on a step not
        // granted yet); grants are read again only when the input is late (a fallback swap
        // comes while the chain is held).
        any = meas.poll(100ms);
        if (!any) ls.poll_grants(0ns);
      } else {
        const long long before = ls.granted();
        ls.poll_grants(100ms);
        any = ls.granted() != before;
      }
      if (any) last_input = std::chrono::steady_clock::now();
      else if (std::chrono::steady_clock::now() - last_input > std::chrono::duration<double>(o.give_up_s))
        throw std::runtime_error("no input for step " + std::to_string(k) + " in " +
                                 std::to_string(o.give_up_s) + " s");
    }
    finish(ls, k, meas.rejected());
  } catch (const lockstep::Finished&) {
  }
  return 0;
}

int run_maneuver(const lockstep::ProcessOptions& o) {
  const Scenario sc = load_for_run(o.scenario_path, o.steps);
  const RunSetup s = make_setup(sc);
  lockstep::Participant ls(o);
  auto w_man =
      ls.dds().make_writer<dds::ManeuverCommandSample>(lockstep::kTopicManeuverCommand);
  require(w_man->wait_for_readers(1, kMatchTimeout), "maneuver_command (actuators)");
  ready(ls);

  // No input but the grants: ManeuverCommand(k) for every granted k, zeros when the scenario
  // has no sampled maneuver (the actuators wait for it at every step all the same).
  long long k = 0;
  try {
    dds::ManeuverCommandSample m;
    m.run_id = o.run_id;
    for (; k < sc.steps; ++k) {
      if (ls.granted() < k) {
        // Waiting for the grant of k: done with k - 1 (the orchestrator's stall detection).
        const auto t0 = std::chrono::steady_clock::now();
        bool reported = false;
        while (ls.granted() < k) {
          ls.poll_grants(100ms);
          const auto waited = std::chrono::steady_clock::now() - t0;
          if (!reported && waited > lockstep::kWaitReport) {
            ls.status(lockstep::Waiting, k, 0, "waiting for the grant of step " + std::to_string(k));
            reported = true;
          }
          if (waited > std::chrono::duration<double>(o.give_up_s))
            throw std::runtime_error("no grant of step " + std::to_string(k) + " in " +
                                     std::to_string(o.give_up_s) + " s");
        }
      }
      m.step = k;
      m.values = vec(maneuver_command(s, k));
      w_man->write(m);
    }
    finish(ls, k, 0);
  } catch (const lockstep::Finished&) {
  }
  return 0;
}

// The feedback commands of the controller instances, kept by instance and step until used.
class CommandInbox {
 public:
  CommandInbox(std::unique_ptr<dds::Reader<dds::CommandSample>> r, const Scenario& sc,
               std::string run_id)
      : r_(std::move(r)), run_id_(std::move(run_id)), last_(sc.steps - 1) {
    for (auto& c : all_instances(sc)) sizes_[c.name] = c.actuators.size();
  }
  dds::Reader<dds::CommandSample>& reader() { return *r_; }
  bool poll(std::chrono::nanoseconds timeout) {
    buf_.clear();
    if (r_->take(buf_, timeout) == 0) return false;
    for (auto& c : buf_) {
      auto it = sizes_.find(c.controller);
      auto& q = pending_[c.controller];
      if (c.run_id != run_id_ || it == sizes_.end() || c.step < next_ || c.step > last_ ||
          q.count(c.step) || !check_values(c.values, it->second, "command").empty()) {
        ++rejected_;
        continue;
      }
      q.emplace(c.step, std::move(c));
    }
    return true;
  }
  bool has(const std::string& instance, long long k) const {
    auto it = pending_.find(instance);
    return it != pending_.end() && it->second.count(k);
  }
  const dds::CommandSample& get(const std::string& instance, long long k) const {
    return pending_.at(instance).at(k);
  }
  // Step k is used: it and everything before it is stale now.
  void consume(long long k) {
    for (auto& [name, q] : pending_) q.erase(q.begin(), q.upper_bound(k));
    next_ = k + 1;
  }
  long long rejected() const { return rejected_; }

 private:
  std::unique_ptr<dds::Reader<dds::CommandSample>> r_;
  std::string run_id_;
  long long last_;
  std::map<std::string, size_t> sizes_;
  std::map<std::string, std::map<long long, dds::CommandSample>> pending_;
  std::vector<dds::CommandSample> buf_;
  long long next_ = 0;
  long long rejected_ = 0;
};

int run_actuators(const lockstep::ProcessOptions& o) {
  const Scenario sc = load_for_run(o.scenario_path, o.steps);
  const RunSetup s = make_setup(sc);
  Roster roster(sc);
  lockstep::Participant ls(o);
  auto w_force = ls.dds().make_writer<dds::ActuatorForceSample>(lockstep::kTopicActuatorForce);
  const size_t p = s.actuators.size();
  CommandInbox cmds(ls.dds().make_reader<dds::CommandSample>(lockstep::kTopicCommand, {true}), sc,
                    o.run_id);
  Inbox<dds::ManeuverCommandSample> mans(
      ls.dds().make_reader<dds::ManeuverCommandSample>(lockstep::kTopicManeuverCommand),
      o.run_id, sc.steps - 1, [p](const dds::ManeuverCommandSample& m) {
        return check_values(m.values, p, "maneuver command");
      });
  require(w_force->wait_for_readers(2, kMatchTimeout), "actuator_force (plant, recorder)");
  require(cmds.reader().wait_for_writers(startup_instances(sc).size(), kMatchTimeout),
          "command (controllers)");
  require(mans.reader().wait_for_writers(1, kMatchTimeout), "maneuver_command (maneuver)");
  ready(ls);

  ActuatorComponent actuators(s);
  const auto instances = all_instances(sc);
  long long k = 0;
  try {
    int version = 0;  // Participant::swaps_version() before any grant
    Eigen::VectorXd fb(static_cast<Eigen::Index>(p));
    for (; k < sc.steps; ++k) {
      // Every active controller's command of step k, and the maneuver command.
      const std::string* missing = nullptr;
      ls.await_until(
          k,
          [&] {
            follow_swaps(ls, roster, version);
            missing = nullptr;
            for (const auto& c : instances)
              if (roster.active(c.def, k) && !cmds.has(c.name, k)) {
                missing = &c.name;
                break;
              }
            return !missing && mans.has(k);
          },
          [&](auto t) { return missing ? cmds.poll(t) : mans.poll(t); },
          [&] { return cmds.rejected() + mans.rejected(); },
          [&] { return missing ? " (command of " + *missing + ")" : std::string(" (maneuver command)"); });
      // Scatter each active instance's command to its actuators (a fixed order; no sums).
      fb.setZero();
      for (const auto& c : instances)
        if (roster.active(c.def, k)) scatter(c, cmds.get(c.name, k).values.data(), fb);
      cmds.consume(k);
      const Eigen::VectorXd man = vec(mans.pop(k).values);
      w_force->write(to_sample(o.run_id, actuators.step(k, man, fb)));
    }
    finish(ls, k, cmds.rejected() + mans.rejected());
  } catch (const lockstep::Finished&) {
  }
  return 0;
}

}  // namespace

dds::PlantStateSample to_sample(const std::string& run_id, long long k, const PlantOutput& o) {
  dds::PlantStateSample s;
  s.run_id = run_id;
  s.step = k;
  s.t_s = o.t_s;
  s.x = vec(o.x);
  s.x_dot = vec(o.x_dot);
  s.x_ddot = vec(o.x_ddot);
  s.u = vec(o.u);
  s.u_dot = vec(o.u_dot);
  s.energy_total = o.energy_total;
  s.energy_elastic = o.energy_elastic;
  s.energy_mode = vec(o.energy_mode);
  return s;
}

PlantOutput from_sample(const dds::PlantStateSample& s) {
  PlantOutput o;
  o.t_s = s.t_s;
  o.x = vec(s.x);
  o.x_dot = vec(s.x_dot);
  o.x_ddot = vec(s.x_ddot);
  o.u = vec(s.u);
  o.u_dot = vec(s.u_dot);
  o.energy_total = s.energy_total;
  o.energy_elastic = s.energy_elastic;
  o.energy_mode = vec(s.energy_mode);
  return o;
}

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
  const size_t nm = static_cast<size_t>(s.n_modes);
  if (s.sensor_dof.size() != ns || s.sensor_kind.size() != ns || s.actuator_dof.size() != p ||
      s.omega_rad_s.size() != nm || s.m_sensor_diag.size() != ns ||
      s.m_actuator_diag.size() != p)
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

std::string check_values(const std::vector<double>& v, std::size_t n, const char* what) {
  if (v.size() != n)
    return std::string(what) + ": " + std::to_string(v.size()) + " values, expected " +
           std::to_string(n);
  if (!lockstep::all_finite(v)) return std::string(what) + ": non-finite value";
  return "";
}

std::string check_plant_state(const dds::PlantStateSample& s, int dof) {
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

std::string check_actuator_force(const dds::ActuatorForceSample& s, int actuators) {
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

Scenario load_for_run(const std::string& path, long long steps) {
  Scenario sc = load_scenario(path);
  if (steps >= 0) sc.steps = steps;
  return sc;
}

int component_main(const std::string& component, int argc, char** argv) {
  lockstep::ProcessOptions o;
  try {
    o = lockstep::parse_process_options(component, argc, argv);
    dds::apply_config(o.dds_profile);
  } catch (const std::exception& e) {
    std::cerr << "scole-" << component << ": error: " << e.what() << "\n";
    return 2;
  }
  try {
    if (component == "plant") return run_plant(o);
    if (component == "sensors") return run_sensors(o);
    if (component == "controller") return run_controller(o);
    if (component == "maneuver") return run_maneuver(o);
    if (component == "actuators") return run_actuators(o);
    throw std::invalid_argument("unknown component " + component);
  } catch (const std::exception& e) {
    std::cerr << "scole-" << component << " (pid " << ::getpid() << "): failed: " << e.what()
              << "\n";
    return 1;
  }
}

}  // namespace scole::distributed
