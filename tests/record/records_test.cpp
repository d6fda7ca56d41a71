// record.h5 beside record.csv (the same numbers, units, scenario text, measurements; a killed
// writer keeps its flushed blocks) and real-time pacing (the digest unchanged, lateness kept).
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "analysis/plot.hpp"
#include "record/hdf5_record.hpp"
#include "record/record.hpp"
#include "run/inprocess.hpp"
#include "run/pacing.hpp"
#include "scenario/setup.hpp"

#ifdef SCOLE_HAVE_HDF5
#include <hdf5.h>
#endif

namespace fs = std::filesystem;
using namespace scole;

namespace {

std::string temp_dir(const std::string& name) {
  const fs::path d =
      fs::temp_directory_path() / ("scole-records-" + std::to_string(::getpid())) / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d.string();
}

RunSetup default_setup(long long steps) {
  Scenario sc = load_scenario(resolve_scenario(default_scenario_name()));
  sc.steps = steps;
  return make_setup(sc);
}

// record.csv as columns by name.
std::map<std::string, std::vector<double>> read_csv(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  std::vector<std::string> names;
  std::stringstream hs(line);
  for (std::string c; std::getline(hs, c, ',');) names.push_back(c);
  std::map<std::string, std::vector<double>> cols;
  while (std::getline(in, line)) {
    std::stringstream ls(line);
    size_t i = 0;
    for (std::string c; std::getline(ls, c, ','); ++i)
      cols[names.at(i)].push_back(std::strtod(c.c_str(), nullptr));
  }
  return cols;
}

#ifdef SCOLE_HAVE_HDF5
struct H5 {
  hid_t f;
  explicit H5(const std::string& path) : f(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT)) {}
  ~H5() {
    if (f >= 0) H5Fclose(f);
  }
  // The dataset's values (row major) and its shape.
  std::vector<double> read(const std::string& name, std::vector<hsize_t>* shape = nullptr) const {
    const hid_t d = H5Dopen2(f, name.c_str(), H5P_DEFAULT);
    if (d < 0) return {};
    const hid_t s = H5Dget_space(d);
    hsize_t dims[2] = {0, 1};
    const int rank = H5Sget_simple_extent_dims(s, dims, nullptr);
    std::vector<double> v(dims[0] * (rank == 2 ? dims[1] : 1));
    if (!v.empty()) H5Dread(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data());
    if (shape) shape->assign(dims, dims + rank);
    H5Sclose(s);
    H5Dclose(d);
    return v;
  }
  std::string attr(const std::string& obj, const std::string& name) const {
    const hid_t a = H5Aopen_by_name(f, obj.c_str(), name.c_str(), H5P_DEFAULT, H5P_DEFAULT);
    if (a < 0) return "<missing>";
    const hid_t t = H5Aget_type(a);
    char* p = nullptr;
    H5Aread(a, t, &p);
    std::string out = p ? p : "";
    H5free_memory(p);
    H5Tclose(t);
    H5Aclose(a);
    return out;
  }
};

TEST(Hdf5Record, HoldsTheCsvNumbersWithUnitsScenarioAndMeasurements) {
  const RunSetup s = default_setup(150);
  const std::string dir = temp_dir("both");
  RunOptions o;
  o.out_dir = dir;
  o.record = RecordFormat::Both;
  const nlohmann::json j = run_inprocess(s, o);
  const auto csv = read_csv(dir + "/record.csv");
  const H5 h5(dir + "/record.h5");
  ASSERT_GE(h5.f, 0);
  // CSV holds each double in its shortest round-trip form: equal bit for bit.
  EXPECT_EQ(h5.read("/energy_total"), csv.at("energy_total_ftlbf"));
  EXPECT_EQ(h5.read("/t"), csv.at("t_s"));
  std::vector<hsize_t> shape;
  const std::vector<double> cmd = h5.read("/cmd", &shape);
  ASSERT_EQ(shape, (std::vector<hsize_t>{151, s.actuators.size()}));
  const std::string c0 =
      "cmd_" + s.actuators[0].name + "_" + (s.actuators[0].dir < 3 ? "lbf" : "ftlbf");
  for (size_t k = 0; k < 151; ++k) EXPECT_EQ(cmd[k * shape[1]], csv.at(c0)[k]) << k;
  EXPECT_EQ(h5.attr("/energy_total", "units"), "ft lbf");
  EXPECT_EQ(h5.attr("/t", "units"), "s");
  EXPECT_EQ(h5.attr("/", "scenario_text"), s.sc.text);
  EXPECT_EQ(h5.attr("/", "scole_version"), project_version());
  EXPECT_EQ(j["record_format"], "both");
  // The measurements: one row per step measured, every channel a per-node controller reads
  // (all collocated channels of the default scenario), and the same in measurements.csv.
  const std::vector<double> y = h5.read("/measurement/y", &shape);
  ASSERT_EQ(shape, (std::vector<hsize_t>{150, s.sensors.size()}));
  EXPECT_EQ(j["measurement_rows"], 150);
  for (double v : y) EXPECT_TRUE(std::isfinite(v));
  const auto mcsv = read_csv(dir + "/measurements.csv");
  EXPECT_EQ(h5.read("/measurement/step"), mcsv.at("step"));
  EXPECT_EQ(mcsv.size(), 2 + s.sensors.size());
  // Noisy: the measurement is not the truth when the scenario adds noise; here (no noise) the
  // first displacement channel at step 0 is the truth at rest, zero.
  EXPECT_EQ(y[0], 0.0);
}

TEST(Hdf5Record, HdfOnlyWritesNoCsvAndTheSameDigest) {
  const RunSetup s = default_setup(60);
  RunOptions a, b;
  a.out_dir = temp_dir("csv");
  b.out_dir = temp_dir("hdf5");
  b.record = RecordFormat::Hdf5;
  EXPECT_EQ(run_inprocess(s, a)["digest"], run_inprocess(s, b)["digest"]);
  EXPECT_FALSE(fs::exists(b.out_dir + "/record.csv"));
  EXPECT_TRUE(fs::exists(b.out_dir + "/record.h5"));
  EXPECT_FALSE(fs::exists(a.out_dir + "/record.h5"));
}

// A writer killed (SIGKILL: no destructor, no close) keeps every block it flushed: 250 rows
// in blocks of 100 leave 200 readable rows with their values.
TEST(Hdf5Record, KilledWriterKeepsItsFlushedBlocks) {
  const std::string path = temp_dir("killed") + "/record.h5";
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    Hdf5File f(path, {{"scenario", "killed"}});
    Hdf5Table t(f, "/", {{"a", "", {"a"}, {"s"}}, {"b", "", {"b0", "b1"}, {"ft", "rad"}}}, 100);
    for (int k = 0; k < 250; ++k) {
      const double row[3] = {double(k), 2.0 * k, -1.0 * k};
      t.row(row);
    }
    ::raise(SIGKILL);
  }
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFSIGNALED(status));
  const H5 h5(path);
  ASSERT_GE(h5.f, 0) << "a killed writer's file must open";
  std::vector<hsize_t> shape;
  const std::vector<double> a = h5.read("/a"), b = h5.read("/b", &shape);
  ASSERT_EQ(a.size(), 200u);
  ASSERT_EQ(shape, (std::vector<hsize_t>{200, 2}));
  for (int k = 0; k < 200; ++k) {
    EXPECT_EQ(a[k], k);
    EXPECT_EQ(b[2 * k + 1], -1.0 * k);
  }
}
#endif

TEST(RecordFormat, ParsesTheThreeNamesAndRejectsOthers) {
  EXPECT_EQ(record_format_from_string("csv"), RecordFormat::Csv);
  EXPECT_THROW(record_format_from_string("parquet"), std::invalid_argument);
  if (hdf5_available())
    EXPECT_EQ(record_format_from_string("both"), RecordFormat::Both);
  else
    EXPECT_THROW(record_format_from_string("hdf5"), std::invalid_argument);
}

// Paced at 20 x real time the run takes at least its simulated time / 20, every step gets a
// lateness, and the digest is the one of the run as fast as it goes.
TEST(Realtime, PacedRunHasTheSameDigestAndLateness) {
  const RunSetup s = default_setup(100);
  RunOptions fast, paced;
  paced.realtime = 20;
  const nlohmann::json a = run_inprocess(s, fast), b = run_inprocess(s, paced);
  EXPECT_EQ(a["digest"], b["digest"]);
  EXPECT_FALSE(a.contains("realtime"));
  ASSERT_TRUE(b.contains("realtime"));
  const auto& r = b["realtime"];
  EXPECT_EQ(r["steps"], 100);
  EXPECT_EQ(r["factor"], 20.0);
  EXPECT_GE(b["wall_s"].get<double>(), 100 * s.sc.dt_s() / 20);
  EXPECT_LE(r["late_p50_s"].get<double>(), r["late_max_s"].get<double>());
  EXPECT_LE(r["early_min_s"].get<double>(), r["late_p50_s"].get<double>());
  EXPECT_GE(r["misses"].get<long long>(), 0);
}

// The slots: step k may go at t0 + k dt / F; lateness is completion minus the slot's end.
TEST(Realtime, PacerSlotsAndLateness) {
  using namespace std::chrono;
  Pacer p(2.0, 10'000'000);  // dt 10 ms, twice real time: 5 ms slots
  const auto t0 = Pacer::Clock::time_point{} + seconds(100);
  p.start(t0);
  EXPECT_EQ(p.grantable(t0 - nanoseconds(1)), -1);
  EXPECT_EQ(p.grantable(t0), 0);
  EXPECT_EQ(p.grantable(t0 + microseconds(4999)), 0);
  EXPECT_EQ(p.grantable(t0 + milliseconds(5)), 1);
  EXPECT_EQ(p.slot_start(3), t0 + milliseconds(15));
  p.completed(0, t0 + milliseconds(4));   // due at 5 ms: 1 ms early
  p.completed(2, t0 + milliseconds(17));  // steps 1, 2 due at 10, 15 ms: 7 and 2 ms late
  const nlohmann::json j = p.summary();
  EXPECT_EQ(j["steps"], 3);
  EXPECT_EQ(j["misses"], 2);
  EXPECT_NEAR(j["late_max_s"].get<double>(), 0.007, 1e-12);
  EXPECT_NEAR(j["early_min_s"].get<double>(), -0.001, 1e-12);
  EXPECT_NEAR(j["late_p50_s"].get<double>(), 0.002, 1e-12);
  EXPECT_THROW(Pacer(-1, 1), std::invalid_argument);
}

}  // namespace

#include "campaigns/sweep.hpp"
#include "scenario/scenario_edit.hpp"

namespace {

std::string write_sweep(const std::string& name, const std::string& body) {
  const std::string path = temp_dir(name) + "/sweep.toml";
  std::ofstream(path) << body;
  return path;
}

const char* kSweep = R"([sweep]
scenario = "fig6_roll30_udc10"
steps = 40
[values]
"controller.R" = [0.01, 0.05]
[random]
seed = 11
cases = 2
"scenario.seed" = { uniform_int = [0, 1000] }
"sensors.noise_std" = { uniform = [0.0, 1e-4] }
)";

TEST(ScenarioEdit, SetsAndReadsDottedKeys) {
  const std::string text = "[scenario]\nname = \"a\"\n[[actuator]]\nname = \"x\"\nlimit = 1.0\n";
  std::string t = set_scenario_key(text, "controller.R", "0.5", "f");
  t = set_scenario_key(t, "actuator.0.limit", "2.5", "f");
  EXPECT_EQ(get_scenario_key(t, "controller.R", "f"), "0.5");
  EXPECT_EQ(get_scenario_key(t, "actuator.0.limit", "f"), "2.5");
  EXPECT_EQ(get_scenario_key(t, "scenario.name", "f"), "'a'");
  EXPECT_THROW(set_scenario_key(text, "actuator.3.limit", "1.0", "f"), std::invalid_argument);
  EXPECT_THROW(set_scenario_key(text, "scenario.name.x", "1.0", "f"), std::invalid_argument);
  EXPECT_THROW(set_scenario_key(text, "controller.R", "[1,", "f"), std::invalid_argument);
}

// [values] x [random]: 2 x 2 cases; the same seed draws the same cases.
TEST(Sweep, ExpandsCombinationsAndSeededDraws) {
  const sweep::Sweep a = sweep::load(write_sweep("expand_a", kSweep));
  const sweep::Sweep b = sweep::load(write_sweep("expand_b", kSweep));
  ASSERT_EQ(a.cases.size(), 4u);
  EXPECT_EQ(a.key_names,
            (std::vector<std::string>{"controller.R", "scenario.seed", "sensors.noise_std"}));
  for (size_t i = 0; i < 4; ++i) {
    EXPECT_EQ(a.cases[i].keys, b.cases[i].keys);
    EXPECT_EQ(a.cases[i].keys[0].second, i < 2 ? "0.01" : "0.05");
    const long long seed = std::stoll(a.cases[i].keys[1].second);
    EXPECT_TRUE(seed >= 0 && seed <= 1000) << seed;
    const double noise = std::stod(a.cases[i].keys[2].second);
    EXPECT_TRUE(noise >= 0 && noise <= 1e-4) << noise;
  }
  EXPECT_NE(a.cases[0].keys[1], a.cases[1].keys[1]);  // two draws, not one repeated
}

TEST(Sweep, BadFileNamesTheKey) {
  try {
    sweep::load(write_sweep(
        "bad",
        "[sweep]\nscenario = \"fig6_roll30_udc10\"\n[values]\n\"scenario.dt_s\" = [0.01, -1.0]\n"));
    FAIL() << "a case with dt_s < 0 must be refused";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("case 1"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("sweep.toml"), std::string::npos) << e.what();
  }
  EXPECT_THROW(sweep::load(write_sweep("bad2",
                                       "[sweep]\nscenario = \"fig6_roll30_udc10\"\n[random]\nseed "
                                       "= 1\ncases = 2\nx = { cauchy = [0, 1] }\n")),
               std::invalid_argument);
}

// The cases in parallel: the table's digest of each case is the one of its scenario run alone.
TEST(Sweep, LocalRunTableHasEachCasesDigest) {
  const std::string file = write_sweep("local", kSweep);
  const sweep::Sweep s = sweep::load(file);
  const std::string out = fs::path(file).parent_path().string() + "/out";
  EXPECT_EQ(sweep::run_local(s, out, 2, nullptr), 0);
  const auto table = [&] {
    std::ifstream in(out + "/sweep.csv");
    std::vector<std::string> digests;
    std::string line;
    std::getline(in, line);
    while (std::getline(in, line)) {
      const auto last = line.rfind(',');
      const auto before = line.rfind(',', last - 1);
      digests.push_back(line.substr(before + 1, last - before - 1));
    }
    return digests;
  }();
  ASSERT_EQ(table.size(), 4u);
  for (size_t i = 0; i < 4; ++i) {
    Scenario sc = parse_scenario(s.cases[i].scenario_text, s.base_path);
    sc.steps = 40;
    EXPECT_EQ(table[i], run_inprocess(make_setup(sc), RunOptions{})["digest"].get<std::string>())
        << i;
  }
  EXPECT_NE(table[0], table[1]);  // the seeds differ, so do the noisy runs
  if (hdf5_available()) {
    EXPECT_TRUE(fs::exists(out + "/sweep.h5"));
  }
}

// plot = [...]: sweep.png, a complete PNG, a panel per metric over the swept key, one point
// per case in its data file.
TEST(Sweep, PlotOfChosenMetricsOverTheSweptKey) {
  const std::string file = write_sweep("plot", R"([sweep]
scenario = "fig6_roll30_udc10"
steps = 20
plot = ["peak_energy", "effort"]
[values]
"controller.R" = [0.01, 0.02, 0.05]
)");
  const sweep::Sweep s = sweep::load(file);
  EXPECT_EQ(s.plot_x, "controller.R");
  const std::string out = fs::path(file).parent_path().string() + "/out";
  ASSERT_EQ(sweep::run_local(s, out, 2, nullptr), 0);
  const std::string png = out + "/sweep.png";
  ASSERT_TRUE(fs::exists(png));
  EXPECT_NO_THROW(plot::check_png(png));
  {
    std::ifstream in(png, std::ios::binary);
    char sig[8] = {};
    in.read(sig, 8);
    EXPECT_EQ(std::string(sig, 8), std::string("\x89PNG\r\n\x1a\n", 8));
  }
  // The data: two blocks (one per metric) of three points, x the three values of R.
  std::ifstream dat(out + "/sweep.dat");
  std::vector<std::vector<double>> xs(1);
  std::string line;
  while (std::getline(dat, line)) {
    if (line.empty()) {
      if (!xs.back().empty()) xs.emplace_back();
      continue;
    }
    if (line[0] == '#') continue;
    xs.back().push_back(std::stod(line));
  }
  if (xs.back().empty()) xs.pop_back();
  ASSERT_EQ(xs.size(), 2u);
  for (const auto& x : xs) EXPECT_EQ(x, (std::vector<double>{0.01, 0.02, 0.05}));
}

TEST(Sweep, PlotOfAnUnknownMetricNamesTheKey) {
  for (const char* body : {"[sweep]\nscenario = \"fig6_roll30_udc10\"\nplot = [\"energy\"]\n",
                           "[sweep]\nscenario = \"fig6_roll30_udc10\"\nplot = [\"effort\"]\n"
                           "plot_x = \"controller.q\"\n[values]\n\"controller.R\" = [0.01]\n"}) {
    try {
      sweep::load(write_sweep("badplot", body));
      ADD_FAILURE() << "accepted: " << body;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("'sweep.plot"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("sweep.toml"), std::string::npos) << e.what();
    }
  }
}

}  // namespace
