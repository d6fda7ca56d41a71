#include "analysis/replay.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <memory>
#include <set>
#include <sstream>
#include <stdexcept>

#include "analysis/report.hpp"
#include "common/lockstep/node.hpp"
#include "nodes/actuators/actuators_node.hpp"
#include "nodes/controller/controller_node.hpp"
#include "nodes/maneuver/maneuver_node.hpp"
#include "nodes/plant/plant_samples.hpp"
#include "nodes/topics.hpp"
#include "record/hdf5_record.hpp"
#include "run/buses.hpp"
#include "run/grants.hpp"
#include "scenario/roster.hpp"
#include "scenario/scenario_edit.hpp"
#include "scenario/setup.hpp"

namespace scole::replay {

namespace fs = std::filesystem;

namespace {

[[noreturn]] void bad(const std::string& what) { throw std::invalid_argument(what); }

// What the record holds for a replay of the controllers: the scenario, the measurements of
// every step (rows x channels) and the feedback commands of every step (rows x actuators).
struct Recorded {
  std::string format;
  std::vector<std::string> files;
  std::string scenario_text, scenario_path;
  std::string y_where, fb_where;     // the file (and dataset) of each, for messages
  std::vector<std::string> fb_keys;  // the key of each actuator's column
  long long y_rows = 0, fb_rows = 0;
  int y_cols = 0, fb_cols = 0;
  std::vector<double> y, fb;  // row major
  // The actuators' outputs (record.csv force_*, record.h5 /force): row k + 1 is the force at
  // the end of step k. Read for --component actuators only.
  std::string force_where;
  std::vector<std::string> force_keys;
  long long force_rows = 0;
  int force_cols = 0;
  std::vector<double> force;
  nlohmann::json summary;  // summary.json beside the record, when there is one
};

std::string read_text(const std::string& path) {
  std::ifstream in(path);
  if (!in) bad(path + ": cannot open");
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Row r's step must be r: the record starts at step 0 and has every step in order.
void check_steps(const std::vector<double>& step, const std::string& where) {
  for (size_t r = 0; r < step.size(); ++r)
    if (step[r] != static_cast<double>(r))
      bad(where + ": row " + std::to_string(r + 1) + " has step " + std::to_string(step[r]) +
          ", expected " + std::to_string(r) +
          " (the record must start at step 0, every step in "
          "order)");
}

void read_csv(const std::string& dir, Recorded& r) {
  r.format = "csv";
  const std::string mp = dir + "/measurements.csv", cp = dir + "/commands.csv";
  for (const std::string& p : {mp, cp})
    if (!fs::is_regular_file(p))
      bad(p +
          ": missing (the replay needs measurements.csv and commands.csv; a record of "
          "--record hdf5 is replayed from record.h5)");
  r.files = {mp, cp};
  const report::Table m = report::read_table(mp, true);
  const report::Table c = report::read_table(cp, false);
  for (const auto* t : {&m, &c}) {
    const std::string& p = t == &m ? mp : cp;
    if (t->names.size() < 2 || t->names[0] != "step" || t->names[1] != "t_s")
      bad(p + ": expected the columns step, t_s first");
    if (t->rows == 0) bad(p + ": no rows");
    check_steps(t->cols[0], p + ": column step");
  }
  r.y_where = mp;
  r.fb_where = cp;
  r.y_rows = static_cast<long long>(m.rows);
  r.fb_rows = static_cast<long long>(c.rows);
  r.y_cols = static_cast<int>(m.names.size()) - 2;
  r.fb_cols = static_cast<int>(c.names.size()) - 2;
  r.y.resize(m.rows * static_cast<size_t>(r.y_cols));
  for (size_t i = 0; i < m.rows; ++i)
    for (int j = 0; j < r.y_cols; ++j)
      r.y[i * static_cast<size_t>(r.y_cols) + static_cast<size_t>(j)] = m.cols[2 + j][i];
  r.fb.resize(c.rows * static_cast<size_t>(r.fb_cols));
  for (size_t i = 0; i < c.rows; ++i)
    for (int j = 0; j < r.fb_cols; ++j)
      r.fb[i * static_cast<size_t>(r.fb_cols) + static_cast<size_t>(j)] = c.cols[2 + j][i];
  for (int j = 0; j < r.fb_cols; ++j) r.fb_keys.push_back(cp + ": column " + c.names[2 + j]);
}

void read_csv_forces(const std::string& dir, Recorded& r) {
  const std::string rp = dir + "/record.csv";
  if (!fs::is_regular_file(rp))
    bad(rp + ": missing (the actuators' replay compares its force_ columns)");
  r.files.push_back(rp);
  const report::Table t = report::read_table(rp, false);
  if (t.names.empty() || t.names[0] != "step") bad(rp + ": expected the column step first");
  check_steps(t.cols[0], rp + ": column step");
  r.force_where = rp;
  r.force_rows = static_cast<long long>(t.rows);
  std::vector<size_t> cols;
  for (size_t i = 0; i < t.names.size(); ++i)
    if (t.names[i].rfind("force_", 0) == 0) {
      cols.push_back(i);
      r.force_keys.push_back(rp + ": column " + t.names[i]);
    }
  r.force_cols = static_cast<int>(cols.size());
  r.force.resize(t.rows * cols.size());
  for (size_t i = 0; i < t.rows; ++i)
    for (size_t j = 0; j < cols.size(); ++j) r.force[i * cols.size() + j] = t.cols[cols[j]][i];
}

void read_hdf5_forces(const std::string& path, Recorded& r) {
  const Hdf5Reader h(path);
  const Hdf5Reader::Data step = h.read("/step");
  check_steps(step.values, path + ": dataset /step");
  Hdf5Reader::Data d = h.read("/force");
  r.force_where = path + ": dataset /force";
  if (d.rows != step.rows)
    bad(r.force_where + ": " + std::to_string(d.rows) + " rows, /step has " +
        std::to_string(step.rows));
  r.force_rows = d.rows;
  r.force_cols = static_cast<int>(d.columns);
  r.force = std::move(d.values);
  const std::vector<std::string> names = h.attributes("/force", "columns");
  for (int j = 0; j < r.force_cols; ++j)
    r.force_keys.push_back(r.force_where + " column " +
                           (static_cast<size_t>(j) < names.size() ? names[static_cast<size_t>(j)]
                                                                  : std::to_string(j)));
}

void read_hdf5(const std::string& path, Recorded& r) {
  r.format = "hdf5";
  r.files = {path};
  if (!fs::is_regular_file(path)) bad(path + ": missing");
  const Hdf5Reader h(path);
  const auto text = h.attribute("/", "scenario_text");
  if (!text || text->empty()) bad(path + ": attribute scenario_text of / is missing");
  r.scenario_text = *text;
  r.scenario_path = h.attribute("/", "scenario_file").value_or(path);
  auto table = [&](const std::string& group, const std::string& name, long long& rows, int& cols,
                   std::vector<double>& v, std::string& where) {
    const Hdf5Reader::Data step = h.read(group + "/step");
    where = path + ": dataset " + group + "/" + name;
    if (step.rows == 0) bad(where + ": no rows");
    check_steps(step.values, path + ": dataset " + group + "/step");
    Hdf5Reader::Data d = h.read(group + "/" + name);
    if (d.rows != step.rows)
      bad(where + ": " + std::to_string(d.rows) + " rows, " + group + "/step has " +
          std::to_string(step.rows));
    rows = d.rows;
    cols = static_cast<int>(d.columns);
    v = std::move(d.values);
  };
  table("/measurement", "y", r.y_rows, r.y_cols, r.y, r.y_where);
  table("/command", "feedback", r.fb_rows, r.fb_cols, r.fb, r.fb_where);
  std::vector<std::string> names = h.attributes("/command/feedback", "columns");
  for (int j = 0; j < r.fb_cols; ++j)
    r.fb_keys.push_back(r.fb_where + " column " +
                        (static_cast<size_t>(j) < names.size() ? names[static_cast<size_t>(j)]
                                                               : std::to_string(j)));
}

Recorded read_record(const Options& o) {
  const fs::path p(o.record);
  if (!fs::exists(p))
    bad(o.record + ": no such record (a run's directory, record.h5 or a CSV in it)");
  const fs::path dir = fs::is_directory(p) ? p : p.parent_path();
  std::string format = o.format;
  if (format.empty()) {
    if (!fs::is_directory(p))
      format = p.extension() == ".h5" ? "hdf5" : "csv";
    else
      format =
          fs::exists(dir / "measurements.csv") || !fs::exists(dir / "record.h5") ? "csv" : "hdf5";
  }
  if (format != "csv" && format != "hdf5") bad("--format " + format + ": expected csv or hdf5");
  Recorded r;
  const std::string h5 = fs::is_directory(p) ? (dir / "record.h5").string() : p.string();
  if (format == "csv") {
    read_csv(dir.string(), r);
    if (o.component == "actuators") read_csv_forces(dir.string(), r);
  } else {
    read_hdf5(h5, r);
    if (o.component == "actuators") read_hdf5_forces(h5, r);
  }
  const fs::path summary = dir / "summary.json";
  if (fs::is_regular_file(summary)) {
    try {
      std::ifstream in(summary);
      r.summary = nlohmann::json::parse(in);
    } catch (const std::exception& e) {
      bad(summary.string() + ": " + e.what());
    }
  }
  if (!o.scenario.empty()) {
    r.scenario_path = resolve_scenario(o.scenario);
    r.scenario_text = read_text(r.scenario_path);
  } else if (r.scenario_text.empty()) {
    // A CSV record: the scenario file summary.json names, else scenario.toml beside it (a
    // sweep's case).
    if (r.summary.is_object() && r.summary.contains("scenario_file") &&
        r.summary["scenario_file"].is_string() &&
        fs::is_regular_file(r.summary["scenario_file"].get<std::string>())) {
      r.scenario_path = r.summary["scenario_file"].get<std::string>();
    } else if (fs::is_regular_file(dir / "scenario.toml")) {
      r.scenario_path = (dir / "scenario.toml").string();
    } else {
      bad(summary.string() +
          ": key scenario_file: no scenario file to replay with (give it with "
          "--scenario)");
    }
    r.scenario_text = read_text(r.scenario_path);
  }
  return r;
}

// The replayed commands, by instance and step.
class Commands {
 public:
  explicit Commands(std::unique_ptr<dds::Reader<dds::CommandSample>> r) : r_(std::move(r)) {}
  void drain(const std::string& run_id) {
    buf_.clear();
    r_->take(buf_, std::chrono::nanoseconds(0));
    for (auto& c : buf_) {
      if (c.run_id == run_id) got_[c.controller][c.step] = c.values;
      r_->give_back(std::move(c));
    }
  }
  const std::vector<double>* find(const std::string& inst, long long k) const {
    auto i = got_.find(inst);
    if (i == got_.end()) return nullptr;
    auto j = i->second.find(k);
    return j == i->second.end() ? nullptr : &j->second;
  }
  void drop_before(long long k) {
    for (auto& [n, m] : got_) m.erase(m.begin(), m.lower_bound(k));
  }

 private:
  std::unique_ptr<dds::Reader<dds::CommandSample>> r_;
  std::vector<dds::CommandSample> buf_;
  std::map<std::string, std::map<long long, std::vector<double>>> got_;
};

const char* unit_of(int dir) { return dir < 3 ? "lbf" : "ft lbf"; }

// Pumps every runner not finished until none makes progress: one step of the chain (the
// nodes compute whatever is granted and in).
template <class Runners>
void pump_all(Runners& runners) {
  for (bool any = true; any;) {
    any = false;
    for (auto& r : runners)
      if (r->phase() != lockstep::Runner::Phase::Finished)
        any = r->pump(std::chrono::nanoseconds(0)) || any;
  }
}

// The actuators node alone: the recorded commands of the controllers active at each step (one
// sample per instance, as the controllers wrote them) and the maneuver node's commands (a
// function of the scenario alone) in; the force at the end of each step compared with the
// record's.
// The options every replayed node starts from: an in-process bus of its own, the record's
// scenario, the run's steps.
lockstep::ProcessOptions replay_options(const Recorded& rec, const Scenario& sc) {
  return inprocess_options(rec.scenario_path, sc.name + "-replay", sc.steps);
}

Result replay_actuators(const Recorded& rec, const Scenario& sc, const RunSetup& setup,
                        const Roster& roster) {
  const int p = static_cast<int>(setup.actuators.size());
  if (rec.force_cols != p)
    bad(rec.force_where + ": " + std::to_string(rec.force_cols) +
        " actuator force columns; the scenario " + sc.name + " has " + std::to_string(p));
  lockstep::ProcessOptions base = replay_options(rec, sc);
  const std::shared_ptr<const RunSetup> shared(&setup, [](const RunSetup*) {});
  auto bus = dds::make_participant(dds::Vendor::InProcess, base.domain);
  auto status = bus->make_reader<dds::StatusSample>(lockstep::kTopicStatus, {true});
  distributed::Grants grants(bus->make_writer<dds::StepGrantSample>(lockstep::kTopicGrant, {true}),
                             base.run_id, sc.dt_ns, sc.steps - 1, sc.steps);
  grants.set_swaps(roster);
  // The actuators wait for a writer per controller instance started with the run, and write
  // to the plant and, in batches, to the recorder.
  const std::vector<ControllerInstance> insts = all_instances(sc);
  std::vector<std::unique_ptr<dds::Writer<dds::CommandSample>>> cmd;
  for (size_t i = 0; i < startup_instances(sc).size(); ++i)
    cmd.push_back(bus->make_writer<dds::CommandSample>(scole::kTopicCommand, {true}));
  auto forces = bus->make_reader<dds::ActuatorForceSample>(scole::kTopicActuatorForce);
  auto recorded = bus->make_reader<dds::RecordBatchSample>(scole::kTopicRecordActuatorForce);
  auto context = [&](const std::string& c) {
    lockstep::ProcessOptions po = base;
    po.component = po.name = c;
    return std::make_unique<lockstep::NodeContext>(po);
  };
  auto man_ctx = context("maneuver"), act_ctx = context("actuators");
  ManeuverNode maneuver(*man_ctx, shared);
  ActuatorsNode actuators(*act_ctx, shared);
  lockstep::Runner man_run(maneuver), act_run(actuators);
  std::vector<lockstep::Runner*> runners = {&man_run, &act_run};
  for (auto* r : runners) r->start(std::chrono::nanoseconds(0));
  grants.write();

  Result res;
  res.format = rec.format;
  res.files = rec.files;
  res.scenario = sc.name;
  res.controllers = {"actuators"};
  res.channels = static_cast<std::size_t>(p);
  // Step k needs the commands of step k (recorded up to fb_rows - 1) and its force is row k + 1.
  const long long n = std::min(rec.fb_rows, rec.force_rows - 1);
  std::map<long long, std::vector<double>> got;
  std::vector<dds::ActuatorForceSample> buf;
  dds::CommandSample c;
  c.run_id = base.run_id;
  for (long long k = 0; k < n; ++k) {
    const double* fb = rec.fb.data() + k * rec.fb_cols;
    for (const auto& i : insts) {
      if (!roster.active(i.def, k)) continue;
      c.controller = i.name;
      c.step = k;
      c.values.clear();
      for (int a : i.actuators) c.values.push_back(fb[a]);
      cmd.front()->write(c);
    }
    pump_all(runners);
    buf.clear();
    forces->take(buf, std::chrono::nanoseconds(0));
    for (auto& f : buf)
      if (f.run_id == base.run_id) got[f.step] = f.force_end;
    auto it = got.find(k);
    if (it == got.end() || it->second.size() != static_cast<size_t>(p))
      throw std::runtime_error("replay: the actuators gave no force for step " + std::to_string(k));
    ++res.steps;
    const double* r = rec.force.data() + (k + 1) * rec.force_cols;
    for (int a = 0; a < p; ++a) {
      const double v = it->second[static_cast<size_t>(a)];
      if (!(r[a] == v) || std::signbit(r[a]) != std::signbit(v)) {
        res.identical = false;
        res.step = k;
        const auto& act = setup.actuators[static_cast<size_t>(a)];
        res.channel = "force of " + act.name + " (" + unit_of(act.dir) + ")";
        res.key = rec.force_keys[static_cast<size_t>(a)];
        res.recorded = r[a];
        res.replayed = v;
        return res;
      }
    }
    got.erase(got.begin(), got.upper_bound(k));
  }
  grants.finish();
  pump_all(runners);
  return res;
}

}  // namespace

nlohmann::json Result::json() const {
  nlohmann::json j = {{"format", format},           {"files", files}, {"scenario", scenario},
                      {"controllers", controllers}, {"steps", steps}, {"channels", channels},
                      {"identical", identical}};
  if (!identical)
    j["first_difference"] = {{"step", step},
                             {"channel", channel},
                             {"key", key},
                             {"recorded", recorded},
                             {"replayed", replayed}};
  return j;
}

Result run(const Options& o) {
  if (o.component != "controller" && o.component != "actuators")
    bad("--component " + o.component + ": expected controller or actuators");
  if (o.component == "actuators" && !o.controller.empty())
    bad("--controller " + o.controller + ": only with --component controller");
  Recorded rec = read_record(o);
  std::string text = rec.scenario_text;
  for (const std::string& kv : o.set) {
    const auto eq = kv.find('=');
    if (eq == std::string::npos || eq == 0) bad("--set " + kv + ": expected KEY=VALUE");
    text = set_scenario_key(text, kv.substr(0, eq), kv.substr(eq + 1), "--set " + kv);
  }
  Scenario sc = parse_scenario(text, rec.scenario_path);
  sc.text = text;
  sc.steps = rec.y_rows;
  const RunSetup setup = make_setup(sc);
  const int ns = static_cast<int>(setup.sensors.size());
  const int p = static_cast<int>(setup.actuators.size());
  if (rec.y_cols != ns)
    bad(rec.y_where + ": " + std::to_string(rec.y_cols) + " sensor channels; the scenario " +
        sc.name + " has " + std::to_string(ns));
  if (rec.fb_cols != p)
    bad(rec.fb_where + ": " + std::to_string(rec.fb_cols) + " actuator channels; the scenario " +
        sc.name + " has " + std::to_string(p));

  // The controllers replayed and the swaps they follow.
  Roster roster(sc);
  if (rec.summary.is_object() && rec.summary.contains("swaps") && rec.summary["swaps"].is_array())
    for (const auto& w : rec.summary["swaps"]) {
      SwapEntry e;
      e.step = w.value("step", 0LL);
      e.from = w.value("from", std::string());
      e.to = w.value("to", std::string());
      e.how = w.value("how", std::string("live"));
      if (e.how == "scheduled") continue;  // in the scenario already
      if (roster.check(e).empty()) roster.add(e);
    }
  if (o.component == "actuators") return replay_actuators(rec, sc, setup, roster);
  std::vector<int> defs;
  if (o.controller.empty()) {
    defs = roster.ever_active();
  } else {
    const int d = controller_index(sc, o.controller);
    if (d < 0) {
      std::string names;
      for (const auto& c : sc.controllers) names += (names.empty() ? "" : ", ") + c.name;
      bad("--controller " + o.controller + ": not a controller of " + rec.scenario_path +
          " (it has: " + names + ")");
    }
    defs = {d};
  }
  std::vector<ControllerInstance> insts;
  for (int d : defs) {
    if (is_external(sc.controllers[static_cast<size_t>(d)]))
      bad(rec.scenario_path + ": controller '" + sc.controllers[static_cast<size_t>(d)].name +
          "' is external: its law runs outside the project and cannot be replayed in process");
    for (auto& i : instances_of(sc, d)) insts.push_back(i);
  }
  check_controllers(sc, setup.design);

  // The bus: every endpoint before any node starts, so that every match holds at once.
  lockstep::ProcessOptions base = replay_options(rec, sc);
  base.component = "controller";
  auto bus = dds::make_participant(dds::Vendor::InProcess, base.domain);
  auto status = bus->make_reader<dds::StatusSample>(lockstep::kTopicStatus, {true});
  auto design = bus->make_writer<dds::DesignModelSampleData>(scole::kTopicDesign, {true});
  distributed::Grants grants(bus->make_writer<dds::StepGrantSample>(lockstep::kTopicGrant, {true}),
                             base.run_id, sc.dt_ns, sc.steps - 1, sc.steps);
  grants.set_swaps(roster);
  Commands active(bus->make_reader<dds::CommandSample>(scole::kTopicCommand, {true}));
  Commands shadow(bus->make_reader<dds::CommandSample>(scole::kTopicShadowCommand, {false}));
  // The measurement every instance reads (all channels), and the channels some replayed
  // instance reads: those must have been measured; the others go out as NaN, read by none.
  std::vector<bool> read(static_cast<size_t>(ns), false);
  for (const auto& i : insts)
    if (i.per_node) {
      for (int c : node_channels(setup.design, i.actuators[0])) read[static_cast<size_t>(c)] = true;
    } else {
      read.assign(read.size(), true);
    }
  auto meas = bus->make_writer<dds::MeasurementSample>(scole::kTopicMeasurement, {true});
  std::vector<std::unique_ptr<lockstep::NodeContext>> contexts;
  std::vector<std::unique_ptr<ControllerNode>> nodes;
  for (const auto& i : insts) {
    lockstep::ProcessOptions po = base;
    po.name = i.name;
    contexts.push_back(std::make_unique<lockstep::NodeContext>(po));
    nodes.push_back(std::make_unique<ControllerNode>(*contexts.back(), sc));
  }
  design->write(to_sample(base.run_id, setup.design));
  std::vector<std::unique_ptr<lockstep::Runner>> runners;
  for (auto& n : nodes) runners.push_back(std::make_unique<lockstep::Runner>(*n));
  for (auto& r : runners) r->start(std::chrono::nanoseconds(0));
  grants.write();

  Result res;
  res.format = rec.format;
  res.files = rec.files;
  res.scenario = sc.name;
  for (const auto& i : insts) res.controllers.push_back(i.name);
  // The actuators compared: every one (the recorded controllers; 0 where none drives), or the
  // named controller's.
  std::vector<bool> compared(static_cast<size_t>(p), o.controller.empty());
  for (const auto& i : insts)
    for (int a : i.actuators) compared[static_cast<size_t>(a)] = true;
  for (bool c : compared) res.channels += c ? 1 : 0;

  const long long n_cmp = std::min(rec.y_rows, rec.fb_rows);
  dds::MeasurementSample m;
  m.run_id = base.run_id;
  Eigen::VectorXd fb(p);
  for (long long k = 0; k < rec.y_rows; ++k) {
    const double* y = rec.y.data() + k * rec.y_cols;
    m.step = k;
    m.values.assign(static_cast<size_t>(ns), std::numeric_limits<double>::quiet_NaN());
    for (int c = 0; c < ns; ++c) {
      if (!read[static_cast<size_t>(c)]) continue;
      const double v = y[c];
      if (!std::isfinite(v))
        bad(rec.y_where + ": channel " + setup.sensors[static_cast<size_t>(c)].name + " at step " +
            std::to_string(k) +
            " was not measured in the recorded run (no controller of it read the channel); " +
            "the replayed controller reads it");
      m.values[static_cast<size_t>(c)] = v;
    }
    meas->write(m);
    pump_all(runners);
    active.drain(base.run_id);
    shadow.drain(base.run_id);
    if (k >= n_cmp) continue;
    // The replayed feedback of step k, scattered as the actuators scatter it.
    fb.setZero();
    for (const auto& i : insts) {
      if (o.controller.empty() && !roster.active(i.def, k)) continue;
      const std::vector<double>* v = active.find(i.name, k);
      if (!v) v = shadow.find(i.name, k);
      if (!v || v->size() != i.actuators.size())
        throw std::runtime_error("replay: controller instance " + i.name +
                                 " gave no command for step " + std::to_string(k));
      scatter(i, v->data(), fb);
    }
    active.drop_before(k + 1);
    shadow.drop_before(k + 1);
    ++res.steps;
    const double* r = rec.fb.data() + k * rec.fb_cols;
    for (int a = 0; a < p; ++a) {
      if (!compared[static_cast<size_t>(a)]) continue;
      // Bit for bit: the same code on the same doubles gives the same doubles.
      if (!(r[a] == fb(a)) || std::signbit(r[a]) != std::signbit(fb(a))) {
        res.identical = false;
        res.step = k;
        const auto& act = setup.actuators[static_cast<size_t>(a)];
        res.channel = act.name + " (" + unit_of(act.dir) + ")";
        res.key = rec.fb_keys[static_cast<size_t>(a)];
        res.recorded = r[a];
        res.replayed = fb(a);
        return res;
      }
    }
  }
  grants.finish();
  pump_all(runners);
  return res;
}

}  // namespace scole::replay
