#include "analysis/report.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstring>
#include <fstream>
#include <functional>
#include <iomanip>
#include <sstream>
#include <stdexcept>

#include "record/record.hpp"
#include "scenario/scenario.hpp"

namespace scole::report {

using plot::Figure;
using plot::Line;
using plot::Panel;
using plot::quoted;
using plot::quoted_file;

// ---- A run's record ------------------------------------------------------------------------

namespace {

nlohmann::json read_json(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::invalid_argument(path + ": cannot open");
  try {
    return nlohmann::json::parse(in);
  } catch (const std::exception& e) {
    throw std::invalid_argument(path + ": " + e.what());
  }
}

std::string fmt(double v, int prec = 3) {
  std::ostringstream o;
  o << std::setprecision(prec) << v;
  return o.str();
}

}  // namespace

Table read_table(const std::string& path, bool nan_ok) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::invalid_argument(path + ": cannot open the record");
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string text = ss.str();
  Table t;
  const char* p = text.data();
  const char* end = p + text.size();
  const char* eol = std::find(p, end, '\n');
  if (p == end) throw std::invalid_argument(path + ": empty record");
  for (const char* q = p; q <= eol && q < end;) {
    const char* c = std::find(q, eol, ',');
    t.names.emplace_back(q, c);
    q = c + 1;
    if (c == eol) break;
  }
  if (!t.names.empty() && !t.names.back().empty() && t.names.back().back() == '\r')
    t.names.back().pop_back();
  t.cols.assign(t.names.size(), {});
  p = eol == end ? end : eol + 1;
  std::size_t line = 1;
  while (p < end) {
    ++line;
    eol = std::find(p, end, '\n');
    if (eol == p) {
      p = eol + 1;
      continue;
    }
    // A row is complete only with its newline (a record cut mid-row is refused, not drawn).
    if (eol == end)
      throw std::invalid_argument(path + ": line " + std::to_string(line) +
                                  " is incomplete (no newline)");
    for (std::size_t i = 0; i < t.names.size(); ++i) {
      double v = 0;
      const auto r = std::from_chars(p, eol, v);
      if (r.ec != std::errc() || std::isinf(v) || (std::isnan(v) && !nan_ok))
        throw std::invalid_argument(path + ": line " + std::to_string(line) +
                                    " is malformed (column " + t.names[i] + ")");
      t.cols[i].push_back(v);
      p = r.ptr;
      if (i + 1 < t.names.size()) {
        if (p >= eol || *p != ',')
          throw std::invalid_argument(path + ": line " + std::to_string(line) +
                                      " has fewer columns than the header");
        ++p;
      }
    }
    if (p != eol && !(p + 1 == eol && *p == '\r'))
      throw std::invalid_argument(path + ": line " + std::to_string(line) +
                                  " has more columns than the header");
    p = eol + 1;
    ++t.rows;
  }
  return t;
}

Run::Run(const std::string& dir) : dir_(dir), record_(dir + "/record.csv") {
  summary_ = read_json(dir + "/summary.json");
  name_ = summary_.value("scenario", std::string("run"));
  Table t = read_table(record_, false);
  names_ = std::move(t.names);
  cols_ = std::move(t.cols);
  rows_ = t.rows;
  if (rows_ == 0) throw std::invalid_argument(record_ + ": no rows");
  if (summary_.contains("scenario_file") && summary_["scenario_file"].is_string()) {
    const std::string f = summary_["scenario_file"].get<std::string>();
    if (std::ifstream(f).good())
      setup_ = std::make_shared<const RunSetup>(make_setup(load_scenario(f)));
  }
}

bool Run::has(const std::string& c) const {
  return std::find(names_.begin(), names_.end(), c) != names_.end();
}

const std::vector<double>& Run::col(const std::string& c) const {
  const auto it = std::find(names_.begin(), names_.end(), c);
  if (it == names_.end()) throw std::invalid_argument(record_ + ": no column '" + c + "'");
  return cols_[static_cast<std::size_t>(it - names_.begin())];
}

Eigen::Vector3d Run::axis() const {
  if (setup_ && setup_->sc.maneuver.enabled) return setup_->sc.maneuver.axis.normalized();
  return Eigen::Vector3d::UnitX();
}

std::string Run::axis_name() const {
  const Eigen::Vector3d n = axis();
  static const char* names[] = {"x0 (roll)", "y0 (pitch)", "z0 (yaw)"};
  for (int i = 0; i < 3; ++i)
    if (std::abs(std::abs(n(i)) - 1.0) < 1e-12) return std::string(n(i) < 0 ? "-" : "") + names[i];
  return "(" + fmt(n.x()) + ", " + fmt(n.y()) + ", " + fmt(n.z()) + ")";
}

std::vector<double> Run::about_axis(const std::string& cx, const std::string& cy,
                                    const std::string& cz) const {
  const Eigen::Vector3d n = axis();
  std::vector<double> out(rows_, 0.0);
  const std::string c[3] = {cx, cy, cz};
  for (int d = 0; d < 3; ++d)
    if (n(d) != 0) {
      const std::vector<double>& v = col(c[d]);
      for (std::size_t i = 0; i < rows_; ++i) out[i] += n(d) * v[i];
    }
  return out;
}

// ---- The time-lapse ------------------------------------------------------------------------

namespace {

// The view along the maneuver axis: `into` points into the page, `right` and `up` span it.
struct View {
  Eigen::Vector3d into, right, up;
  std::string text;  // how the axes lie
  std::string right_name, up_name;
  int right_sign = 1;
};

View view_along(const Eigen::Vector3d& n) {
  int i = 0;
  n.cwiseAbs().maxCoeff(&i);
  View v;
  if (i == 0) {  // from behind (the paper's Figs. 5, 6)
    v = {Eigen::Vector3d::UnitX(),
         -Eigen::Vector3d::UnitY(),
         Eigen::Vector3d::UnitZ(),
         "view from behind: x0 into the page, y0 to the left, z0 up",
         "y0",
         "z0",
         -1};
  } else if (i == 1) {
    v = {Eigen::Vector3d::UnitY(),
         Eigen::Vector3d::UnitX(),
         Eigen::Vector3d::UnitZ(),
         "view along y0: y0 into the page, x0 to the right, z0 up",
         "x0",
         "z0",
         1};
  } else {
    v = {Eigen::Vector3d::UnitZ(),
         Eigen::Vector3d::UnitY(),
         Eigen::Vector3d::UnitX(),
         "view along z0: z0 into the page, y0 to the right, x0 up",
         "y0",
         "x0",
         1};
  }
  return v;
}

// Largest lag (during the acceleration) and largest forward bounce (during the deceleration):
// the extremes of the antenna's rotation relative to the shuttle about the maneuver axis.
std::pair<double, double> motion_extremes(const Run& r) {
  const RunSetup* s = r.setup();
  if (!s || !s->sc.maneuver.enabled || !r.has("antenna_rot_x0_rad")) return {-1, -1};
  const double T = s->command.duration(), half = s->command.switch_time();
  const std::vector<double> rel =
      r.about_axis("antenna_rot_x0_rad", "antenna_rot_y0_rad", "antenna_rot_z0_rad");
  const std::vector<double>& t = r.t();
  double lag = -1, bounce = -1, best_lag = 0, best_bounce = 0;
  for (std::size_t i = 0; i < t.size(); ++i) {
    const double a = std::abs(rel[i]);
    if (t[i] <= half && a > best_lag) best_lag = a, lag = t[i];
    if (t[i] > half && t[i] <= T + 0.5 && a > best_bounce) best_bounce = a, bounce = t[i];
  }
  return {lag, bounce};
}

}  // namespace

std::vector<double> timelapse_times(const Run& r, int frames) {
  const std::vector<double>& t = r.t();
  const double t_end = t.back();
  const RunSetup* s = r.setup();
  const double T = s && s->sc.maneuver.enabled ? s->command.duration() : 0.0;
  const double span = std::min(t_end, T > 0 ? T + std::max(1.0, 0.4 * T) : 3.0);
  const auto [lag, bounce] = motion_extremes(r);
  std::vector<double> times;
  for (int f = 0; f < frames; ++f) times.push_back(span * f / std::max(1, frames - 1));
  // The largest lag and forward bounce take the place of the nearest other frame after t = 0.
  for (double x : {lag, bounce}) {
    if (x < 0 || times.size() < 3) continue;
    std::size_t best = 1;
    for (std::size_t i = 1; i < times.size(); ++i)
      if (std::abs(times[i] - x) < std::abs(times[best] - x) && times[i] != lag) best = i;
    times[best] = x;
  }
  std::sort(times.begin(), times.end());
  // Round to the record's samples and drop repeats.
  const double dt = t.size() > 1 ? t[1] - t[0] : 1.0;
  for (double& x : times) x = std::round(x / dt) * dt;
  times.erase(std::unique(times.begin(), times.end(),
                          [dt](double a, double b) { return std::abs(a - b) < dt / 2; }),
              times.end());
  return times;
}

namespace {

// Each node's six displacement columns of the record (x, y, z in ft, rx, ry, rz in rad).
using NodeColumns = std::vector<std::array<const std::vector<double>*, 6>>;
NodeColumns node_columns(const Run& r, const Structure& st) {
  const int n = static_cast<int>(st.nodes.size());
  NodeColumns u(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i)
    for (int d = 0; d < 6; ++d)
      u[i][d] = &r.col("x_" + st.nodes[i].name + "_" + dir_name(d) + (d < 3 ? "_ft" : "_rad"));
  return u;
}

// Exaggeration: the largest of 1, 2, 5, 10, 20, ... that draws the largest displacement of
// the frames at most 3 ft long.
double exaggeration(const NodeColumns& u, const std::vector<std::size_t>& rows) {
  const int n = static_cast<int>(u.size());
  double worst = 1e-12;
  for (std::size_t k : rows)
    for (int i = 0; i < n; ++i)
      worst = std::max(worst, std::hypot((*u[i][0])[k], (*u[i][1])[k], (*u[i][2])[k]));
  double gain = 1;
  for (double g = 1; g * worst <= 3.0 && g < 1e9; g *= 10)
    for (double m : {1.0, 2.0, 5.0})
      if (m * g * worst <= 3.0) gain = m * g;
  return gain;
}

// The shuttle plate's corners: its planform from its inertia (Ixx = m b^2 / 12,
// Iyy = m a^2 / 12).
std::vector<Eigen::Vector3d> plate_corners(const RunSetup& s) {
  const Structure& st = s.fe.structure;
  double pa = 6, pb = 6;
  for (const auto& rb : st.rigid_bodies)
    if (rb.node == s.shuttle) {
      pb = std::sqrt(12 * rb.inertia_cm_slugft2(0, 0) / rb.mass_slug);
      pa = std::sqrt(12 * rb.inertia_cm_slugft2(1, 1) / rb.mass_slug);
    }
  const Eigen::Vector3d sp = st.nodes[s.shuttle].p_ft;
  return {sp + Eigen::Vector3d(-pa / 2, -pb / 2, 0), sp + Eigen::Vector3d(pa / 2, -pb / 2, 0),
          sp + Eigen::Vector3d(pa / 2, pb / 2, 0), sp + Eigen::Vector3d(-pa / 2, pb / 2, 0)};
}

struct Seg {
  Eigen::Vector2d a, b;
};
// One frame's drawing: every element, and the plate outline.
using Drawing = std::pair<std::vector<Seg>, std::vector<Seg>>;

// The structure at a record row, nominal or deformed, in view coordinates about the centre of
// mass, rotated by the maneuver's reference angle at its time.
struct Framer {
  const RunSetup& s;
  const NodeColumns& u;
  const View& v;
  Eigen::Vector3d c, axis;
  double gain;
  std::vector<Eigen::Vector3d> corners;

  Drawing operator()(std::size_t k, double t, bool deformed) const {
    const Structure& st = s.fe.structure;
    const Eigen::Vector3d sp = st.nodes[s.shuttle].p_ft;
    const Eigen::Matrix3d R = Eigen::AngleAxisd(s.reference.theta(t), axis).toRotationMatrix();
    auto place = [&](const Eigen::Vector3d& body) -> Eigen::Vector2d {
      const Eigen::Vector3d w = R * (body - c);
      return Eigen::Vector2d(w.dot(v.right), w.dot(v.up));
    };
    auto node = [&](int i) -> Eigen::Vector2d {
      Eigen::Vector3d p = st.nodes[i].p_ft;
      if (deformed) p += gain * Eigen::Vector3d((*u[i][0])[k], (*u[i][1])[k], (*u[i][2])[k]);
      return place(p);
    };
    std::vector<Seg> segs, plate;
    for (const auto& e : st.elements) segs.push_back({node(e.n1), node(e.n2)});
    const int sh = s.shuttle;
    const Eigen::Vector3d tr((*u[sh][0])[k], (*u[sh][1])[k], (*u[sh][2])[k]);
    const Eigen::Vector3d rot((*u[sh][3])[k], (*u[sh][4])[k], (*u[sh][5])[k]);
    for (std::size_t j = 0; j < corners.size(); ++j) {
      auto corner = [&](const Eigen::Vector3d& q) -> Eigen::Vector2d {
        return place(deformed ? Eigen::Vector3d(q + gain * (tr + rot.cross(q - sp))) : q);
      };
      plate.push_back({corner(corners[j]), corner(corners[(j + 1) % corners.size()])});
    }
    return std::make_pair(segs, plate);
  }
};

// Every frame, rigid and deformed.
using Frames = std::vector<std::array<Drawing, 2>>;

// The cells of the frames: one cell every frame fits in, in the columns whose page is nearest
// 1.9 times as wide as high.
struct Grid {
  Eigen::Vector2d lo{1e300, 1e300}, hi{-1e300, -1e300}, mid, ext;
  double W = 0, H = 0;
  int cols = 1, nrows = 1;
  // Cell f's offset.
  Eigen::Vector2d origin(int f) const {
    return Eigen::Vector2d((f % cols) * W, -(f / cols) * H) - mid;
  }
};
Grid grid_of(const Frames& frames) {
  Grid g;
  for (const auto& both : frames)
    for (const auto& fr : both)
      for (const auto* group : {&fr.first, &fr.second})
        for (const Seg& sg : *group) {
          for (int d = 0; d < 2; ++d) {
            g.lo(d) = std::min({g.lo(d), sg.a(d), sg.b(d)});
            g.hi(d) = std::max({g.hi(d), sg.a(d), sg.b(d)});
          }
        }
  g.mid = Eigen::Vector2d((g.lo(0) + g.hi(0)) / 2, (g.lo(1) + g.hi(1)) / 2);
  g.ext = Eigen::Vector2d(std::max(1.0, g.hi(0) - g.lo(0)), std::max(1.0, g.hi(1) - g.lo(1)));
  g.W = g.ext.x() * 1.2 + 1.0, g.H = g.ext.y() * 1.3 + 1.0;
  const int F = static_cast<int>(frames.size());
  double best = 1e300;
  for (int c2 = 1; c2 <= F; ++c2) {
    const int r2 = (F + c2 - 1) / c2;
    const double d = std::abs(std::log((c2 * g.W) / (r2 * g.H) / 1.9));
    if (d < best - 1e-9) best = d, g.cols = c2;
  }
  g.nrows = (F + g.cols - 1) / g.cols;
  return g;
}

// The frames' segments, each in its cell: the rigid frames (index 0) and the deformed ones
// (index 1) of gnuplot's data file.
void write_frames(const std::string& dat, const Frames& frames, const Grid& g,
                  const std::vector<double>& times) {
  const int F = static_cast<int>(frames.size());
  std::ofstream out(dat);
  out << std::setprecision(9);
  for (int d = 0; d < 2; ++d) {
    out << "# " << (d ? "deformed" : "rigid") << "\n";
    for (int f = 0; f < F; ++f) {
      const Eigen::Vector2d o0 = g.origin(f);  // the cell's offset
      out << "# frame " << f << " t = " << times[f] << " s: structure\n";
      for (const Seg& sg : frames[f][d].first)
        out << (o0 + sg.a).x() << " " << (o0 + sg.a).y() << "\n"
            << (o0 + sg.b).x() << " " << (o0 + sg.b).y() << "\n\n";
      out << "# frame " << f << " t = " << times[f] << " s: shuttle plate\n";
      for (const Seg& sg : frames[f][d].second)
        out << (o0 + sg.a).x() << " " << (o0 + sg.a).y() << "\n"
            << (o0 + sg.b).x() << " " << (o0 + sg.b).y() << "\n\n";
    }
    out << "\n";
  }
  out.close();
  if (!out) throw OutputError("write failed: " + dat);
}

// Each frame's time above its cell (and, under it, the extreme the instant is, if it is one:
// of the run named `of` when that is not this one); the axis triad and a scale bar in the
// first cell's lower left corner.
std::string frame_labels(const Grid& g, const View& v, const std::vector<double>& times,
                         std::pair<double, double> extremes, const std::string& of, double dt) {
  const auto [lag, bounce] = extremes;
  const double W = g.W, H = g.H;
  const Eigen::Vector2d &mid = g.mid, &ext = g.ext;
  std::ostringstream labels;
  for (int f = 0; f < static_cast<int>(times.size()); ++f) {
    const Eigen::Vector2d o0(g.origin(f)(0) + mid(0), g.origin(f)(1) + mid(1));
    const std::string text = "t = " + fmt(times[f], 3) + " s";
    std::string what;  // under the time: the instant's extreme, if it is one
    if (std::abs(times[f] - lag) < dt / 2) what = "(largest lag" + of + ")";
    if (std::abs(times[f] - bounce) < dt / 2) what = "(largest forward bounce" + of + ")";
    labels << "set label " << f + 1 << " " << quoted(text) << " at " << o0.x() << ","
           << o0.y() + ext.y() / 2 + 0.12 * H << " center font ',11'\n";
    if (!what.empty())
      labels << "set label " << 1000 + f << " " << quoted(what) << " at " << o0.x() << ","
             << o0.y() + ext.y() / 2 + 0.06 * H << " center font ',10'\n";
  }
  const Eigen::Vector2d base(g.origin(0)(0) + mid(0) - ext(0) / 2 - 0.05 * W,
                             g.origin(0)(1) + mid(1) - ext(1) / 2 - 0.08 * H);
  const double L = std::max(1.0, std::round(ext.y() / 6));
  const double sx = v.right_sign;  // the right_name axis points to the right (1) or left (-1)
  labels << "set arrow 1 from " << base.x() + (sx < 0 ? L : 0) << "," << base.y() << " to "
         << base.x() + (sx < 0 ? 0 : L) << "," << base.y() << " lw 1.5\n"
         << "set arrow 2 from " << base.x() + (sx < 0 ? L : 0) << "," << base.y() << " to "
         << base.x() + (sx < 0 ? L : 0) << "," << base.y() + L << " lw 1.5\n"
         << "set label 90 " << quoted(v.right_name) << " at "
         << base.x() + (sx < 0 ? -0.3 : L + 0.3) << "," << base.y() << (sx < 0 ? " right" : " left")
         << "\n"
         << "set label 91 " << quoted(v.up_name + " (arrows " + fmt(L) + " ft)") << " at "
         << base.x() + (sx < 0 ? L : 0) << "," << base.y() + L + 0.4 << " center\n";
  return labels.str();
}

}  // namespace

double timelapse(const Run& r, const TimelapseOptions& o) {
  const RunSetup* s = r.setup();
  if (!s) throw std::invalid_argument(r.dir() + "/summary.json: the scenario file is needed");
  const NodeColumns u = node_columns(r, s->fe.structure);
  const std::vector<double> times = o.times_s.empty() ? timelapse_times(r) : o.times_s;
  const double dt = s->sc.dt_s();
  std::vector<std::size_t> rows;
  for (double t : times)
    rows.push_back(std::min(r.rows() - 1, static_cast<std::size_t>(std::llround(t / dt))));
  const Eigen::Vector3d axis = r.axis();
  const View v = view_along(axis);
  const double gain = o.gain > 0 ? o.gain : exaggeration(u, rows);
  const Framer frame{*s, u, v, s->ma.mass.cm_ft, axis, gain, plate_corners(*s)};
  Frames frames;
  for (std::size_t f = 0; f < rows.size(); ++f)
    frames.push_back({frame(rows[f], times[f], false), frame(rows[f], times[f], true)});
  const Grid g = grid_of(frames);

  const auto extremes = motion_extremes(o.extremes_of ? *o.extremes_of : r);
  const std::string of = o.extremes_of && !o.extremes_name.empty() ? ", " + o.extremes_name : "";
  const std::string stem = o.png.substr(0, o.png.size() - 4);
  const std::string dat = stem + ".dat", gp = stem + ".gp";
  write_frames(dat, frames, g, times);
  const std::string labels = frame_labels(g, v, times, extremes, of, dt);
  const int px_w = 1800;
  const int px_h =
      std::clamp(static_cast<int>(px_w * g.nrows * g.H / (g.cols * g.W)) + 110, 420, 1600);
  std::ostringstream gs;
  gs << "set terminal pngcairo size " << px_w << "," << px_h << " noenhanced font ',10'\n"
     << "set output " << quoted_file(o.png) << "\nset size ratio -1\nunset key\nunset border\n"
     << "unset xtics\nunset ytics\nset lmargin 1\nset rmargin 1\nset bmargin 1\n"
     << "set title "
     << quoted(o.title + "; " + v.text +
               "; nominal rigid dashed, deformed solid, "
               "deformation x" +
               fmt(gain, 6))
     << " font ',12'\n"
     << labels << "set xrange [" << g.origin(0).x() + g.lo.x() - 0.1 * g.W << ":"
     << g.origin(g.cols - 1).x() + g.hi.x() + 0.1 * g.W << "]\nset yrange ["
     << g.origin((g.nrows - 1) * g.cols).y() + g.lo.y() - 0.15 * g.H << ":"
     << g.origin(0).y() + g.hi.y() + 0.2 * g.H << "]\nplot " << quoted_file(dat)
     << " index 0 with lines dt 2 lw 1 lc rgb 'gray50', " << quoted_file(dat)
     << " index 1 with lines lw 2 lc rgb 'blue'\n";
  plot::run_script(gs.str(), gp);
  return gain;
}

// ---- The figures of one run ----------------------------------------------------------------

Line line(const Run& r, const std::string& title, const std::vector<double>& y, double scale,
          const std::string& style) {
  Line l;
  l.title = title;
  l.x = r.t();
  l.y = y;
  if (scale != 1)
    for (double& v : l.y) v *= scale;
  l.style = style;
  return l;
}
Line line(const Run& r, const std::string& title, const std::string& col, double scale,
          const std::string& style) {
  return line(r, title, r.col(col), scale, style);
}

namespace {

const char* unit(int dir) { return dir < 3 ? "lbf" : "ftlbf"; }

// The maneuver's commanded profile (switched at samples or continuous) and its moment.
struct Profile {
  std::vector<double> theta, moment;
};
Profile command_profile(const Run& r) {
  const RunSetup& s = *r.setup();
  Profile p;
  const std::vector<double>& t = r.t();
  const bool discrete = s.sc.maneuver.discrete_switching;
  const double dt = s.sc.dt_s();
  for (double x : t) {
    p.theta.push_back(s.command.theta(x));
    const long long k = std::llround(x / dt);
    p.moment.push_back(discrete ? s.command.moment_at_step(k) : s.command.moment(x));
  }
  return p;
}

// A panel of more lines than can be told apart keeps the kMaxLines of largest peak magnitude,
// in their order; its x label says how many of how many, and where the rest are.
constexpr std::size_t kMaxLines = 8;
void keep_largest(Panel& panel, const std::string& file) {
  const std::size_t n = panel.lines.size();
  if (n <= kMaxLines) return;
  std::vector<double> peak(n, 0.0);
  for (std::size_t i = 0; i < n; ++i)
    for (double y : panel.lines[i].y)
      if (std::isfinite(y)) peak[i] = std::max(peak[i], std::abs(y));
  std::vector<std::size_t> order(n);
  for (std::size_t i = 0; i < n; ++i) order[i] = i;
  // Ties go to the earlier channel, so the choice does not depend on the sort.
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return peak[a] > peak[b]; });
  std::vector<bool> keep(n, false);
  for (std::size_t i = 0; i < kMaxLines; ++i) keep[order[i]] = true;
  std::vector<Line> kept;
  for (std::size_t i = 0; i < n; ++i)
    if (keep[i]) kept.push_back(std::move(panel.lines[i]));
  panel.lines = std::move(kept);
  panel.xlabel += "; the " + std::to_string(kMaxLines) + " of " + std::to_string(n) +
                  " channels of largest peak (all in " + file + ")";
}

// The noisy measurements the controllers saw (measurements.csv: step, t_s, then one column
// per sensor channel, NaN for a channel no controller reads): a panel per kind and unit with
// every channel some controller reads.
Figure sensors_figure(const std::string& dir, const std::string& name) {
  const Table t = read_table(dir + "/measurements.csv", true);
  const std::vector<std::string>& cols = t.names;
  const std::vector<std::vector<double>>& v = t.cols;
  Figure f{dir + "/sensors.png", name + ": sensor channels, as measured (noise included)", {}};
  if (cols.size() < 3) return f;  // no controller: no channel measured
  if (cols[0] != "step" || cols[1] != "t_s")
    throw std::invalid_argument(dir + "/measurements.csv: expected the columns step, t_s first");
  struct Kind {
    const char *tag, *quantity, *unit, *unit_text;
  };
  const Kind kinds[] = {{"_disp_", "displacement", "ft", "ft"},
                        {"_disp_", "rotation", "rad", "rad"},
                        {"_vel_", "velocity", "ft_per_s", "ft/s"},
                        {"_vel_", "angular rate", "rad_per_s", "rad/s"},
                        {"_acc_", "acceleration", "ft_per_s2", "ft/s^2"},
                        {"_acc_", "angular acceleration", "rad_per_s2", "rad/s^2"}};
  for (const Kind& k : kinds) {
    Panel panel{std::string("measured ") + k.quantity + " (" + k.unit_text + ")", {}};
    for (std::size_t i = 2; i < cols.size(); ++i) {
      const std::string& c = cols[i];
      const std::size_t at = c.find(k.tag);
      if (at == std::string::npos || c.substr(at + std::strlen(k.tag)) != k.unit) continue;
      bool read = false;
      for (double x : v[i]) read = read || !std::isnan(x);
      if (!read) continue;
      Line l;
      l.title = c.substr(0, at);
      l.x = v[1];
      l.y = v[i];
      l.style = "lw 1";
      panel.lines.push_back(std::move(l));
    }
    keep_largest(panel, "measurements.csv");
    if (!panel.lines.empty()) f.panels.push_back(std::move(panel));
  }
  return f;
}

// Draws a figure and reports it: `what` is the line `scole plot` prints for it.
using Draw = std::function<void(const Figure& f, const std::string& what)>;

void energy_figure(const Run& r, const std::string& dir, const Draw& draw) {
  Figure f{dir + "/energy.png", r.name() + ": energy of the perturbed motion", {}};
  f.panels.push_back(
      {"energy (ft lbf, log scale)",
       {line(r, "total (rigid-body perturbation and elastic modes)", "energy_total_ftlbf"),
        line(r, "vibrational (elastic modes)", "energy_elastic_ftlbf")},
       true});
  draw(f, "energy, total and vibrational");
}

// Forces and moments apart when the record keeps them apart (older records add them).
void effort_figure(const Run& r, const std::string& dir, const Draw& draw) {
  Figure f{dir + "/effort.png", r.name() + ": command effort, integral of |command| dt", {}};
  if (r.has("effort_force_lbf_s")) {
    f.panels.push_back(
        {"effort of the forces (lbf s)",
         {line(r, "vibration control", "effort_force_lbf_s"),
          line(r, "with the maneuver", "effort_total_force_lbf_s", 1, "lw 2 dt 2")}});
    f.panels.push_back(
        {"effort of the moments (ft lbf s)",
         {line(r, "vibration control", "effort_moment_ftlbf_s"),
          line(r, "with the maneuver", "effort_total_moment_ftlbf_s", 1, "lw 2 dt 2")}});
  } else {
    f.panels.push_back({"effort (lbf s and ft lbf s added)",
                        {line(r, "vibration control", "effort_lbf_s"),
                         line(r, "with the maneuver", "effort_total_lbf_s", 1, "lw 2 dt 2")}});
  }
  draw(f, "effort, forces and moments");
}

void antenna_rotation_figure(const Run& r, const std::string& dir, const Draw& draw) {
  Figure f{dir + "/antenna_rotation.png",
           r.name() + ": antenna (hub) rotation relative to the shuttle",
           {}};
  f.panels.push_back(
      {"antenna rotation (rad)",
       {line(r, "about x0", "antenna_rot_x0_rad"), line(r, "about y0", "antenna_rot_y0_rad"),
        line(r, "about z0", "antenna_rot_z0_rad")}});
  draw(f, "antenna rotation about x0, y0, z0");
}

// "x0" of "x0 (roll)".
std::string short_axis_name(const Run& r) {
  const std::string ax = r.axis_name();
  return ax.substr(0, ax.find(' '));
}

// The maneuver about its axis: the angle (reference, commanded, the shuttle's), the angle
// less the reference and the moment.
void maneuver_figure(const Run& r, const std::string& dir, const Draw& draw) {
  const RunSetup* s = r.setup();
  const std::string ax = r.axis_name(), axis_short = short_axis_name(r);
  const Profile p = command_profile(r);
  const double deg = 180 / M_PI;
  const std::vector<double> pert =
      r.about_axis("shuttle_rot_x0_rad", "shuttle_rot_y0_rad", "shuttle_rot_z0_rad");
  const std::vector<double>& ref = r.col("theta_ref_rad");
  std::vector<double> actual(ref.size()), cmd_err(ref.size());
  for (std::size_t i = 0; i < ref.size(); ++i) {
    actual[i] = ref[i] + pert[i];
    cmd_err[i] = p.theta[i] - ref[i];
  }
  const std::string how =
      s->sc.maneuver.discrete_switching ? "switched at samples" : "continuous switching";
  Figure f{dir + "/maneuver.png",
           r.name() + ": rotation about " + ax + ", " + fmt(s->sc.maneuver.angle_rad * deg) +
               " deg at M_max " + fmt(s->sc.maneuver.M_max_ftlb) + " ft lbf, " + how,
           {}};
  f.panels.push_back({"angle about " + axis_short + " (deg)",
                      {line(r, "reference (continuous)", ref, deg, "lw 2 dt 2"),
                       line(r, "commanded profile", p.theta, deg),
                       line(r, "shuttle (reference + perturbation)", actual, deg, "lw 1")}});
  f.panels.push_back(
      {"angle less the reference (deg)",
       {line(r, "commanded profile", cmd_err, deg), line(r, "shuttle perturbation", pert, deg)}});
  Panel m{"moment about " + axis_short + " (ft lbf)", {}};
  Line lm = line(r, "maneuver moment commanded", p.moment);
  lm.with = "steps";
  m.lines.push_back(lm);
  if (r.has("force_shuttle_rx_ftlbf"))
    m.lines.push_back(line(
        r, "shuttle actuators' output",
        r.about_axis("force_shuttle_rx_ftlbf", "force_shuttle_ry_ftlbf", "force_shuttle_rz_ftlbf"),
        1, "lw 1"));
  f.panels.push_back(m);
  draw(f, "maneuver about " + ax);
}

void shuttle_torque_figure(const Run& r, const std::string& dir, const Draw& draw) {
  const std::string ax = r.axis_name();
  Figure f{dir + "/shuttle_torque.png", r.name() + ": torque on the shuttle about " + ax, {}};
  Line c =
      line(r, "command",
           r.about_axis("cmd_shuttle_rx_ftlbf", "cmd_shuttle_ry_ftlbf", "cmd_shuttle_rz_ftlbf"));
  c.with = "steps";
  f.panels.push_back({"torque about " + short_axis_name(r) + " (ft lbf)",
                      {c, line(r, "actuator output",
                               r.about_axis("force_shuttle_rx_ftlbf", "force_shuttle_ry_ftlbf",
                                            "force_shuttle_rz_ftlbf"),
                               1, "lw 1")}});
  draw(f, "torque on the shuttle about " + ax);
}

// Every actuator's output (the largest twelve of each kind when there are more).
void actuators_figure(const Run& r, const std::string& dir, const Draw& draw) {
  const RunSetup* s = r.setup();
  Figure f{dir + "/actuators.png", r.name() + ": actuator outputs", {}};
  for (int moment = 0; moment < 2; ++moment) {
    std::vector<std::pair<double, std::size_t>> peak;
    for (std::size_t i = 0; i < s->actuators.size(); ++i) {
      const ActuatorSpec& a = s->actuators[i];
      if ((a.dir >= 3) != (moment == 1)) continue;
      const std::string c = "force_" + a.name + "_" + unit(a.dir);
      if (!r.has(c)) continue;
      double m = 0;
      for (double v : r.col(c)) m = std::max(m, std::abs(v));
      peak.push_back({-m, i});
    }
    if (peak.empty()) continue;
    std::stable_sort(peak.begin(), peak.end());
    const bool some = peak.size() > 12;
    if (some) peak.resize(12);
    Panel pa{
        std::string(moment ? "moment (ft lbf)" : "force (lbf)") + (some ? ", the 12 largest" : ""),
        {}};
    for (const auto& [m, i] : peak) {
      const ActuatorSpec& a = s->actuators[i];
      std::string t = a.name;
      if (a.failure != ActuatorSpec::Failure::None && a.fail_step >= 0)
        t += a.failure == ActuatorSpec::Failure::Dead ? " (dead" : " (stuck";
      if (a.failure != ActuatorSpec::Failure::None && a.fail_step >= 0)
        t += " from t = " + fmt(a.fail_step * s->sc.dt_s()) + " s)";
      pa.lines.push_back(line(r, t, "force_" + a.name + "_" + unit(a.dir), 1, "lw 1.5"));
    }
    f.panels.push_back(pa);
  }
  if (!f.panels.empty()) draw(f, "actuator outputs, forces and moments");
}

// Each failed actuator: its command against its output.
void failed_actuators_figure(const Run& r, const std::string& dir, const Draw& draw) {
  const RunSetup* s = r.setup();
  Figure ff{dir + "/failed_actuators.png", r.name() + ": failed actuators, command and output", {}};
  for (const ActuatorSpec& a : s->actuators) {
    if (a.failure == ActuatorSpec::Failure::None || a.fail_step < 0) continue;
    const std::string u = a.dir < 3 ? "lbf" : "ft lbf";
    const double tf = a.fail_step * s->sc.dt_s();
    Line c = line(r, "command", "cmd_" + a.name + "_" + unit(a.dir));
    c.with = "steps";
    ff.panels.push_back({a.name + " (" + u + ")",
                         {c, line(r, "output", "force_" + a.name + "_" + unit(a.dir), 1, "lw 1.5")},
                         false,
                         "time t (s)",
                         "set arrow 1 from " + fmt(tf, 9) + ", graph 0 to " + fmt(tf, 9) +
                             ", graph 1 nohead dt 3 lc rgb 'red'\nset label 1 " +
                             quoted(a.failure == ActuatorSpec::Failure::Dead ? " dead" : " stuck") +
                             " at " + fmt(tf, 9) + ", graph 0.92 tc rgb 'red'"});
  }
  if (!ff.panels.empty()) draw(ff, "failed actuators");
}

}  // namespace

std::vector<std::string> plot_run(const std::string& dir, std::ostream* log) {
  const Run r(dir);
  std::vector<std::string> written;
  const Draw draw = [&](const Figure& f, const std::string& what) {
    plot::draw(f);
    written.push_back(f.png);
    if (log) *log << "  " << f.png << ": " << what << std::endl;
  };
  const RunSetup* s = r.setup();
  energy_figure(r, dir, draw);
  effort_figure(r, dir, draw);
  antenna_rotation_figure(r, dir, draw);
  if (s && s->sc.maneuver.enabled) maneuver_figure(r, dir, draw);
  if (r.has("cmd_shuttle_rx_ftlbf") && r.has("cmd_shuttle_ry_ftlbf") &&
      r.has("cmd_shuttle_rz_ftlbf"))
    shuttle_torque_figure(r, dir, draw);
  if (s && !s->actuators.empty()) {
    actuators_figure(r, dir, draw);
    failed_actuators_figure(r, dir, draw);
  }
  if (std::ifstream(dir + "/measurements.csv").good()) {
    const Figure f = sensors_figure(dir, r.name());
    if (!f.panels.empty()) draw(f, "sensor channels as the controllers measured them");
  }
  if (s && r.has("x_" + s->fe.structure.nodes[0].name + "_x_ft")) {
    TimelapseOptions o;
    o.png = dir + "/timelapse.png";
    o.title = r.name() + ": time-lapse";
    const double g = timelapse(r, o);
    written.push_back(o.png);
    if (log) *log << "  " << o.png << ": time-lapse, deformation x" << g << std::endl;
  }
  return written;
}

}  // namespace scole::report
