#include "record/record.hpp"

#include <openssl/evp.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace scole {

struct Sha256::Impl {
  EVP_MD_CTX* ctx = nullptr;
  ~Impl() {
    if (ctx) EVP_MD_CTX_free(ctx);
  }
};

Sha256::Sha256() : impl_(std::make_unique<Impl>()) {
  impl_->ctx = EVP_MD_CTX_new();
  if (!impl_->ctx || EVP_DigestInit_ex(impl_->ctx, EVP_sha256(), nullptr) != 1)
    throw std::runtime_error("SHA-256 initialisation failed");
}
Sha256::~Sha256() = default;
void Sha256::update(const void* data, size_t n) {
  if (EVP_DigestUpdate(impl_->ctx, data, n) != 1) throw std::runtime_error("SHA-256 update failed");
}
std::string Sha256::hex() {
  unsigned char md[EVP_MAX_MD_SIZE];
  unsigned int len = 0;
  if (EVP_DigestFinal_ex(impl_->ctx, md, &len) != 1) throw std::runtime_error("SHA-256 failed");
  static const char* hexd = "0123456789abcdef";
  std::string out;
  for (unsigned int i = 0; i < len; ++i) {
    out += hexd[md[i] >> 4];
    out += hexd[md[i] & 15];
  }
  return out;
}

void make_dirs(const std::string& dir) {
  std::string cur;
  for (size_t i = 0; i <= dir.size(); ++i) {
    if (i == dir.size() || dir[i] == '/') {
      if (!cur.empty() && ::mkdir(cur.c_str(), 0755) != 0 && errno != EEXIST)
        throw OutputError("cannot create directory " + cur + ": " + std::strerror(errno));
    }
    if (i < dir.size()) cur += dir[i];
  }
}

CsvWriter::CsvWriter(const std::string& path, const std::vector<std::string>& columns)
    : n_(columns.size()), path_(path) {
  const auto slash = path.find_last_of('/');
  if (slash != std::string::npos) make_dirs(path.substr(0, slash));
  f_ = std::fopen(path.c_str(), "w");
  if (!f_) throw OutputError("cannot write " + path + ": " + std::strerror(errno));
  std::string h;
  for (size_t i = 0; i < columns.size(); ++i) h += (i ? "," : "") + columns[i];
  h += "\n";
  if (std::fwrite(h.data(), 1, h.size(), f_) != h.size() || std::fflush(f_) != 0) {
    const std::string why = std::strerror(errno);
    std::fclose(f_);
    f_ = nullptr;
    throw OutputError("write failed: " + path_ + " (its header): " + why +
                      "; summary.json is not written");
  }
  good_bytes_ = static_cast<long>(h.size());
  // About 20 characters a value once formatted.
  batch_rows_ = std::max<size_t>(1, kFlushBytes / (20 * std::max<size_t>(1, n_)));
  staged_.values.reserve(batch_rows_ * n_);
  staged_.first_row = 1;
  last_handoff_ = std::chrono::steady_clock::now();
  thread_ = std::thread([this] { write_loop(); });
}

CsvWriter::~CsvWriter() {
  if (thread_.joinable()) {
    // A run ending on an exception keeps its rows: the staged ones are written too, or cut
    // off whole.
    try {
      if (!staged_.values.empty() && !failed_) hand_off();
    } catch (const OutputError&) {
      // Already cut off to the last complete row by the writer's thread.
    }
    stop();
  }
  if (f_) std::fclose(f_);
}

void CsvWriter::write_loop() {
  std::unique_lock<std::mutex> lock(mu_);
  for (;;) {
    cv_.wait(lock, [this] { return busy_ || stopping_; });
    if (busy_) {
      const bool write = failure_.empty();
      lock.unlock();
      std::string failure;
      if (write && !write_batch(inflight_)) {
        const std::string why = std::strerror(errno);
        // Whatever part of the batch reached the file is cut off again.
        std::clearerr(f_);
        const bool cut = ::ftruncate(::fileno(f_), good_bytes_) == 0;
        const long long rows = static_cast<long long>(inflight_.values.size() / n_);
        const long long whole = inflight_.first_row - 1;
        failure =
            "write failed: " + path_ + " (rows " + std::to_string(inflight_.first_row) + " to " +
            std::to_string(inflight_.first_row + rows - 1) + "): " + why + "; " +
            (cut ? "it holds the header and the " + std::to_string(whole) + " complete rows before"
                 : std::string("it may end with a partial row")) +
            "; summary.json is not written";
      }
      lock.lock();
      if (!failure.empty()) failure_ = failure;
      busy_ = false;
      cv_.notify_all();
      continue;
    }
    return;  // stopping, nothing left to write
  }
}

bool CsvWriter::write_batch(const Batch& b) {
  text_.clear();
  char tmp[32];
  const double* v = b.values.data();
  const size_t rows = b.values.size() / n_;
  for (size_t r = 0; r < rows; ++r, v += n_) {
    for (size_t i = 0; i < n_; ++i) {
      if (i) text_ += ',';
      // Shortest representation that reads back to the same double.
      auto res = std::to_chars(tmp, tmp + sizeof tmp, v[i]);
      text_.append(tmp, res.ptr);
    }
    text_ += '\n';
  }
  if (std::fwrite(text_.data(), 1, text_.size(), f_) != text_.size() || std::fflush(f_) != 0)
    return false;
  good_bytes_ += static_cast<long>(text_.size());
  return true;
}

void CsvWriter::hand_off() {
  {
    std::unique_lock<std::mutex> lock(mu_);
    cv_.wait(lock, [this] { return !busy_; });
    if (!failure_.empty()) throw_failure();
    std::swap(staged_, inflight_);
    busy_ = true;
  }
  cv_.notify_all();
  staged_.values.clear();
  staged_.first_row = rows_ + 1;
  last_handoff_ = std::chrono::steady_clock::now();
}

void CsvWriter::stop() {
  {
    std::lock_guard<std::mutex> lock(mu_);
    stopping_ = true;
  }
  cv_.notify_all();
  thread_.join();
}

void CsvWriter::throw_failure() {
  failed_ = true;
  throw OutputError(failure_);
}

void CsvWriter::row(const std::vector<double>& v) {
  if (v.size() != n_) throw std::logic_error("record row has the wrong number of columns");
  if (failed_ || !thread_.joinable())
    throw OutputError("write failed: " + path_ + " was closed after an error");
  staged_.values.insert(staged_.values.end(), v.begin(), v.end());
  ++rows_;
  if (staged_.values.size() >= batch_rows_ * n_ ||
      std::chrono::steady_clock::now() - last_handoff_ >= kFlushAge)
    hand_off();
}

void CsvWriter::close() {
  if (!thread_.joinable()) return;
  try {
    if (!staged_.values.empty() && !failed_) hand_off();
  } catch (const OutputError&) {
    stop();
    throw;
  }
  stop();
  if (!failure_.empty()) {
    failed_ = true;
    throw OutputError(failure_);
  }
  std::FILE* f = f_;
  f_ = nullptr;
  if (std::fflush(f) != 0 || std::fclose(f) != 0)
    throw OutputError("write failed: " + path_ + " (closing it): " + std::strerror(errno) +
                      "; summary.json is not written");
}

void write_json(const std::string& path, const nlohmann::json& j) {
  const std::string tmp = path + ".tmp";
  const std::string text = j.dump(2) + "\n";
  std::FILE* f = std::fopen(tmp.c_str(), "w");
  if (!f)
    throw OutputError("cannot write " + tmp + ": " + std::strerror(errno) + "; " + path +
                      " is not written");
  const bool ok = std::fwrite(text.data(), 1, text.size(), f) == text.size() &&
                  std::fflush(f) == 0 && ::fsync(::fileno(f)) == 0;
  const int err = errno;
  if (std::fclose(f) != 0 || !ok) {
    std::remove(tmp.c_str());
    throw OutputError("write failed: " + tmp + ": " + std::strerror(ok ? errno : err) + "; " +
                      path + " is not written");
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    const std::string why = std::strerror(errno);
    std::remove(tmp.c_str());
    throw OutputError("cannot rename " + tmp + " to " + path + ": " + why + "; " + path +
                      " is not written");
  }
}

namespace {
const char* unit_of_dir(int dir) { return dir < 3 ? "ft" : "rad"; }
const char* force_unit(int dir) { return dir < 3 ? "lbf" : "ftlbf"; }
// The same units as record.h5 spells them.
const char* force_unit_h5(int dir) { return dir < 3 ? "lbf" : "ft lbf"; }
const char* sensor_unit(const SensorSpec& s) {
  static const char* u[3][2] = {{"ft", "rad"}, {"ft/s", "rad/s"}, {"ft/s^2", "rad/s^2"}};
  return u[static_cast<int>(s.kind)][s.dir < 3 ? 0 : 1];
}
const char* sensor_unit_csv(const SensorSpec& s) {
  static const char* u[3][2] = {
      {"ft", "rad"}, {"ft_per_s", "rad_per_s"}, {"ft_per_s2", "rad_per_s2"}};
  return u[static_cast<int>(s.kind)][s.dir < 3 ? 0 : 1];
}
std::string read_text(const std::string& path) {
  std::ifstream in(path);
  if (!in) return "";
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// One column of a table: its name and unit in record.h5 and its name in the CSV header.
struct Column {
  std::string name, unit, csv;
};
// One quantity of a table (one dataset in record.h5) and its columns.
struct QuantityColumns {
  std::string name, what;
  std::vector<Column> columns;
};
QuantityColumns scalar(const std::string& name, const std::string& unit, const std::string& what,
                       const std::string& csv) {
  return {name, what, {{name, unit, csv}}};
}

// The columns of one file described once: record.h5's quantities and the CSV header both
// follow from the same list, so the two files cannot disagree on what a row holds.
struct Layout {
  std::vector<Quantity> quantities;
  std::vector<std::string> header;
  void add(const QuantityColumns& q) {
    Quantity h{q.name, q.what, {}, {}};
    for (const Column& c : q.columns) {
      h.columns.push_back(c.name);
      h.units.push_back(c.unit);
      header.push_back(c.csv);
    }
    quantities.push_back(h);
  }
  // A quantity with a column per actuator, mode or sensor is left out when there are none.
  void add_if_any(const QuantityColumns& q) {
    if (!q.columns.empty()) add(q);
  }
};

// Every table's first two columns.
Layout step_and_time() {
  Layout l;
  l.add(scalar("step", "-", "step k", "step"));
  l.add(scalar("t", "s", "t_k = k dt", "t_s"));
  return l;
}

// A column per actuator: PREFIX_NAME_UNIT in the CSV, NAME in record.h5.
QuantityColumns per_actuator(const RunSetup& s, const std::string& name, const std::string& what,
                             const std::string& prefix) {
  QuantityColumns q{name, what, {}};
  for (const auto& a : s.actuators)
    q.columns.push_back({a.name, force_unit_h5(a.dir), prefix + a.name + "_" + force_unit(a.dir)});
  return q;
}

// record.csv and record.h5's root: the run's metrics, the actuators' commands and outputs, the
// modal coordinates and energies of the nm modes and, with dofs, every node's displacement.
Layout record_layout(const RunSetup& s, int nm, bool dofs) {
  const std::string mixed = "lbf s (forces) + ft lbf s (moments)";
  Layout l = step_and_time();
  for (const QuantityColumns& q :
       {scalar("theta_ref", "rad", "the maneuver's reference angle", "theta_ref_rad"),
        scalar("theta_dot_ref", "rad/s", "its rate", "theta_dot_ref_rad_per_s"),
        scalar("energy_total", "ft lbf", "1/2 x'^T M x' + 1/2 x^T K x", "energy_total_ftlbf"),
        scalar("energy_elastic", "ft lbf", "less the rigid-body modes' kinetic energy",
               "energy_elastic_ftlbf"),
        scalar("effort", mixed, "integral of the vibration control's summed absolute commands",
               "effort_lbf_s"),
        scalar("effort_total", mixed, "the same with the maneuver's commands",
               "effort_total_lbf_s"),
        scalar("effort_force", "lbf s", "effort of the force actuators", "effort_force_lbf_s"),
        scalar("effort_moment", "ft lbf s", "effort of the moment actuators",
               "effort_moment_ftlbf_s"),
        scalar("effort_total_force", "lbf s", "effort_total of the force actuators",
               "effort_total_force_lbf_s"),
        scalar("effort_total_moment", "ft lbf s", "effort_total of the moment actuators",
               "effort_total_moment_ftlbf_s")})
    l.add(q);
  for (const auto& [name, what] :
       {std::pair<std::string, std::string>{"antenna_rot",
                                            "antenna (hub) rotation relative to the shuttle"},
        {"shuttle_rot", "shuttle rotation"}}) {
    QuantityColumns q{name, what, {}};
    for (const char* axis : {"x0", "y0", "z0"})
      q.columns.push_back({axis, "rad", name + "_" + axis + "_rad"});
    l.add(q);
  }
  // cmd_*: the command in force over [t_{k-1}, t_k]; force_*: the actuator output at t_k.
  l.add_if_any(
      per_actuator(s, "cmd", "the command in force over [t_{k-1}, t_k], output units", "cmd_"));
  l.add_if_any(per_actuator(s, "force", "the actuator output at t_k", "force_"));
  QuantityColumns u{"u", "premaneuver modal coordinates (mass normalized)", {}};
  QuantityColumns em{"E_mode", "1/2 (u_dot_r^2 + w_r^2 u_r^2) per mode", {}};
  for (int r = 0; r < nm; ++r) {
    const std::string n = std::to_string(r + 1);
    u.columns.push_back({"u" + n, "-", "u" + n});
    em.columns.push_back({"mode" + n, "ft lbf", "E_mode" + n + "_ftlbf"});
  }
  l.add_if_any(u);
  l.add_if_any(em);
  if (dofs) {
    QuantityColumns x{"x", "every node DOF displacement", {}};
    for (const auto& nd : s.fe.structure.nodes)
      for (int d = 0; d < 6; ++d) {
        const std::string c = nd.name + "_" + dir_name(d);
        x.columns.push_back({c, unit_of_dir(d), "x_" + c + "_" + unit_of_dir(d)});
      }
    l.add(x);
  }
  return l;
}

// measurements.csv and record.h5's /measurement: every sensor channel's noisy measurement.
Layout measurement_layout(const RunSetup& s) {
  Layout l = step_and_time();
  QuantityColumns y{"y",
                    "the noisy measurement of every sensor channel at step k (NaN: read by no "
                    "controller)",
                    {}};
  for (const auto& sp : s.sensors)
    y.columns.push_back({sp.name, sensor_unit(sp), sp.name + "_" + sensor_unit_csv(sp)});
  l.add_if_any(y);
  return l;
}

// commands.csv and record.h5's /command: the controllers' feedback command per actuator.
Layout command_layout(const RunSetup& s) {
  Layout l = step_and_time();
  l.add_if_any(per_actuator(s, "feedback",
                            "the feedback command the active controllers gave at step k from "
                            "the measurement of step k (before the command delay; 0 where no "
                            "controller drives)",
                            "fb_"));
  return l;
}
}  // namespace

RecordFormat record_format_from_string(const std::string& s) {
  RecordFormat f;
  if (s == "csv")
    f = RecordFormat::Csv;
  else if (s == "hdf5")
    f = RecordFormat::Hdf5;
  else if (s == "both")
    f = RecordFormat::Both;
  else
    throw std::invalid_argument("--record " + s + ": expected csv, hdf5 or both");
  if (has_hdf5(f) && !hdf5_available())
    throw std::invalid_argument("--record " + s +
                                ": this build of scole has no HDF5 (install libhdf5-dev and "
                                "rebuild)");
  return f;
}

const char* to_string(RecordFormat f) {
  return f == RecordFormat::Csv ? "csv" : f == RecordFormat::Hdf5 ? "hdf5" : "both";
}

const char* project_version() { return SCOLE_VERSION; }

RecordComponent::RecordComponent(const RunSetup& s, const std::string& out_dir, bool dofs,
                                 RecordFormat format)
    : s_(s), dir_(out_dir), dofs_(dofs), format_(format) {
  const int p = static_cast<int>(s.actuators.size());
  last_cmd_ = last_force_ = Eigen::VectorXd::Zero(p);
  // A summary.json of an earlier run in the directory would pass for this run's. Without a
  // directory the quantities are still made (the rows kept in memory, keep_rows).
  if (!dir_.empty()) {
    make_dirs(dir_);
    if (std::remove((dir_ + "/summary.json").c_str()) != 0 && errno != ENOENT)
      throw OutputError("cannot remove the earlier " + dir_ +
                        "/summary.json: " + std::strerror(errno));
  }
  const int nm = s.sc.plant.order == PlantOrder::Full ? std::min<int>(s.sc.plant.modes, s.fe.dof())
                                                      : s.sc.plant.modes;
  const Layout record = record_layout(s, nm, dofs_), meas = measurement_layout(s),
               cmd = command_layout(s);
  quantities_ = record.quantities;
  meas_quantities_ = meas.quantities;
  cmd_quantities_ = cmd.quantities;
  if (dir_.empty()) return;
  if (has_csv(format_)) {
    csv_ = std::make_unique<CsvWriter>(dir_ + "/record.csv", record.header);
    meas_csv_ = std::make_unique<CsvWriter>(dir_ + "/measurements.csv", meas.header);
    cmd_csv_ = std::make_unique<CsvWriter>(dir_ + "/commands.csv", cmd.header);
  }
  if (has_hdf5(format_)) {
    make_dirs(dir_);
    const std::string text = s.sc.text.empty() ? read_text(s.sc.source_path) : s.sc.text;
    h5_ = std::make_unique<Hdf5File>(
        dir_ + "/record.h5",
        std::map<std::string, std::string>{{"scenario", s.sc.name},
                                           {"scenario_file", s.sc.source_path},
                                           {"scenario_text", text},
                                           {"scole_version", project_version()},
                                           {"dt_s", std::to_string(s.sc.dt_s())}});
    // 100 rows a block: a killed run keeps all but its last second at dt = 0.01 s.
    h5_record_ = std::make_unique<Hdf5Table>(*h5_, "/", quantities_, 100);
    h5_meas_ = std::make_unique<Hdf5Table>(*h5_, "/measurement", meas_quantities_, 100);
    h5_cmd_ = std::make_unique<Hdf5Table>(*h5_, "/command", cmd_quantities_, 100);
  }
}

void RecordComponent::add_command(long long k, const Eigen::VectorXd& fb) {
  if (!cmd_csv_ && !h5_cmd_) return;
  cmd_row_.assign({double(k), k * s_.sc.dt_s()});
  for (int i = 0; i < fb.size(); ++i) cmd_row_.push_back(fb(i));
  if (cmd_csv_) cmd_csv_->row(cmd_row_);
  if (h5_cmd_) h5_cmd_->row(cmd_row_.data());
}

void RecordComponent::add_measurement(long long k, const Eigen::VectorXd& y) {
  if (!meas_csv_ && !h5_meas_ && !keep_) return;
  meas_row_.assign({double(k), k * s_.sc.dt_s()});
  for (int i = 0; i < y.size(); ++i) meas_row_.push_back(y(i));
  if (meas_csv_) meas_csv_->row(meas_row_);
  if (h5_meas_) h5_meas_->row(meas_row_.data());
  if (keep_) kept_meas_.insert(kept_meas_.end(), meas_row_.begin(), meas_row_.end());
}

void RecordComponent::add(long long k, const PlantOutput& o, const ActuatorStep* a) {
  const double dt = s_.sc.dt_s();
  if (a) {
    // Effort: the integral of the summed absolute commands (output units), Fig. 7b; `effort`
    // counts the vibration control's commands, `effort_total` the maneuver's too.
    // Both count the commands as applied (after saturation and failures).
    // `effort` and `effort_total` add lbf s and ft lbf s as numbers (the paper's Fig. 7b);
    // the _force and _moment parts keep them apart. vib_ and all_ are kept from step to step.
    const auto applied = a->profile.Fc_applied.head(a->command.size());
    vib_ = (applied - (a->command - a->feedback)).cwiseAbs();
    all_ = applied.cwiseAbs();
    const Eigen::VectorXd& vib = vib_;
    const Eigen::VectorXd& all = all_;
    double vf = 0, vm = 0, af = 0, am = 0;
    for (int i = 0; i < vib.size(); ++i) {
      const bool moment = s_.actuators[static_cast<size_t>(i)].dir >= 3;
      (moment ? vm : vf) += vib(i);
      (moment ? am : af) += all(i);
    }
    effort_f_ += vf * dt;
    effort_m_ += vm * dt;
    effort_total_f_ += af * dt;
    effort_total_m_ += am * dt;
    effort_ += vib.sum() * dt;
    effort_total_ += all.sum() * dt;
    last_cmd_ = a->command;
    last_force_ = a->force_end;
    // The feedback applied over step a->step was given at a->step - delay (Sec. VI.a); the
    // first `delay` steps apply none.
    if (a->step >= s_.sc.command_delay_steps)
      add_command(a->step - s_.sc.command_delay_steps, a->feedback);
  }
  sha_.update(o.x);
  sha_.update(o.x_dot);
  peak_ = std::max(peak_, o.energy_total);
  peak_elastic_ = std::max(peak_elastic_, o.energy_elastic);
  if (rows_ > 0) energy_integral_ += 0.5 * (final_ + o.energy_total) * dt;  // trapezoid
  final_ = o.energy_total;
  final_elastic_ = o.energy_elastic;
  const Eigen::Vector3d rot = antenna_rotation(s_, o.x);
  rot_peak_ = rot_peak_.cwiseMax(rot.cwiseAbs());
  ++rows_;
  if (!csv_ && !h5_record_ && !keep_) return;
  const double t = k * dt;
  const int sh = 6 * s_.shuttle;
  row_.assign({double(k), t, s_.reference.theta(t), s_.reference.theta_dot(t), o.energy_total,
               o.energy_elastic, effort_, effort_total_, effort_f_, effort_m_, effort_total_f_,
               effort_total_m_, rot(0), rot(1), rot(2), o.x(sh + 3), o.x(sh + 4), o.x(sh + 5)});
  for (int i = 0; i < last_cmd_.size(); ++i) row_.push_back(last_cmd_(i));
  for (int i = 0; i < last_force_.size(); ++i) row_.push_back(last_force_(i));
  for (int r = 0; r < o.u.size(); ++r) row_.push_back(o.u(r));
  for (int r = 0; r < o.energy_mode.size(); ++r) row_.push_back(o.energy_mode(r));
  if (dofs_)
    for (int i = 0; i < o.x.size(); ++i) row_.push_back(o.x(i));
  if (csv_) csv_->row(row_);
  if (h5_record_) h5_record_->row(row_.data());
  if (keep_) kept_.insert(kept_.end(), row_.begin(), row_.end());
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
  j["peak_energy_elastic"] = peak_elastic_;
  j["energy_integral"] = energy_integral_;
  j["effort"] = effort_;
  j["effort_total"] = effort_total_;
  j["effort_force_lbf_s"] = effort_f_;
  j["effort_moment_ftlbf_s"] = effort_m_;
  j["antenna_rotation_peak"] = {{"x0", rot_peak_(0)}, {"y0", rot_peak_(1)}, {"z0", rot_peak_(2)}};
  j["maneuver_s"] = sc.maneuver.enabled ? s_.command.duration() : 0.0;
  j["swaps"] = nlohmann::json::array();
  j["failure"] = failure;
  j["digest"] = sha_.hex();
  for (const auto& [k, v] : extra.items()) j[k] = v;
  if (csv_) csv_->close();
  if (cmd_csv_) cmd_csv_->close();
  if (h5_meas_) h5_meas_->flush();
  if (h5_cmd_) h5_cmd_->flush();
  if (h5_record_) h5_record_->flush();
  if (h5_) j["record_format"] = to_string(format_);
  if (!dir_.empty()) write_json(dir_ + "/summary.json", j);
  return j;
}

}  // namespace scole
