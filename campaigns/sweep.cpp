#include "campaigns/sweep.hpp"

#include <sys/wait.h>
#include <toml++/toml.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <charconv>
#include <chrono>
#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <random>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "analysis/plot.hpp"
#include "common/toml/toml_reader.hpp"
#include "record/hdf5_record.hpp"
#include "record/record.hpp"
#include "run/inprocess.hpp"
#include "scenario/scenario_edit.hpp"
#include "scenario/setup.hpp"

namespace scole::sweep {

namespace fs = std::filesystem;

namespace {

std::string toml_float(double v);

std::string toml_of(const toml::node& n) {
  if (const auto* f = n.as_floating_point()) return toml_float(f->get());
  std::ostringstream os;
  n.visit([&](const auto& v) { os << v; });
  return os.str();
}

// A double as TOML: always a float (a '.' or an exponent), shortest round-trip form.
std::string toml_float(double v) {
  char b[40];
  const auto r = std::to_chars(b, b + sizeof b, v);
  std::string s(b, r.ptr);
  if (s.find_first_of(".eEn") == std::string::npos) s += ".0";
  return s;
}

// The draws: mt19937_64 (its sequence is fixed by the C++ standard) and our own transforms,
// so a seed gives the same cases with any standard library.
class Draws {
 public:
  explicit Draws(std::uint64_t seed) : g_(seed) {}
  double uniform01() { return static_cast<double>(g_() >> 11) * 0x1.0p-53; }
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform01(); }
  long long uniform_int(long long lo, long long hi) {
    return lo + static_cast<long long>(g_() % static_cast<std::uint64_t>(hi - lo + 1));
  }
  double normal(double mean, double sd) {  // Box-Muller, one value per two uniforms
    const double u1 = 1.0 - uniform01(), u2 = uniform01();
    return mean + sd * std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2);
  }

 private:
  std::mt19937_64 g_;
};

std::string read_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::invalid_argument(path + ": cannot open");
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string case_dir(const std::string& out, int i) {
  char b[32];
  std::snprintf(b, sizeof b, "/case_%04d", i);
  return out + b;
}

const char* const kMetrics[] = {"steps",  "final_energy", "peak_energy", "energy_integral",
                                "effort", "effort_total", "maneuver_s",  "wall_s"};

}  // namespace

std::vector<std::string> metric_names() {
  std::vector<std::string> m(std::begin(kMetrics), std::end(kMetrics));
  for (const char* a : {"x0", "y0", "z0"}) m.push_back(std::string("antenna_rotation_peak_") + a);
  return m;
}

namespace {

// The keys a case sets, with their values as TOML, in the table's order.
using Keys = std::vector<std::pair<std::string, std::string>>;

toml::table parse_sweep_file(const std::string& path) {
  try {
    return toml::parse_file(path);
  } catch (const toml::parse_error& e) {
    syntax_error(path, e);
  }
}

// The base scenario: a path (relative to the sweep file unless absolute) or a scenario's name.
std::string base_scenario(const std::string& path, const Sweep& s, const toml::table& sw) {
  const auto base = sw["scenario"].value<std::string>();
  if (!base) input_error(path, "'sweep.scenario': expected the base scenario's name or path");
  const fs::path dir = fs::path(s.file).parent_path();
  if (base->find('/') != std::string::npos || fs::path(*base).extension() == ".toml")
    return fs::path(*base).is_absolute() ? *base : (dir / *base).lexically_normal().string();
  return resolve_scenario(*base);
}

// sweep.plot: the metrics drawn, each a known one.
void read_plot(const std::string& path, const toml::node& v, Sweep& s) {
  const toml::array* a = v.as_array();
  const std::vector<std::string> known = metric_names();
  std::string names;
  for (const auto& m : known) names += (names.empty() ? "" : ", ") + m;
  if (!a || a->empty())
    input_error(path, "'sweep.plot': expected a list of metrics (" + names + ")");
  for (const auto& x : *a) {
    const auto m = x.value<std::string>();
    if (!m || std::find(known.begin(), known.end(), *m) == known.end())
      input_error(path, "'sweep.plot': " + (m ? "'" + *m + "'" : std::string("a non-string")) +
                            " is not a metric; expected some of " + names);
    s.plot.push_back(*m);
  }
}

// One key of [sweep] other than 'scenario'.
void read_sweep_key(const std::string& path, const std::string& key, const toml::node& v,
                    Sweep& s) {
  if (key == "steps") {
    const auto n = v.value<long long>();
    if (!n || *n < 1) input_error(path, "'sweep.steps': expected an integer >= 1");
    s.steps = *n;
  } else if (key == "jobs") {
    const auto n = v.value<long long>();
    if (!n || *n < 1 || *n > 1024)
      input_error(path, "'sweep.jobs': expected an integer in 1..1024");
    s.jobs = static_cast<int>(*n);
  } else if (key == "record") {
    const auto r = v.value<std::string>();
    if (!r || (*r != "none" && *r != "csv" && *r != "hdf5" && *r != "both"))
      input_error(path, "'sweep.record': expected none, csv, hdf5 or both");
    s.record = *r;
    if (s.record != "none") record_format_from_string(s.record);
  } else if (key == "plot") {
    read_plot(path, v, s);
  } else if (key == "plot_x") {
    const auto x = v.value<std::string>();
    if (!x || x->empty())
      input_error(path, "'sweep.plot_x': expected \"case\" or a key of the sweep");
    s.plot_x = *x;
  } else {
    input_error(path, "unknown key 'sweep." + key +
                          "': expected scenario, steps, jobs, record, plot or plot_x");
  }
}

// [values]: every combination, the first key varying slowest.
std::vector<Keys> value_combinations(const std::string& path, const toml::table& root, Sweep& s) {
  std::vector<Keys> combos{{}};
  const toml::table* vals = root["values"].as_table();
  if (!vals) return combos;
  for (const auto& [k, v] : *vals) {
    const std::string key(k.str());
    const toml::array* a = v.as_array();
    if (!a || a->empty()) input_error(path, "'values.\"" + key + "\"': expected a list of values");
    s.key_names.push_back(key);
    std::vector<Keys> next;
    for (const auto& c : combos)
      for (const auto& x : *a) {
        auto c2 = c;
        c2.emplace_back(key, toml_of(x));
        next.push_back(std::move(c2));
      }
    combos = std::move(next);
  }
  return combos;
}

// A key of [random] and the distribution its values are drawn from.
struct Dist {
  std::string key, kind;
  double a, b;
};

Dist read_distribution(const std::string& path, const std::string& key, const toml::node& v) {
  const toml::table* t = v.as_table();
  const std::string where = "'random.\"" + key + "\"'";
  if (!t || t->size() != 1)
    input_error(path, where +
                          ": expected one of { uniform = [lo, hi] }, { uniform_int = [lo, hi] }, "
                          "{ normal = [mean, std] }");
  const auto first = t->begin();
  const std::string kind(first->first.str());
  const toml::array* r = first->second.as_array();
  if (kind != "uniform" && kind != "uniform_int" && kind != "normal")
    input_error(path, where + ": unknown distribution '" + kind +
                          "': expected uniform, uniform_int or normal");
  if (!r || r->size() != 2 || !(*r)[0].is_number() || !(*r)[1].is_number())
    input_error(path, where + ": expected two numbers");
  const double a = (*r)[0].value<double>().value(), b = (*r)[1].value<double>().value();
  if ((kind != "normal" && !(a <= b)) || (kind == "normal" && !(b >= 0)))
    input_error(path, where + ": expected lo <= hi (uniform) or std >= 0 (normal)");
  if (kind == "uniform_int" && (a != std::floor(a) || b != std::floor(b)))
    input_error(path, where + ": uniform_int takes integer bounds");
  return {key, kind, a, b};
}

// One value drawn from a distribution, as TOML.
std::string draw(Draws& draws, const Dist& d) {
  if (d.kind == "uniform") return toml_float(draws.uniform(d.a, d.b));
  if (d.kind == "normal") return toml_float(draws.normal(d.a, d.b));
  return std::to_string(
      draws.uniform_int(static_cast<long long>(d.a), static_cast<long long>(d.b)));
}

// [random]: `cases` draws per combination, keys in name order.
std::vector<Keys> random_cases(const std::string& path, const toml::table& rnd,
                               const std::vector<Keys>& combos, Sweep& s) {
  const auto seed = rnd["seed"].value<long long>();
  const auto n = rnd["cases"].value<long long>();
  if (!seed || *seed < 0) input_error(path, "'random.seed': expected an integer >= 0");
  if (!n || *n < 1 || *n > 1000000)
    input_error(path, "'random.cases': expected an integer in 1..1000000");
  std::vector<Dist> dists;
  for (const auto& [k, v] : rnd) {
    const std::string key(k.str());
    if (key == "seed" || key == "cases") continue;
    dists.push_back(read_distribution(path, key, v));
    s.key_names.push_back(key);
  }
  std::vector<Keys> cases;
  Draws draws(static_cast<std::uint64_t>(*seed));
  for (const auto& c : combos)
    for (long long i = 0; i < *n; ++i) {
      auto c2 = c;
      for (const auto& d : dists) c2.emplace_back(d.key, draw(draws, d));
      cases.push_back(std::move(c2));
    }
  return cases;
}

// Each case's scenario: the base with its keys set, parsed so that every case is valid before
// any runs.
void make_cases(const std::string& path, const std::vector<Keys>& cases, Sweep& s) {
  const std::string base_text = read_file(s.base_path);
  for (size_t i = 0; i < cases.size(); ++i) {
    Case c;
    c.index = static_cast<int>(i);
    c.keys = cases[i];
    c.scenario_text = base_text;
    const std::string where = path + " (case " + std::to_string(i) + ")";
    for (const auto& [k, v] : c.keys)
      c.scenario_text = set_scenario_key(c.scenario_text, k, v, where);
    try {
      parse_scenario(c.scenario_text, s.base_path);
    } catch (const std::invalid_argument& e) {
      input_error(path, "case " + std::to_string(i) + ": " + e.what());
    }
    s.cases.push_back(std::move(c));
  }
}

// A plot over a key needs a number as its value in every case.
void check_plot_x_numeric(const std::string& path, const Sweep& s) {
  if (s.plot.empty() || s.plot_x == "case") return;
  for (const Case& c : s.cases)
    for (const auto& [k, v] : c.keys) {
      char* end = nullptr;
      std::strtod(v.c_str(), &end);
      if (k == s.plot_x && (v.empty() || *end != '\0'))
        input_error(path, "'sweep.plot_x': key " + k + " takes the value " + v + " in case " +
                              std::to_string(c.index) + ", not a number (use \"case\")");
    }
}

}  // namespace

Sweep load(const std::string& path) {
  Sweep s;
  s.file = fs::absolute(path).string();
  const toml::table root = parse_sweep_file(path);
  for (const auto& [k, v] : root)
    if (k != "sweep" && k != "values" && k != "random")
      input_error(path, "unknown table [" + std::string(k.str()) +
                            "]: expected [sweep], [values], [random]");
  const toml::table* sw = root["sweep"].as_table();
  if (!sw) input_error(path, "missing [sweep] with its base 'scenario'");
  s.base_path = base_scenario(path, s, *sw);
  for (const auto& [k, v] : *sw) {
    const std::string key(k.str());
    if (key != "scenario") read_sweep_key(path, key, v, s);
  }
  const std::vector<Keys> combos = value_combinations(path, root, s);
  const toml::table* rnd = root["random"].as_table();
  const std::vector<Keys> cases = rnd ? random_cases(path, *rnd, combos, s) : combos;
  if (s.plot_x.empty()) s.plot_x = s.key_names.size() == 1 ? s.key_names.front() : "case";
  if (s.plot_x != "case" &&
      std::find(s.key_names.begin(), s.key_names.end(), s.plot_x) == s.key_names.end())
    input_error(path,
                "'sweep.plot_x': '" + s.plot_x + "' is neither \"case\" nor a key that varies");
  make_cases(path, cases, s);
  check_plot_x_numeric(path, s);
  return s;
}

namespace {
std::string metric_unit(const std::string& m) {
  if (m == "final_energy" || m == "peak_energy") return "ft lbf";
  if (m == "energy_integral") return "ft lbf s";
  if (m == "effort" || m == "effort_total") return "lbf s + ft lbf s";
  if (m == "maneuver_s" || m == "wall_s") return "s";
  if (m.rfind("antenna_rotation_peak", 0) == 0) return "rad";
  return "-";
}

// sweep.png: a panel per metric over the swept key (or the case index); failed cases left out.
void plot_metrics(const Sweep& s, const std::string& out_dir, const std::vector<std::string>& cols,
                  const std::vector<std::vector<double>>& table) {
  const auto col = [&](const std::string& name) -> const std::vector<double>& {
    return table[static_cast<size_t>(std::find(cols.begin(), cols.end(), name) - cols.begin())];
  };
  const std::vector<double>& x = col(s.plot_x);
  const std::vector<double>& failed = col("failed");
  // Lines join the points only where x increases from case to case (one list swept);
  // otherwise (draws, several keys) the cases are points.
  bool increasing = true;
  for (size_t i = 1; i < x.size(); ++i) increasing = increasing && x[i] > x[i - 1];
  std::vector<plot::Panel> panels;
  for (const auto& m : s.plot) {
    plot::Line l;
    l.title = m;
    const std::vector<double>& y = col(m);
    for (size_t i = 0; i < x.size(); ++i)
      if (failed[i] == 0 && std::isfinite(y[i])) {
        l.x.push_back(x[i]);
        l.y.push_back(y[i]);
      }
    l.with = increasing ? "linespoints" : "points";
    l.style = "lw 2 pt 7 ps 1";
    panels.emplace_back(m + " (" + metric_unit(m) + ")", std::vector<plot::Line>{l}, false,
                        s.plot_x == "case" ? std::string("case") : s.plot_x);
  }
  plot::Figure f(out_dir + "/sweep.png",
                 "sweep " + fs::path(s.file).filename().string() + ": " +
                     std::to_string(s.cases.size()) + " cases of " +
                     fs::path(s.base_path).stem().string(),
                 std::move(panels));
  f.panel_height_px = 300;
  plot::draw(f);
}
}  // namespace

nlohmann::json run_case(const Sweep& s, int index, const std::string& out_dir) {
  if (index < 0 || index >= static_cast<int>(s.cases.size()))
    throw std::invalid_argument("--case " + std::to_string(index) + ": the sweep has " +
                                std::to_string(s.cases.size()) + " cases (0.." +
                                std::to_string(s.cases.size() - 1) + ")");
  const Case& c = s.cases[static_cast<size_t>(index)];
  const std::string dir = case_dir(out_dir, index);
  make_dirs(dir);
  {
    std::ofstream f(dir + "/scenario.toml");
    f << c.scenario_text;
    if (!f) throw std::runtime_error("write failed: " + dir + "/scenario.toml");
  }
  nlohmann::json j;
  try {
    Scenario sc = parse_scenario(c.scenario_text, s.base_path);
    if (s.steps > 0) sc.steps = s.steps;
    const RunSetup setup = make_setup(sc);
    RunOptions ro;
    if (s.record != "none") {
      ro.out_dir = dir;
      ro.record = record_format_from_string(s.record);
    }
    j = run_inprocess(setup, ro);
  } catch (const std::exception& e) {
    j["failure"] = {{"component", "sweep"}, {"step", -1}, {"cause", e.what()}};
  }
  j["case"] = index;
  nlohmann::json keys = nlohmann::json::object();
  for (const auto& [k, v] : c.keys) keys[k] = v;
  j["keys"] = keys;
  write_json(dir + "/summary.json", j);
  return j;
}

int run_local(const Sweep& s, const std::string& out_dir, int jobs, std::ostream* progress) {
  const int n = static_cast<int>(s.cases.size());
  if (jobs <= 0) jobs = s.jobs;
  if (jobs <= 0) jobs = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  jobs = std::min(jobs, n);
  std::atomic<int> next{0};
  std::mutex m;
  int done = 0, failed = 0;
  const auto t0 = std::chrono::steady_clock::now();
  if (progress)
    *progress << "sweep: " << n << " cases of " << s.base_path << ", " << jobs << " in parallel"
              << std::endl;
  auto worker = [&] {
    for (int i; (i = next++) < n;) {
      const nlohmann::json j = run_case(s, i, out_dir);
      std::lock_guard<std::mutex> lock(m);
      ++done;
      const bool bad_case = !j["failure"].is_null();
      failed += bad_case ? 1 : 0;
      if (progress) {
        const double el =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        *progress << "sweep: [" << done << "/" << n << "] case " << i
                  << (bad_case ? " FAILED" : " ok") << ", " << failed << " failed, " << el
                  << " s elapsed, about " << (done ? el / done * (n - done) : 0.0) << " s left"
                  << std::endl;
      }
    }
  };
  std::vector<std::thread> threads;
  for (int t = 0; t < jobs; ++t) threads.emplace_back(worker);
  for (auto& t : threads) t.join();
  return collect(s, out_dir, progress);
}

namespace {

// The table's columns: the case, the keys that vary, the metrics, whether the case failed.
std::vector<std::string> table_columns(const Sweep& s) {
  std::vector<std::string> cols = {"case"};
  for (const auto& k : s.key_names) cols.push_back(k);
  for (const char* m : kMetrics) cols.push_back(m);
  for (const char* a : {"x0", "y0", "z0"})
    cols.push_back(std::string("antenna_rotation_peak_") + a);
  cols.push_back("failed");
  return cols;
}

// A case's summary, null when it is missing or not JSON.
nlohmann::json read_summary(const std::string& p) {
  nlohmann::json j;
  std::ifstream in(p);
  if (in) {
    try {
      in >> j;
    } catch (const std::exception&) {
      j = nullptr;
    }
  }
  return j;
}

// Case i's numbers in the table's columns: the keys' values (NaN where not a number), the
// summary's metrics (NaN where absent) and 1 when the case failed.
std::vector<double> case_row(const Sweep& s, int i, std::map<std::string, std::string>& keys,
                             nlohmann::json& j, bool ok) {
  std::vector<double> row = {double(i)};
  for (const auto& k : s.key_names) {
    const std::string& v = keys[k];
    char* end = nullptr;
    const double d = std::strtod(v.c_str(), &end);
    row.push_back(end && *end == '\0' && !v.empty() ? d : std::nan(""));
  }
  auto num = [&](const nlohmann::json& x) {
    return x.is_number() ? x.get<double>() : std::nan("");
  };
  for (const char* m : kMetrics)
    row.push_back(j.is_object() && j.contains(m) ? num(j[m]) : std::nan(""));
  for (const char* a : {"x0", "y0", "z0"})
    row.push_back(j.is_object() && j.contains("antenna_rotation_peak")
                      ? num(j["antenna_rotation_peak"][a])
                      : std::nan(""));
  row.push_back(ok ? 0 : 1);
  return row;
}

// Case i's line of sweep.csv (the keys as written, the numbers, the digest and the failure's
// cause as text) and its numbers appended to the table; false when it failed or left no
// summary.
bool collect_case(const Sweep& s, const std::string& out_dir, int i, std::ostream& csv,
                  std::vector<std::vector<double>>& table, std::vector<std::string>& digests) {
  nlohmann::json j = read_summary(case_dir(out_dir, i) + "/summary.json");
  std::map<std::string, std::string> keys;
  for (const auto& [k, v] : s.cases[static_cast<size_t>(i)].keys) keys[k] = v;
  const bool ok = j.is_object() && j.contains("failure") && j["failure"].is_null();
  const std::vector<double> row = case_row(s, i, keys, j, ok);
  const std::string digest = j.is_object() ? j.value("digest", "") : "";
  std::string cause = !j.is_object() ? "no summary.json" : ok ? "" : j["failure"].dump();
  for (auto& ch : cause)
    if (ch == '"') ch = '\'';
  digests.push_back(digest);
  char b[40];
  for (size_t c = 0; c < row.size(); ++c) {
    if (c <= s.key_names.size() && c > 0) {
      csv << ',' << keys[s.key_names[c - 1]];
    } else {
      std::snprintf(b, sizeof b, "%.17g", row[c]);
      csv << (c ? "," : "") << b;
    }
    table[c].push_back(row[c]);
  }
  csv << ',' << digest << ",\"" << cause << "\"\n";
  return ok;
}

// sweep.h5: the table's columns and the digests.
void write_table_h5(const Sweep& s, const std::string& out_dir,
                    const std::vector<std::string>& cols,
                    const std::vector<std::vector<double>>& table,
                    const std::vector<std::string>& digests) {
  const int n = static_cast<int>(s.cases.size());
  Hdf5File f(out_dir + "/sweep.h5",
             {{"sweep", s.file}, {"scenario", s.base_path}, {"scole_version", project_version()}});
  std::vector<Quantity> q;
  for (const auto& c : cols) q.push_back({c, "", {c}, {"-"}});
  Hdf5Table t(f, "/", q, std::max(1, n));
  std::vector<double> row(cols.size());
  for (int i = 0; i < n; ++i) {
    for (size_t c = 0; c < cols.size(); ++c) row[c] = table[c][static_cast<size_t>(i)];
    t.row(row.data());
  }
  t.flush();
  hdf5_strings(f, "digest", digests);
}

}  // namespace

int collect(const Sweep& s, const std::string& out_dir, std::ostream* progress) {
  const int n = static_cast<int>(s.cases.size());
  const std::vector<std::string> cols = table_columns(s);
  std::ofstream csv(out_dir + "/sweep.csv");
  if (!csv) throw std::runtime_error("cannot write " + out_dir + "/sweep.csv");
  for (size_t i = 0; i < cols.size(); ++i) csv << (i ? "," : "") << '"' << cols[i] << '"';
  csv << ",digest,failure\n";
  std::vector<std::vector<double>> table(cols.size());
  std::vector<std::string> digests;
  int missing = 0;
  for (int i = 0; i < n; ++i)
    if (!collect_case(s, out_dir, i, csv, table, digests)) ++missing;
  csv.close();
  if (!csv) throw std::runtime_error("write failed: " + out_dir + "/sweep.csv");
  if (hdf5_available()) write_table_h5(s, out_dir, cols, table, digests);
  if (!s.plot.empty()) plot_metrics(s, out_dir, cols, table);
  if (progress)
    *progress << "sweep: table of " << n << " cases: " << out_dir << "/sweep.csv"
              << (hdf5_available() ? ", sweep.h5" : "") << (s.plot.empty() ? "" : ", sweep.png")
              << (missing ? "; " : "")
              << (missing ? std::to_string(missing) + " failed or missing" : "") << std::endl;
  return missing;
}

namespace {
// Runs a command (argv, no shell), its stdout returned; throws on failure to start.
std::pair<int, std::string> run_command(const std::vector<std::string>& argv) {
  int fd[2];
  if (::pipe(fd) != 0) throw std::runtime_error("pipe failed");
  const pid_t pid = ::fork();
  if (pid < 0) throw std::runtime_error("fork failed");
  if (pid == 0) {
    ::dup2(fd[1], 1);
    ::close(fd[0]);
    ::close(fd[1]);
    std::vector<char*> a;
    for (const auto& s : argv) a.push_back(const_cast<char*>(s.c_str()));
    a.push_back(nullptr);
    ::execvp(a[0], a.data());
    std::fprintf(stderr, "cannot run %s\n", a[0]);
    ::_exit(127);
  }
  ::close(fd[1]);
  std::string out;
  char b[4096];
  for (ssize_t r; (r = ::read(fd[0], b, sizeof b)) > 0;) out.append(b, static_cast<size_t>(r));
  ::close(fd[0]);
  int status = 0;
  ::waitpid(pid, &status, 0);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : 128, out};
}

std::string quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}
}  // namespace

int run_slurm(const Sweep& s, const std::string& out, const SlurmOptions& o, std::ostream& os) {
  const std::string dir = fs::absolute(out).string();
  const std::string sd = dir + "/slurm";
  make_dirs(sd);
  const int n = static_cast<int>(s.cases.size());
  {
    std::ofstream a(sd + "/array.sh");
    a << "#!/bin/bash\n#SBATCH --job-name=scole-sweep\n#SBATCH --array=0-" << n - 1;
    if (o.max_parallel > 0) a << "%" << o.max_parallel;
    a << "\n#SBATCH --output=" << sd << "/case_%a.out\n";
    if (!o.partition.empty()) a << "#SBATCH --partition=" << o.partition << "\n";
    a << "exec " << quote(o.scole_exe) << " sweep " << quote(s.file) << " --case "
      << "\"$SLURM_ARRAY_TASK_ID\" --out " << quote(dir) << "\n";
    std::ofstream c(sd + "/collect.sh");
    c << "#!/bin/bash\n#SBATCH --job-name=scole-sweep-collect\n#SBATCH --output=" << sd
      << "/collect.out\n";
    if (!o.partition.empty()) c << "#SBATCH --partition=" << o.partition << "\n";
    c << "exec " << quote(o.scole_exe) << " sweep " << quote(s.file) << " --collect --out "
      << quote(dir) << "\n";
    if (!a || !c) throw std::runtime_error("write failed: " + sd);
  }
  auto [rc, id] = run_command({o.sbatch, "--parsable", sd + "/array.sh"});
  while (!id.empty() && (id.back() == '\n' || id.back() == '\r')) id.pop_back();
  if (rc != 0 || id.empty())
    throw std::runtime_error("sbatch of " + sd + "/array.sh failed (exit " + std::to_string(rc) +
                             ")");
  const std::string job = id.substr(0, id.find(';'));
  os << "sweep: " << n << " cases submitted as Slurm job array " << job << "\n" << std::flush;
  std::vector<std::string> collect = {o.sbatch, "--parsable", "--dependency=afterany:" + job};
  if (o.wait) collect.push_back("--wait");
  collect.push_back(sd + "/collect.sh");
  auto [rc2, id2] = run_command(collect);
  while (!id2.empty() && (id2.back() == '\n' || id2.back() == '\r')) id2.pop_back();
  if (!o.wait) {
    if (rc2 != 0) throw std::runtime_error("sbatch of " + sd + "/collect.sh failed");
    os << "sweep: the table follows as job " << id2 << ": " << dir << "/sweep.csv\n";
    return 0;
  }
  os << "sweep: Slurm jobs " << job << " and " << id2.substr(0, id2.find(';'))
     << " ended (collect exit " << rc2 << "): " << dir << "/sweep.csv\n";
  return rc2 == 0 ? 0 : 4;
}

}  // namespace scole::sweep
