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
#include "nodes/components.hpp"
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

// The options every replayed node starts from: an in-process bus of its own, the record's
// scenario, the run's steps.
lockstep::ProcessOptions replay_options(const Recorded& rec, const Scenario& sc) {
  return inprocess_options(rec.scenario_path, sc.name + "-replay", sc.steps);
}

// Bit for bit: the same code on the same doubles gives the same doubles (a zero's sign too).
bool differs(double recorded, double replayed) {
  return !(recorded == replayed) || std::signbit(recorded) != std::signbit(replayed);
}

// Notes the first difference in `res`.
void first_difference(Result& res, long long k, std::string channel, std::string key,
                      double recorded, double replayed) {
  res.identical = false;
  res.step = k;
  res.channel = std::move(channel);
  res.key = std::move(key);
  res.recorded = recorded;
  res.replayed = replayed;
}

// A node of the table's kind on the replay's bus, with its runner.
struct Replayed {
  Replayed(const lockstep::ProcessOptions& base, const std::string& kind, const std::string& name,
           std::shared_ptr<const RunSetup> setup) {
    lockstep::ProcessOptions po = base;
    po.component = kind;
    po.name = name;
    ctx = std::make_unique<lockstep::NodeContext>(po);
    node = component_kind(kind).make({*ctx, std::move(setup)});
    runner = std::make_unique<lockstep::Runner>(*node);
  }
  std::unique_ptr<lockstep::NodeContext> ctx;
  std::unique_ptr<lockstep::Node> node;
  std::unique_ptr<lockstep::Runner> runner;
};

// The replay's bus: the grants of the record's steps, with its swaps, and the status reader.
struct ReplayBus {
  ReplayBus(const lockstep::ProcessOptions& base, const Scenario& sc, const Roster& roster)
      : bus(dds::make_participant(dds::Vendor::InProcess, base.domain)),
        status(bus->make_reader<dds::StatusSample>(lockstep::kTopicStatus, {true})),
        grants(bus->make_writer<dds::StepGrantSample>(lockstep::kTopicGrant, {true}), base.run_id,
               sc.dt_ns, sc.steps - 1, sc.steps, base.key) {
    grants.set_swaps(roster);
  }
  std::unique_ptr<dds::Participant> bus;
  std::unique_ptr<dds::Reader<dds::StatusSample>> status;
  distributed::Grants grants;
};

Result result_of(const Recorded& rec, const Scenario& sc) {
  Result res;
  res.format = rec.format;
  res.files = rec.files;
  res.scenario = sc.name;
  return res;
}

// The actuators node alone: the recorded commands of the controllers active at each step (one
// sample per instance, as the controllers wrote them) and the maneuver node's commands (a
// function of the scenario alone) in; the force at the end of each step compared with the
// record's.
class ActuatorsReplay {
 public:
  ActuatorsReplay(const Recorded& rec, const Scenario& sc, const RunSetup& setup,
                  const Roster& roster)
      : rec_(rec),
        setup_(setup),
        roster_(roster),
        base_(replay_options(rec, sc)),
        bus_(base_, sc, roster),
        insts_(all_instances(sc)),
        forces_(bus_.bus->make_reader<dds::ActuatorForceSample>(scole::kTopicActuatorForce)),
        recorded_(bus_.bus->make_reader<dds::RecordBatchSample>(scole::kTopicRecordActuatorForce)) {
    // The actuators wait for a writer per controller instance started with the run, and write
    // to the plant and, in batches, to the recorder.
    for (size_t i = 0; i < startup_instances(sc).size(); ++i)
      cmd_.push_back(bus_.bus->make_writer<dds::CommandSample>(scole::kTopicCommand, {true}));
    const std::shared_ptr<const RunSetup> shared(&setup, [](const RunSetup*) {});
    nodes_.push_back(std::make_unique<Replayed>(base_, "maneuver", "maneuver", shared));
    nodes_.push_back(std::make_unique<Replayed>(base_, "actuators", "actuators", shared));
    for (auto& n : nodes_) runners_.push_back(n->runner.get());
    for (auto* r : runners_) r->start(std::chrono::nanoseconds(0));
    bus_.grants.write();
  }

  Result run(const Scenario& sc) {
    const int p = static_cast<int>(setup_.actuators.size());
    Result res = result_of(rec_, sc);
    res.controllers = {"actuators"};
    res.channels = static_cast<std::size_t>(p);
    // Step k needs the commands of step k (recorded up to fb_rows - 1) and its force is row
    // k + 1.
    const long long n = std::min(rec_.fb_rows, rec_.force_rows - 1);
    for (long long k = 0; k < n; ++k) {
      const std::vector<double>& force = step(k);
      ++res.steps;
      const double* r = rec_.force.data() + (k + 1) * rec_.force_cols;
      for (int a = 0; a < p; ++a) {
        const double v = force[static_cast<size_t>(a)];
        if (!differs(r[a], v)) continue;
        const auto& act = setup_.actuators[static_cast<size_t>(a)];
        first_difference(res, k, "force of " + act.name + " (" + unit_of(act.dir) + ")",
                         rec_.force_keys[static_cast<size_t>(a)], r[a], v);
        return res;
      }
      got_.erase(got_.begin(), got_.upper_bound(k));
    }
    bus_.grants.finish();
    pump_all(runners_);
    return res;
  }

 private:
  // Writes the recorded commands of step k and returns the force the actuators gave for it.
  const std::vector<double>& step(long long k) {
    const double* fb = rec_.fb.data() + k * rec_.fb_cols;
    c_.run_id = base_.run_id;
    for (const auto& i : insts_) {
      if (!roster_.active(i.def, k)) continue;
      c_.controller = i.name;
      c_.step = k;
      c_.values.clear();
      for (int a : i.actuators) c_.values.push_back(fb[a]);
      cmd_.front()->write(c_);
    }
    pump_all(runners_);
    buf_.clear();
    forces_->take(buf_, std::chrono::nanoseconds(0));
    for (auto& f : buf_)
      if (f.run_id == base_.run_id) got_[f.step] = f.force_end;
    auto it = got_.find(k);
    if (it == got_.end() || it->second.size() != setup_.actuators.size())
      throw std::runtime_error("replay: the actuators gave no force for step " + std::to_string(k));
    return it->second;
  }

  const Recorded& rec_;
  const RunSetup& setup_;
  const Roster& roster_;
  lockstep::ProcessOptions base_;
  ReplayBus bus_;
  const std::vector<ControllerInstance> insts_;
  std::vector<std::unique_ptr<dds::Writer<dds::CommandSample>>> cmd_;
  std::unique_ptr<dds::Reader<dds::ActuatorForceSample>> forces_;
  std::unique_ptr<dds::Reader<dds::RecordBatchSample>> recorded_;
  std::vector<std::unique_ptr<Replayed>> nodes_;
  std::vector<lockstep::Runner*> runners_;
  std::map<long long, std::vector<double>> got_;
  std::vector<dds::ActuatorForceSample> buf_;
  dds::CommandSample c_;
};

// The controllers alone: the recorded measurement of each step in (the design model from the
// setup, as the plant would publish it), the commands out, active or shadow; the feedback of
// each step, scattered as the actuators scatter it, compared with the record's.
class ControllersReplay {
 public:
  ControllersReplay(const Recorded& rec, const Scenario& sc, const RunSetup& setup,
                    const Roster& roster, std::vector<ControllerInstance> insts)
      : rec_(rec),
        setup_(setup),
        roster_(roster),
        insts_(std::move(insts)),
        base_(replay_options(rec, sc)),
        bus_(base_, sc, roster),
        design_(bus_.bus->make_writer<dds::DesignModelSampleData>(scole::kTopicDesign, {true})),
        active_(bus_.bus->make_reader<dds::CommandSample>(scole::kTopicCommand, {true})),
        shadow_(bus_.bus->make_reader<dds::CommandSample>(scole::kTopicShadowCommand, {false})),
        read_(channels_read()),
        meas_(bus_.bus->make_writer<dds::MeasurementSample>(scole::kTopicMeasurement, {true})) {
    // The bus: every endpoint before any node starts, so that every match holds at once.
    const std::shared_ptr<const RunSetup> shared(&setup, [](const RunSetup*) {});
    const std::string& kind = instance_kind().name;
    for (const auto& i : insts_)
      nodes_.push_back(std::make_unique<Replayed>(base_, kind, i.name, shared));
    design_->write(to_sample(base_.run_id, setup_.design));
    for (auto& n : nodes_) runners_.push_back(n->runner.get());
    for (auto* r : runners_) r->start(std::chrono::nanoseconds(0));
    bus_.grants.write();
  }

  // every_controller: the record's controllers replayed (each active one compared at its
  // steps), not one named controller (compared at every step).
  Result run(const Scenario& sc, bool every_controller) {
    const int p = static_cast<int>(setup_.actuators.size());
    Result res = result_of(rec_, sc);
    for (const auto& i : insts_) res.controllers.push_back(i.name);
    // The actuators compared: every one (the recorded controllers; 0 where none drives), or
    // the named controller's.
    std::vector<bool> compared(static_cast<size_t>(p), every_controller);
    for (const auto& i : insts_)
      for (int a : i.actuators) compared[static_cast<size_t>(a)] = true;
    for (bool c : compared) res.channels += c ? 1 : 0;
    const long long n_cmp = std::min(rec_.y_rows, rec_.fb_rows);
    Eigen::VectorXd fb(p);
    for (long long k = 0; k < rec_.y_rows; ++k) {
      step(k);
      if (k >= n_cmp) continue;
      feedback(k, every_controller, fb);
      ++res.steps;
      const double* r = rec_.fb.data() + k * rec_.fb_cols;
      for (int a = 0; a < p; ++a) {
        if (!compared[static_cast<size_t>(a)] || !differs(r[a], fb(a))) continue;
        const auto& act = setup_.actuators[static_cast<size_t>(a)];
        first_difference(res, k, act.name + " (" + unit_of(act.dir) + ")",
                         rec_.fb_keys[static_cast<size_t>(a)], r[a], fb(a));
        return res;
      }
    }
    bus_.grants.finish();
    pump_all(runners_);
    return res;
  }

 private:
  // The measurement every instance reads (all channels), and the channels some replayed
  // instance reads: those must have been measured; the others go out as NaN, read by none.
  std::vector<bool> channels_read() const {
    std::vector<bool> read(setup_.sensors.size(), false);
    for (const auto& i : insts_)
      if (i.per_node) {
        for (int c : node_channels(setup_.design, i.actuators[0]))
          read[static_cast<size_t>(c)] = true;
      } else {
        read.assign(read.size(), true);
      }
    return read;
  }

  // Writes the recorded measurement of step k and takes the commands computed from it.
  void step(long long k) {
    const int ns = static_cast<int>(setup_.sensors.size());
    const double* y = rec_.y.data() + k * rec_.y_cols;
    m_.run_id = base_.run_id;
    m_.step = k;
    m_.values.assign(static_cast<size_t>(ns), std::numeric_limits<double>::quiet_NaN());
    for (int c = 0; c < ns; ++c) {
      if (!read_[static_cast<size_t>(c)]) continue;
      const double v = y[c];
      if (!std::isfinite(v))
        bad(rec_.y_where + ": channel " + setup_.sensors[static_cast<size_t>(c)].name +
            " at step " + std::to_string(k) +
            " was not measured in the recorded run (no controller of it read the channel); " +
            "the replayed controller reads it");
      m_.values[static_cast<size_t>(c)] = v;
    }
    meas_->write(m_);
    pump_all(runners_);
    active_.drain(base_.run_id);
    shadow_.drain(base_.run_id);
  }

  // The replayed feedback of step k, scattered as the actuators scatter it.
  void feedback(long long k, bool every_controller, Eigen::VectorXd& fb) {
    fb.setZero();
    for (const auto& i : insts_) {
      if (every_controller && !roster_.active(i.def, k)) continue;
      const std::vector<double>* v = active_.find(i.name, k);
      if (!v) v = shadow_.find(i.name, k);
      if (!v || v->size() != i.actuators.size())
        throw std::runtime_error("replay: controller instance " + i.name +
                                 " gave no command for step " + std::to_string(k));
      scatter(i, v->data(), fb);
    }
    active_.drop_before(k + 1);
    shadow_.drop_before(k + 1);
  }

  const Recorded& rec_;
  const RunSetup& setup_;
  const Roster& roster_;
  const std::vector<ControllerInstance> insts_;
  lockstep::ProcessOptions base_;
  ReplayBus bus_;
  std::unique_ptr<dds::Writer<dds::DesignModelSampleData>> design_;
  Commands active_, shadow_;
  const std::vector<bool> read_;
  std::unique_ptr<dds::Writer<dds::MeasurementSample>> meas_;
  std::vector<std::unique_ptr<Replayed>> nodes_;
  std::vector<lockstep::Runner*> runners_;
  dds::MeasurementSample m_;
};

// The record's scenario, with the --set edits, run for the record's steps.
Scenario replayed_scenario(const Options& o, const Recorded& rec) {
  std::string text = rec.scenario_text;
  for (const std::string& kv : o.set) {
    const auto eq = kv.find('=');
    if (eq == std::string::npos || eq == 0) bad("--set " + kv + ": expected KEY=VALUE");
    text = set_scenario_key(text, kv.substr(0, eq), kv.substr(eq + 1), "--set " + kv);
  }
  Scenario sc = parse_scenario(text, rec.scenario_path);
  sc.text = text;
  sc.steps = rec.y_rows;
  return sc;
}

void check_columns(const Recorded& rec, const Scenario& sc, const RunSetup& setup) {
  const int ns = static_cast<int>(setup.sensors.size());
  const int p = static_cast<int>(setup.actuators.size());
  if (rec.y_cols != ns)
    bad(rec.y_where + ": " + std::to_string(rec.y_cols) + " sensor channels; the scenario " +
        sc.name + " has " + std::to_string(ns));
  if (rec.fb_cols != p)
    bad(rec.fb_where + ": " + std::to_string(rec.fb_cols) + " actuator channels; the scenario " +
        sc.name + " has " + std::to_string(p));
}

// The scenario's roster with the live swaps the run's summary lists.
Roster recorded_roster(const Recorded& rec, const Scenario& sc) {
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
  return roster;
}

// The instances replayed: the named controller's, or those of every controller that was active.
std::vector<ControllerInstance> replayed_instances(const Options& o, const Recorded& rec,
                                                   const Scenario& sc, const Roster& roster) {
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
  return insts;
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
  const Scenario sc = replayed_scenario(o, rec);
  const RunSetup setup = make_setup(sc);
  check_columns(rec, sc, setup);
  // The controllers replayed and the swaps they follow.
  const Roster roster = recorded_roster(rec, sc);
  if (o.component == "actuators") {
    const int p = static_cast<int>(setup.actuators.size());
    if (rec.force_cols != p)
      bad(rec.force_where + ": " + std::to_string(rec.force_cols) +
          " actuator force columns; the scenario " + sc.name + " has " + std::to_string(p));
    return ActuatorsReplay(rec, sc, setup, roster).run(sc);
  }
  auto insts = replayed_instances(o, rec, sc, roster);
  check_controllers(sc, setup.design);
  return ControllersReplay(rec, sc, setup, roster, std::move(insts)).run(sc, o.controller.empty());
}

}  // namespace scole::replay
