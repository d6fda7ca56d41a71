// Figures and the results page: `scole plot DIR` draws a run's record (gnuplot, PNG), for any
// scenario: the maneuver's axis, its actuators, their failures; `scole paper` runs every
// Sec. VII case in process and writes one Markdown page that puts each of the paper's figures,
// drawn as the paper draws it, beside the paper's claim and the measured numbers.
#pragma once

#include <Eigen/Dense>
#include <memory>
#include <nlohmann/json.hpp>
#include <ostream>
#include <string>
#include <vector>

#include "analysis/plot.hpp"
#include "scenario/setup.hpp"

namespace scole::report {

// A CSV of numbers: the header's names, one column each. Every row ends its line and has as
// many fields as the header; an infinity is refused, and a NaN too unless nan_ok (a channel
// nobody measured). Throws std::invalid_argument naming the file and the line.
struct Table {
  std::vector<std::string> names;
  std::vector<std::vector<double>> cols;
  std::size_t rows = 0;
};
Table read_table(const std::string& path, bool nan_ok);

// A finished run's directory: summary.json, record.csv (by column) and, when its scenario
// file is still there, the run's setup. Throws std::invalid_argument naming the file when the
// record is missing or malformed.
class Run {
 public:
  explicit Run(const std::string& dir);
  const std::string& dir() const { return dir_; }
  const std::string& name() const { return name_; }
  const nlohmann::json& summary() const { return summary_; }
  bool has(const std::string& column) const;
  // Throws std::invalid_argument naming the record and the column.
  const std::vector<double>& col(const std::string& column) const;
  const std::vector<double>& t() const { return col("t_s"); }
  std::size_t rows() const { return rows_; }
  // Null when the record names no scenario file or it cannot be loaded.
  const RunSetup* setup() const { return setup_.get(); }
  // The maneuver's axis (unit, x0y0z0; x0 without a maneuver) and a name for it: "x0 (roll)".
  Eigen::Vector3d axis() const;
  std::string axis_name() const;
  // a . (cx, cy, cz) for three columns PREFIX{x0,y0,z0}SUFFIX (or PREFIX{rx,ry,rz}SUFFIX).
  std::vector<double> about_axis(const std::string& cx, const std::string& cy,
                                 const std::string& cz) const;

 private:
  std::string dir_, name_, record_;
  nlohmann::json summary_;
  std::vector<std::string> names_;
  std::vector<std::vector<double>> cols_;
  std::size_t rows_ = 0;
  std::shared_ptr<const RunSetup> setup_;
};

struct TimelapseOptions {
  std::string png;              // output file
  std::string title;            // the figure's title (the time-lapse's view is added)
  double gain = 0;              // deformation exaggeration; 0: chosen from this run
  std::vector<double> times_s;  // frames; empty: chosen where the motion is
  // The run whose largest lag and forward bounce label the frames (its name in the labels);
  // null: this run's own.
  const Run* extremes_of = nullptr;
  std::string extremes_name;
};
// The structure at several instants, viewed along the maneuver axis (from behind for a roll:
// x0 into the page, y0 to the left, z0 up): the nominal rigid outline dashed, the deformed
// structure solid, each frame labelled with its time. Returns the exaggeration used.
double timelapse(const Run& r, const TimelapseOptions& o);

// The frames where the motion is: evenly over the maneuver and a while after it, with the
// largest lag (acceleration) and the largest forward bounce (deceleration) among them.
std::vector<double> timelapse_times(const Run& r, int frames = 10);

// A line of a figure over the run's time: y (or the record's column col) times scale.
plot::Line line(const Run& r, const std::string& title, const std::vector<double>& y,
                double scale = 1, const std::string& style = "lw 2");
plot::Line line(const Run& r, const std::string& title, const std::string& col, double scale = 1,
                const std::string& style = "lw 2");

// Writes DIR's figures (see plot_run in report.cpp for the list); returns the files written.
// One line per figure goes to `log` when it is given.
std::vector<std::string> plot_run(const std::string& dir, std::ostream* log = nullptr);

// Runs the cases and writes OUT/paper.md with its figures. Returns the number of claims the
// measurements disagree with (0 when every finding is reproduced). One line per stage to log.
struct PaperOptions {
  bool full_order = false;  // also run every case at full order and compare (full_order_cases)
  // Non-empty: the page is also written there (docs/paper.md), its figures copied into the
  // folder beside it named after it (docs/paper/) and linked from there.
  std::string page;
};
int paper(const std::string& out_dir, std::ostream& log, const PaperOptions& o = {});

// A scenario run quasi-modal (as its file says) and at full order (every DOF, the exponential
// integrator), in process, into OUT/NAME_quasi_modal and OUT/NAME_full_order; steps > 0
// shortens both runs.
struct OrderComparison {
  struct Measures {
    double peak_energy = 0, final_energy = 0;            // ft lbf
    Eigen::Vector3d rotation = Eigen::Vector3d::Zero();  // antenna rotation peak x0 y0 z0, rad
  };
  std::string name;
  int dof = 0, modes = 0;
  Measures quasi, full;
  double max_rel_diff = 0;  // the largest of the five quantities' |full - quasi| / max(|.|)
  double full_steps_per_s = 0;
  // Empty when the run ended normally, else "failed at step K: cause" (its numbers are those
  // up to the failure).
  std::string quasi_failure, full_failure;
};
OrderComparison compare_orders(const std::string& name, const std::string& out_dir,
                               std::ostream& log, long long steps = 0);
// The largest rigid-body roll error of a recorded run (rad about x0), from the rigid rotation
// modes' coordinates: the attitude the maneuver's actuators left behind its reference.
double peak_rigid_roll_error(const Run& r);

// The Sec. VII scenarios `scole paper --full-order` checks.
std::vector<std::string> full_order_cases();

}  // namespace scole::report
