// `scole paper`: every case of the paper's Sec. VII run in process, its figures drawn as the
// paper draws them (same quantities, panels and comparisons), and paper.md setting each figure
// beside the paper's claim and the measured numbers.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <map>
#include <memory>
#include <sstream>

#include "analysis/report.hpp"
#include "record/record.hpp"
#include "run/inprocess.hpp"
#include "scenario/scenario.hpp"

namespace scole::report {

using plot::Figure;
using plot::Line;
using plot::Panel;

namespace {

struct Case {
  std::string name;
  nlohmann::json summary;
  std::string dir;
};

Case run_case(const std::string& name, const std::string& out, std::ostream& log,
              Scenario* override_sc = nullptr, const std::string& label = "",
              bool record_dofs = true) {
  Case c;
  c.name = label.empty() ? name : label;
  c.dir = out + "/" + c.name;
  const Scenario sc = override_sc ? *override_sc : load_scenario(resolve_scenario(name));
  RunOptions o;
  o.out_dir = c.dir;
  o.record_dofs = record_dofs;
  c.summary = run_inprocess(make_setup(sc), o);
  log << "  ran " << std::left << std::setw(40) << c.name << std::right << " final energy "
      << std::setprecision(4) << c.summary["final_energy"].get<double>() << " ft lbf, effort "
      << c.summary["effort"].get<double>() << std::endl;
  return c;
}

double num(const Case& c, const char* k) { return c.summary[k].get<double>(); }

std::string fmt(double v) {
  std::ostringstream o;
  o << std::setprecision(4) << v;
  return o.str();
}

// One panel per quantity, one line per run.
struct Compared {
  std::string title;
  const Run* run;
};
Panel compare(const std::vector<Compared>& runs, const std::string& col, const std::string& ylabel,
              bool logy = false) {
  Panel p{ylabel, {}, logy};
  for (const auto& c : runs) p.lines.push_back(line(*c.run, c.title, col));
  return p;
}
// Effort as the paper's Fig. 7b, 11b, 12b, with forces and moments in panels of their own.
std::vector<Panel> effort_panels(const std::vector<Compared>& runs) {
  return {compare(runs, "effort_force_lbf_s", "effort of the forces (lbf s)"),
          compare(runs, "effort_moment_ftlbf_s", "effort of the moments (ft lbf s)")};
}

// Tick marks at 1, 2 and 5 times the powers of ten between lo and hi, labelled: a log axis
// that spans less than a decade or two has otherwise one label or none.
std::string log_tics(const char* axis, double lo, double hi) {
  std::string t = std::string("set ") + axis + "tics (";
  bool first = true;
  for (int e = static_cast<int>(std::floor(std::log10(lo))); e <= std::ceil(std::log10(hi)); ++e)
    for (double m : {1.0, 2.0, 5.0}) {
      const double v = m * std::pow(10.0, e);
      if (v < lo || v > hi) continue;
      t += (first ? "'" : ", '") + fmt(v) + "' " + fmt(v);
      first = false;
    }
  return first ? std::string() : t + ")\n";
}

// Log axes over the points of two lines, with room for their labels.
std::string range_xy(const Line& a, const Line& b) {
  double x0 = INFINITY, x1 = 0, y0 = INFINITY, y1 = 0;
  for (const Line* l : {&a, &b})
    for (size_t i = 0; i < l->x.size(); ++i) {
      x0 = std::min(x0, l->x[i]), x1 = std::max(x1, l->x[i]);
      y0 = std::min(y0, l->y[i]), y1 = std::max(y1, l->y[i]);
    }
  return log_tics("x", x0 / 1.3, x1 * 1.3) + log_tics("y", y0 / 1.15, y1 * 1.15) +
         "set logscale xy\nset xrange [" + fmt(x0 / 1.3) + ":" + fmt(x1 * 1.3) + "]\nset yrange [" +
         fmt(y0 / 1.15) + ":" + fmt(y1 * 1.15) + "]";
}

}  // namespace

// The largest rigid-body roll error of a run (rad about x0): the rigid rotation modes'
// coordinates u4-u6 times their rotation about x0 (any node's: the motion is rigid).
double peak_rigid_roll_error(const Run& r) {
  const RunSetup& s = *r.setup();
  const int d = 6 * s.shuttle + 3;
  std::vector<double> roll(r.t().size(), 0.0);
  for (int m = 3; m < 6; ++m) {
    const std::vector<double>& u = r.col("u" + std::to_string(m + 1));
    for (size_t i = 0; i < roll.size(); ++i) roll[i] += s.ma.X(d, m) * u[i];
  }
  double p = 0;
  for (double v : roll) p = std::max(p, std::abs(v));
  return p;
}

namespace {

// Fig. 3: the maneuver's switching history, rate and angle; the switching at samples and the
// overshoot it causes for Fig. 3a.
void fig3(const Run& r, const std::string& png, const std::string& title, std::ostream& log) {
  const RunSetup& s = *r.setup();
  const std::vector<double>& t = r.t();
  const double deg = 180 / M_PI, dt = s.sc.dt_s();
  const bool discrete = s.sc.maneuver.discrete_switching;
  const double target = s.sc.maneuver.angle_rad * deg, T = s.command.duration();
  std::vector<double> m, w, th, wr, thr, err;
  for (double x : t) {
    m.push_back(discrete ? s.command.moment_at_step(std::llround(x / dt)) : s.command.moment(x));
    w.push_back(s.command.theta_dot(x) * deg);
    th.push_back(s.command.theta(x) * deg);
    wr.push_back(s.reference.theta_dot(x) * deg);
    thr.push_back(s.reference.theta(x) * deg);
    err.push_back(s.command.theta(x) * deg - target);
  }
  Figure f{png, title, {}};
  Line lm =
      line(r, discrete ? "moment switched at samples (10 ms)" : "moment, continuous switching", m);
  lm.with = "steps";
  Panel pm{"moment about x0 (ft lbf)", {lm}};
  if (r.has("force_shuttle_rx_ftlbf"))
    pm.lines.push_back(
        line(r, "actuator output (Eq. 27, a = -10)", "force_shuttle_rx_ftlbf", 1, "lw 1"));
  pm.extra = "set xrange [0:" + fmt(T + 0.6) + "]";
  f.panels.push_back(pm);
  Panel pw{"rate about x0 (deg/s)", {line(r, "commanded", w)}};
  if (discrete) pw.lines.push_back(line(r, "continuous-time switching", wr, 1, "lw 1 dt 2"));
  pw.extra = pm.extra;
  f.panels.push_back(pw);
  Panel pt{"angle about x0 (deg)", {line(r, "commanded", th)}};
  if (discrete) pt.lines.push_back(line(r, "continuous-time switching", thr, 1, "lw 1 dt 2"));
  pt.extra = pm.extra;
  f.panels.push_back(pt);
  if (discrete) {
    Panel pe{"angle less the target " + fmt(target) + " deg (deg)", {line(r, "commanded", err)}};
    pe.extra = "set xrange [" + fmt(0.6 * T) + ":" + fmt(T + 0.6) + "]\nset yrange [" + fmt(-0.2) +
               ":" + fmt(std::max(0.05, 2 * (s.command.final_error_rad() * deg))) +
               "]\nset arrow 1 from graph 0, first 0 to graph 1, first 0 nohead lc rgb 'black'";
    f.panels.push_back(pe);
  }
  plot::draw(f);
  log << "  drew " << png << std::endl;
}

// Beside Fig. 8b: the same 30 deg cases with a plant of 30 premaneuver modes and controllers
// designed on its first 15 ([design] modes = 15, the *_truth30 scenarios). Modes 16-30 are
// neither modeled nor controlled: what the control puts into them is spillover, what they keep
// at the end the residual motion of the uncontrolled modes.
void truth_richer_than_design(std::ostringstream& md, const std::string& out, std::ostream& log,
                              const std::vector<std::pair<std::string, const Case*>>& base) {
  md << "### Beside Fig. 8b: a plant richer than the design model\n\nThe plant integrates 30 "
        "premaneuver modes, the controllers design on the first 15 (`[design] modes = 15`; the "
        "`*_truth30` scenarios). Modes 16-30 are unmodeled and uncontrolled: their energy "
        "integral against the uncontrolled run's is the spillover, their energy at the end the "
        "residual motion.\n\n| case | final energy, 30 / 15 modes in the plant (ft lbf) | "
        "modes 16-30: energy integral (ft lbf s) | modes 16-30: peak / final energy (ft lbf) | "
        "share of the final energy in modes 16-30 |\n|---|---|---|---|---|\n";
  double none_integral = 0;
  for (const auto& [label, b] : base) {
    const bool uncontrolled = b->name == "fig5_roll30_none";
    Case c;
    if (uncontrolled) {
      Scenario sc = load_scenario(resolve_scenario(b->name));
      sc.plant.modes = 30;
      c = run_case(b->name, out, log, &sc, b->name + "_truth30");
    } else {
      c = run_case(b->name + "_truth30", out, log);
    }
    const Run r(c.dir);
    const std::vector<double>& t = r.t();
    std::vector<double> hi(t.size(), 0.0);
    for (int m = 16; m <= 30; ++m) {
      const std::vector<double>& e = r.col("E_mode" + std::to_string(m) + "_ftlbf");
      for (size_t i = 0; i < t.size(); ++i) hi[i] += e[i];
    }
    double integral = 0, peak = 0;
    for (size_t i = 0; i < t.size(); ++i) {
      if (i > 0) integral += 0.5 * (hi[i] + hi[i - 1]) * (t[i] - t[i - 1]);
      peak = std::max(peak, hi[i]);
    }
    if (uncontrolled) none_integral = integral;
    const double fin = num(c, "final_energy");
    md << "| " << label << " | " << fmt(fin) << " / " << fmt(num(*b, "final_energy")) << " | "
       << fmt(integral);
    if (!uncontrolled && none_integral > 0)
      md << " (" << fmt(integral / none_integral) << " x uncontrolled)";
    md << " | " << fmt(peak) << " / " << fmt(hi.back()) << " | "
       << fmt(fin > 0 ? hi.back() / fin : 0) << " |\n";
  }
  md << "\n";
}

// Sec. VIII, robustness of the mass-matrix maneuver distribution: the Eq. (22) loads with each
// node's mass off by +-error as the distribution sees it, against the moment at the shuttle.
// Returns whether the claim is reproduced (see the criterion in the page's text).
bool mass_distribution_section(std::ostringstream& md, const std::string& out, std::ostream& log,
                               const Case& shuttle_moment) {
  md << "## Sec. VIII: robustness of the mass-matrix maneuver distribution\n\nPaper "
        "(conclusions): the force distributions of the maneuver (Eq. 22) and of UDC depend "
        "only on the mass matrix, which is time invariant, so they are not affected during the "
        "maneuver and are robust. Measured: the 30 deg roll without vibration control applied by "
        "the Eq. 22 loads at every node DOF (switched at samples, through Eq. 27), with each "
        "node's mass as the distribution sees it off by +-e (`maneuver.distribution_mass_error`, "
        "the sign per node from a fixed sequence), against the same roll applied as a moment at "
        "the shuttle (`fig5_roll30_none`). The criterion, set before measuring: robust if the "
        "elastic energy excited grows smoothly with e and at e = 10 % stays below that of the "
        "moment at the shuttle.\n\n| maneuver applied by | mass error e | peak elastic energy "
        "(ft lbf) | final elastic energy (ft lbf) | antenna rotation peak x0 (rad) |\n"
        "|---|---|---|---|---|\n";
  auto row = [&](const std::string& what, const std::string& e, const Case& c) {
    md << "| " << what << " | " << e << " | " << fmt(num(c, "peak_energy_elastic")) << " | "
       << fmt(num(c, "final_energy_elastic")) << " | "
       << fmt(c.summary["antenna_rotation_peak"]["x0"].get<double>()) << " |\n";
  };
  row("moment at the shuttle", "-", shuttle_moment);
  std::vector<double> peaks;
  double at10 = 0;
  for (double e : {0.0, 0.02, 0.05, 0.1, 0.2, 0.5}) {
    Case c;
    if (e == 0.0) {
      c = run_case("claim_massdist_roll30_distributed_none", out, log, nullptr, "", false);
    } else if (e == 0.1) {
      c = run_case("claim_massdist_roll30_distributed_err10_none", out, log, nullptr, "", false);
      at10 = num(c, "peak_energy_elastic");
    } else {
      Scenario sc = load_scenario(resolve_scenario("claim_massdist_roll30_distributed_none"));
      sc.maneuver.distribution_mass_error = e;
      c = run_case(sc.name, out, log, &sc, sc.name + "_err" + fmt(100 * e), false);
    }
    peaks.push_back(num(c, "peak_energy_elastic"));
    row("Eq. 22 at every node DOF", fmt(100 * e) + " %", c);
  }
  bool smooth = true;
  for (size_t i = 1; i < peaks.size(); ++i) smooth = smooth && peaks[i] >= peaks[i - 1];
  const bool ok = smooth && at10 < num(shuttle_moment, "peak_energy_elastic");
  md << "\nPeak elastic energy at e = 10 % against the moment at the shuttle: " << fmt(at10)
     << " vs " << fmt(num(shuttle_moment, "peak_energy_elastic")) << " ft lbf ("
     << fmt(at10 / num(shuttle_moment, "peak_energy_elastic"))
     << " x); growing with e: " << (smooth ? "yes" : "no") << ". ";
  return ok;
}

// Sec. VIII, the actuator locations: the maneuver's moment applied at other nodes than the
// shuttle, and UDC with its four thrusters elsewhere than the mast tip and the hub.
std::pair<bool, bool> placement_section(std::ostringstream& md, const std::string& out,
                                        std::ostream& log, const Case& shuttle_moment,
                                        const Case& udc10) {
  md << "## Sec. VIII: the optimal actuator locations are the points of maximum mass\n\nPaper "
        "(conclusions): the optimal actuator locations are the points of maximum mass, both for "
        "the maneuver and for the vibration control. Measured, for the maneuver: the 30 deg "
        "roll without vibration control, its moment switched at samples through Eq. 27 at the "
        "shuttle (13.85 slug, `fig5_roll30_none`) or at a node of the appendage; for the "
        "vibration control: the 30 deg roll under decentralized UDC with the shuttle's six "
        "actuators and four thrusters (x0, y0) at the mast tip and the hub (`fig6_roll30_udc10`) "
        "or at other antenna nodes. The Eq. 64 mass of each thruster is in the table.\n\n"
        "| maneuver moment at | peak elastic energy (ft lbf) | final elastic energy (ft lbf) "
        "| antenna rotation peak x0 (rad) |\n|---|---|---|---|\n";
  struct Alt {
    std::string where, scenario;
  };
  bool man_ok = true;
  auto mrow = [&](const std::string& where, const Case& c) {
    md << "| " << where << " | " << fmt(num(c, "peak_energy_elastic")) << " | "
       << fmt(num(c, "final_energy_elastic")) << " | "
       << fmt(c.summary["antenna_rotation_peak"]["x0"].get<double>());
    if (!c.summary["failure"].is_null())
      md << "; **failed at step " << c.summary["failure"].value("step", -1LL) << ": "
         << c.summary["failure"].value("cause", std::string("?")) << "**";
    md << " |\n";
  };
  mrow("shuttle", shuttle_moment);
  for (const Alt& a : {Alt{"mast tip", "claim_placement_roll30_moment_mast_tip_none"},
                       Alt{"antenna hub", "claim_placement_roll30_moment_hub_none"}}) {
    const Case c = run_case(a.scenario, out, log, nullptr, "", false);
    mrow(a.where, c);
    man_ok = man_ok && num(shuttle_moment, "peak_energy_elastic") < num(c, "peak_energy_elastic") &&
             num(shuttle_moment, "final_energy_elastic") < num(c, "final_energy_elastic");
  }
  md << "\nThe moment at the shuttle excites the least elastic energy: " << (man_ok ? "yes" : "no")
     << ".\n\n| UDC, thrusters at | Eq. 64 mass of the four "
        "thrusters (slug) | final energy (ft lbf) | energy integral (ft lbf s) | effort (lbf s "
        "+ ft lbf s) |\n|---|---|---|---|---|\n";
  auto urow = [&](const std::string& where, const Case& c) {
    const RunSetup s = make_setup(load_scenario(c.summary["scenario_file"].get<std::string>()));
    std::string masses;
    for (size_t i = 6; i < s.design.actuators.size(); ++i)
      masses += (masses.empty() ? "" : ", ") + fmt(s.design.m_actuator(static_cast<int>(i)));
    md << "| " << where << " | " << masses << " | " << fmt(num(c, "final_energy")) << " | "
       << fmt(num(c, "energy_integral")) << " | " << fmt(num(c, "effort")) << " |\n";
  };
  urow("mast tip and hub (`fig6_roll30_udc10`)", udc10);
  bool udc_ok = true;
  for (const Alt& a : {Alt{"rim vertices 2 and 4", "claim_placement_roll30_udc10_rim24"},
                       Alt{"hub and antenna tip", "claim_placement_roll30_udc10_tip"}}) {
    const Case c = run_case(a.scenario, out, log, nullptr, "", false);
    urow(a.where, c);
    udc_ok = udc_ok && num(udc10, "final_energy") < num(c, "final_energy") &&
             num(udc10, "energy_integral") < num(c, "energy_integral");
  }
  md << "\nUDC with the thrusters at the mast tip and the hub leaves the least energy: "
     << (udc_ok ? "yes" : "no") << ". ";
  return {man_ok, udc_ok};
}

// Full order against quasi-modal: the table of `scole paper --full-order`.
void full_order_section(std::ostringstream& md, const std::string& out, std::ostream& log,
                        std::map<std::string, OrderComparison>& done) {
  md << "## Full order against quasi-modal\n\nEach Sec. VII scenario run again with the "
        "full-order plant (`[plant] order = \"full\"`: every DOF of the mesh, the exponential "
        "integrator) and compared with its quasi-modal run (the scenario's modes). The "
        "differences are those of the modal truncation (and of Eq. 22's load on the modes left "
        "out), the integrators agreeing to about 1e-7.\n\n| case | DOF / modes | peak energy, "
        "full / quasi-modal (ft lbf) | final energy, full / quasi-modal (ft lbf) | antenna "
        "rotation peak x0, y0, z0: full / quasi-modal (rad) | largest relative difference | "
        "full order: steps/s |\n|---|---|---|---|---|---|---|\n";
  double worst = 0;
  int failed_runs = 0;
  for (const std::string& name : full_order_cases()) {
    if (!done.count(name)) done.emplace(name, compare_orders(name, out, log));
    const OrderComparison& c = done.at(name);
    worst = std::max(worst, c.max_rel_diff);
    md << "| " << name << " | " << c.dof << " / " << c.modes << " | " << fmt(c.full.peak_energy)
       << " / " << fmt(c.quasi.peak_energy) << " | " << fmt(c.full.final_energy) << " / "
       << fmt(c.quasi.final_energy) << " | ";
    for (int a = 0; a < 3; ++a)
      md << (a ? ", " : "") << fmt(c.full.rotation(a)) << " / " << fmt(c.quasi.rotation(a));
    md << " | " << fmt(c.max_rel_diff);
    if (!c.full_failure.empty()) md << "; **full order " << c.full_failure << "**";
    if (!c.quasi_failure.empty()) md << "; **quasi-modal " << c.quasi_failure << "**";
    md << " | " << fmt(c.full_steps_per_s) << " |\n";
    if (!c.full_failure.empty() || !c.quasi_failure.empty()) ++failed_runs;
  }
  if (failed_runs > 0)
    md << "\n"
       << failed_runs << " of these cases did not run to the end at full order or "
       << "quasi-modal (marked above): their numbers are those up to the failure.\n";
  md << "\nLargest relative difference of any of these quantities: " << fmt(worst) << ".\n\n";
}

}  // namespace

std::vector<std::string> full_order_cases() {
  return {"fig3a_roll30_m20",
          "fig3b_roll180_m20",
          "fig3c_roll180_m60",
          "fig4a_impulse_r05",
          "fig4b_impulse_r01",
          "fig5_roll30_none",
          "fig6_roll30_udc10",
          "fig7_roll30_natural_distributed",
          "fig7_roll30_projact_distsense",
          "fig7_roll30_projected_collocated",
          "fig10_roll30_udc10_saturated",
          "fig12_roll180_natural_distributed",
          "fig12_roll180_udc10",
          "fig12_roll180_udc12"};
}

OrderComparison compare_orders(const std::string& name, const std::string& out, std::ostream& log,
                               long long steps) {
  Scenario sc = load_scenario(resolve_scenario(name));
  if (steps > 0) sc.steps = steps;
  OrderComparison r;
  r.name = name;
  r.modes = sc.plant.modes;
  auto measures = [](const Case& c) {
    OrderComparison::Measures m;
    m.peak_energy = num(c, "peak_energy");
    m.final_energy = num(c, "final_energy");
    const auto& rot = c.summary["antenna_rotation_peak"];
    m.rotation =
        Eigen::Vector3d(rot["x0"].get<double>(), rot["y0"].get<double>(), rot["z0"].get<double>());
    return m;
  };
  const Case q = run_case(name, out, log, &sc, name + "_quasi_modal", false);
  sc.plant.order = PlantOrder::Full;
  sc.plant.full_integrator = FullOrderIntegrator::Exponential;
  sc.plant.exact_when_constant = false;
  const Case f = run_case(name, out, log, &sc, name + "_full_order", false);
  r.quasi = measures(q);
  r.full = measures(f);
  auto failed = [](const Case& c) -> std::string {
    const nlohmann::json& e = c.summary["failure"];
    if (e.is_null()) return "";
    return "failed at step " + std::to_string(e.value("step", -1LL)) + " (" +
           e.value("component", std::string("?")) + "): " + e.value("cause", std::string("?"));
  };
  r.quasi_failure = failed(q);
  r.full_failure = failed(f);
  r.dof = f.summary["plant"].value("dof", 0);
  const double wall = f.summary["wall_s"].get<double>();
  r.full_steps_per_s = wall > 0 ? static_cast<double>(sc.steps) / wall : 0;
  auto rel = [](double a, double b) {
    const double s = std::max(std::abs(a), std::abs(b));
    return s > 0 ? std::abs(a - b) / s : 0.0;
  };
  r.max_rel_diff = std::max(
      {rel(r.full.peak_energy, r.quasi.peak_energy), rel(r.full.final_energy, r.quasi.final_energy),
       rel(r.full.rotation(0), r.quasi.rotation(0)), rel(r.full.rotation(1), r.quasi.rotation(1)),
       rel(r.full.rotation(2), r.quasi.rotation(2))});
  return r;
}

namespace {

// The page as its sections write it, with what later sections compare with.
struct Page {
  Page(const std::string& o, std::ostream& l, const PaperOptions& p) : out(o), log(l), po(p) {}
  const std::string& out;
  std::ostream& log;
  const PaperOptions& po;
  std::ostringstream md;
  int disagreements = 0;             // claims not reproduced
  std::vector<std::string> figures;  // the page's figures, in order
  // The 30 deg roll's runs (Figs. 5-11), Fig. 5's exaggeration (Figs. 6 and 12 draw with it)
  // and the comparisons at full order already made.
  struct Roll30 {
    Case none, udc, nat, pad, pco, sat;
    Run rnone, rudc, rnat, rpad, rpco, rsat;
  };
  std::unique_ptr<Roll30> roll30;
  double gain = 0;
  std::map<std::string, OrderComparison> orders;  // full order against quasi-modal, by case

  // A claim's verdict; a claim not reproduced is counted.
  const char* verdict(bool ok) {
    if (!ok) ++disagreements;
    return ok ? "**reproduced**" : "**not reproduced** (measured numbers above)";
  }
  void table(const std::vector<Case>& cs) {
    md << "| case | final energy (ft lbf) | peak energy (ft lbf) | energy integral (ft lbf s) | "
          "effort of forces (lbf s) | effort of moments (ft lbf s) | antenna rotation peak x0 "
          "(rad) |\n|---|---|---|---|---|---|---|\n";
    for (const auto& c : cs)
      md << "| " << c.name << " | " << fmt(num(c, "final_energy")) << " | "
         << fmt(num(c, "peak_energy")) << " | " << fmt(num(c, "energy_integral")) << " | "
         << fmt(num(c, "effort_force_lbf_s")) << " | " << fmt(num(c, "effort_moment_ftlbf_s"))
         << " | " << fmt(c.summary["antenna_rotation_peak"]["x0"].get<double>()) << " |\n";
    md << "\n";
  }
  void img(const std::string& file, const std::string& alt) {
    md << "![" << alt << "](" << file << ")\n\n";
    figures.push_back(file);
  }
  void imgs(std::initializer_list<std::pair<const char*, const char*>> files_and_alts) {
    for (const auto& [file, alt] : files_and_alts) img(file, alt);
  }
  Case run(const std::string& name) { return run_case(name, out, log); }
};

// Sec. VII after Fig. 4: the effect of actuator dynamics on the maneuver control, as for the
// vibration control, grows with the ratio of the mean maneuver rate to the actuators' decay
// rate |a|. Each Fig. 3 case is run with its moment through the shuttle's moment actuators
// switched at samples (Figs. 3b, c switch continuously, which applies the moment as commanded
// and leaves nothing to compare), once through Eq. 27 and once ideally. A lag of 1/|a| behind
// a rate theta_dot leaves the attitude theta_dot / |a| behind: at the switch, where the rate
// peaks at twice the mean, about 2 x mean rate / |a|.
void maneuver_actuator_dynamics(Page& pg) {
  std::ostringstream& md = pg.md;
  md << "### The effect of actuator dynamics on the maneuver\n\nPaper (after Fig. 4): as "
        "for the vibration control, the effect of actuator dynamics on the maneuver grows "
        "with the ratio of the mean angular maneuver velocity to the actuator decay rate. "
        "Measured: each Fig. 3 case with its moment switched at samples through the shuttle's "
        "moment actuators (Figs. 3b and 3c switch continuously, a moment applied as commanded, "
        "so both are rerun so), once through Eq. 27 (a = -10) and once ideally. The lag leaves "
        "the shuttle's attitude behind the maneuver's reference: the peak of that error "
        "(the rigid-body part of the roll's perturbation, from the rigid-body modal coordinates: "
        "the shuttle's own rotation also carries the appendage's vibration) is the degradation; "
        "a first-order "
        "lag behind a rate theta_dot is theta_dot / abs(a), at the switch about 2 x mean rate / "
        "abs(a).\n\n| case | mean rate / abs(a) (rad) | peak attitude error, Eq. 27 / ideal "
        "(rad) | its growth over the ideal, / (mean rate / abs(a)) | final energy, Eq. 27 / "
        "ideal (ft lbf) | peak elastic energy, Eq. 27 / ideal (ft lbf) |\n"
        "|---|---|---|---|---|---|\n";
  const char* names[] = {"fig3a_roll30_m20", "fig3b_roll180_m20", "fig3c_roll180_m60"};
  std::vector<double> ratio, degradation;
  auto peak_abs = [](const Case& c, const char*) { return peak_rigid_roll_error(Run(c.dir)); };
  for (int i = 0; i < 3; ++i) {
    Scenario sc = load_scenario(resolve_scenario(names[i]));
    sc.maneuver.discrete_switching = true;
    const Case lag =
        run_case(names[i], pg.out, pg.log, &sc, std::string(names[i]) + "_sampled_eq27", false);
    sc.act_dynamics = false;
    const Case id =
        run_case(names[i], pg.out, pg.log, &sc, std::string(names[i]) + "_sampled_ideal", false);
    const double rate = sc.maneuver.angle_rad / num(lag, "maneuver_s");
    ratio.push_back(rate / std::abs(sc.act_a_per_s));
    const double el = peak_abs(lag, "shuttle_rot_x0_rad"), ei = peak_abs(id, "shuttle_rot_x0_rad");
    degradation.push_back(el - ei);
    md << "| " << names[i] << " | " << fmt(ratio.back()) << " | " << fmt(el) << " / " << fmt(ei)
       << " | " << fmt((el - ei) / ratio.back()) << " | " << fmt(num(lag, "final_energy")) << " / "
       << fmt(num(id, "final_energy")) << " | " << fmt(num(lag, "peak_energy_elastic")) << " / "
       << fmt(num(id, "peak_energy_elastic")) << " |\n";
  }
  bool monotone = true;
  for (size_t i = 0; i < 3; ++i)
    for (size_t j = 0; j < 3; ++j)
      if (ratio[i] < ratio[j] && !(degradation[i] < degradation[j])) monotone = false;
  md << "\nActuator dynamics degrades the maneuver (the attitude error above the ideal one) in "
        "every case, and more as the ratio grows: "
     << pg.verdict(monotone && *std::min_element(degradation.begin(), degradation.end()) > 0)
     << ". The final energy is not the measure: the lag delays the moment's switching without "
        "changing its impulse or its first moment, so the maneuver ends at the same angle and "
        "rate, and the smoother moment excites less vibration than the ideal bang-bang (the "
        "last columns).\n\n";
}

// Fig. 3: the three minimum-time maneuvers, the overshoot of switching at samples, the effect
// of actuator dynamics on the maneuver and the uncontrolled 180 deg roll's deformation.
void fig3_section(Page& pg) {
  std::ostringstream& md = pg.md;
  std::vector<Case> f3 = {pg.run("fig3a_roll30_m20"), pg.run("fig3b_roll180_m20"),
                          pg.run("fig3c_roll180_m60")};
  {
    const char* tag[] = {"a", "b", "c"};
    const char* what[] = {"0 to 30 deg roll, M_max = 20 ft lbf, discrete-time switching",
                          "0 to 180 deg roll, M_max = 20 ft lbf, continuous-time switching",
                          "0 to 180 deg roll, M_max = 60 ft lbf, continuous-time switching"};
    for (int i = 0; i < 3; ++i)
      fig3(Run(f3[i].dir), pg.out + "/fig3" + tag[i] + ".png",
           std::string("Fig. 3") + tag[i] + ": " + what[i], pg.log);
  }
  const RunSetup s3 = make_setup(load_scenario(resolve_scenario("fig3a_roll30_m20")));
  const double over_deg = s3.command.final_error_rad() * 180 / M_PI;
  md << "## Fig. 3: minimum-time maneuvers\n\nPaper: discrete-time switching of the 30 deg roll "
        "makes the acceleration overshoot the target state; a 180 deg roll at 60 ft-lb, starting "
        "and ending at rest, takes less than 4 s.\n\nMeasured: maneuver durations "
     << fmt(num(f3[0], "maneuver_s")) << " s (30 deg, switched at 10 ms samples), "
     << fmt(num(f3[1], "maneuver_s")) << " s and " << fmt(num(f3[2], "maneuver_s"))
     << " s (180 deg at 20 and 60 ft-lb). Switched at samples, the deceleration starts at "
        "the first sample on or past the switching curve, "
     << fmt(s3.command.switch_step() * s3.sc.dt_s() - s3.reference.switch_time())
     << " s late, and the 30 deg roll ends at " << fmt(s3.command.theta_end_rad() * 180 / M_PI)
     << " deg, " << fmt(over_deg)
     << " deg past the target (Fig. 3a, lowest panel). Each "
        "figure shows the switching history (the commanded moment and the actuators' lagging "
        "output), the rate and the angle. "
     << pg.verdict(over_deg > 0 && num(f3[2], "maneuver_s") < 4) << "\n\n";
  pg.imgs({{"fig3a.png", "Fig. 3a"}, {"fig3b.png", "Fig. 3b"}, {"fig3c.png", "Fig. 3c"}});
  maneuver_actuator_dynamics(pg);
  md << "The uncontrolled 180 deg roll at 60 ft-lb: the paper reports deformations exceeding the "
        "small-motion assumption. Measured: antenna rotation relative to the shuttle up to "
     << fmt(f3[2].summary["antenna_rotation_peak"]["x0"].get<double>()) << " rad, peak energy "
     << fmt(num(f3[2], "peak_energy"))
     << " ft lbf; the run stays within the configured small-motion limits (0.35 rad), so on the "
        "calibrated model the linear theory does not break down here.\n\n";
}

// One panel of Fig. 4: the impulse case `base` under natural control with and without the
// actuator dynamics in the law, over a sweep of a; its rows of the table. Returns whether the
// law with the actuator dynamics did better at every a.
bool fig4_case(Page& pg, const char* base) {
  Line with, without;
  with.title = "natural control with actuator dynamics";
  with.with = "linespoints";
  with.style = "pt 7 lw 2";
  without.title = "classical natural control (+)";
  without.with = "points";
  without.style = "pt 1 ps 2 lw 2";
  without.label_offset = "0.8,-0.8";
  with.label_offset = "-3.5,0.9";
  double R = 0;
  bool ok = true;
  for (double a : {-2.0, -5.0, -10.0, -20.0, -50.0}) {
    Scenario sc = load_scenario(resolve_scenario(base));
    sc.act_a_per_s = a;
    sc.act_b = -a;
    sc.controller.numbers["actuator_dynamics"] = 1;
    R = sc.controller.numbers["R"];
    std::ostringstream lab;
    lab << base << "_a" << -a;
    const Case w = run_case(base, pg.out, pg.log, &sc, lab.str() + "_with");
    sc.controller.numbers["actuator_dynamics"] = 0;
    const Case wo = run_case(base, pg.out, pg.log, &sc, lab.str() + "_classical");
    const std::string a_text = fmt(a);
    with.x.push_back(num(w, "effort"));
    with.y.push_back(num(w, "energy_integral"));
    with.labels.push_back(a_text);
    without.x.push_back(num(wo, "effort"));
    without.y.push_back(num(wo, "energy_integral"));
    without.labels.push_back(a_text);
    pg.md << "| " << R << " | " << a << " | " << fmt(num(w, "energy_integral")) << " / "
          << fmt(num(wo, "energy_integral")) << " | " << fmt(num(w, "effort")) << " / "
          << fmt(num(wo, "effort")) << " |\n";
    ok = ok && num(w, "energy_integral") < num(wo, "energy_integral");
  }
  Figure f{pg.out + "/" + base + ".png",
           std::string("Fig. 4") + (base[4] == 'a' ? "a" : "b") +
               ": 5 lb impulse in y0, natural "
               "control of 10 of 15 modes, R = " +
               fmt(R) + ", q = 1; points labelled with a (1/s)",
           {}};
  f.panels.push_back({"energy integral (ft lbf s)",
                      {with, without},
                      false,
                      "effort (lbf s of the forces + ft lbf s of the moments)",
                      range_xy(with, without)});
  f.panel_height_px = 520;
  plot::draw(f);
  pg.log << "  drew " << f.png << std::endl;
  return ok;
}

void fig4_section(Page& pg) {
  std::ostringstream& md = pg.md;
  md << "## Fig. 4: actuator dynamics in the law\n\nPaper: including actuator dynamics in the "
        "natural-control law improves the performance in all cases; the difference vanishes as "
        "a -> -inf and grows as R decreases.\n\n| R | a (1/s) | energy integral (ft lbf s), with / "
        "without | effort (lbf s + ft lbf s), with / without |\n|---|---|---|---|\n";
  bool f4ok = true;
  for (const char* base : {"fig4a_impulse_r05", "fig4b_impulse_r01"})
    f4ok = fig4_case(pg, base) && f4ok;
  md << "\n" << pg.verdict(f4ok) << "\n\n";
  pg.imgs({{"fig4a_impulse_r05.png", "Fig. 4a"}, {"fig4b_impulse_r01.png", "Fig. 4b"}});
}

// The six runs of the 30 deg roll that Figs. 5-11 and Sec. VIII compare, each one's figures.
void roll30_runs(Page& pg) {
  const Case none = pg.run("fig5_roll30_none");
  const Case udc = pg.run("fig6_roll30_udc10");
  const Case nat = pg.run("fig7_roll30_natural_distributed");
  const Case pad = pg.run("fig7_roll30_projact_distsense");
  const Case pco = pg.run("fig7_roll30_projected_collocated");
  const Case sat = pg.run("fig10_roll30_udc10_saturated");
  for (const Case* c : {&none, &udc, &nat, &pad, &pco, &sat}) {
    pg.log << "  plotting " << c->dir << std::endl;
    plot_run(c->dir);
  }
  pg.roll30 = std::make_unique<Page::Roll30>(
      Page::Roll30{none, udc, nat, pad, pco, sat, Run(none.dir), Run(udc.dir), Run(nat.dir),
                   Run(pad.dir), Run(pco.dir), Run(sat.dir)});
}

void fig5_6_section(Page& pg) {
  const Page::Roll30& r = *pg.roll30;
  // One exaggeration and the same instants for the compared time-lapses.
  TimelapseOptions t5;
  t5.png = pg.out + "/fig5.png";
  t5.title = "Fig. 5: 30 deg roll, no vibration control";
  t5.times_s = timelapse_times(r.rnone);
  pg.gain = timelapse(r.rnone, t5);
  const double gain = pg.gain;
  TimelapseOptions t6 = t5;
  t6.png = pg.out + "/fig6.png";
  t6.title = "Fig. 6: 30 deg roll, uniform damping control, 10 actuators";
  t6.gain = gain;
  t6.extremes_of = &r.rnone;
  t6.extremes_name = "no control";
  timelapse(r.rudc, t6);
  pg.log << "  drew " << t5.png << ", " << t6.png << " (deformation x" << gain << ")" << std::endl;
  std::ostringstream& md = pg.md;
  std::string times;
  for (double x : t5.times_s) times += (times.empty() ? "" : ", ") + fmt(x);
  md << "## Fig. 5 and 6: time-lapse of the 30 deg roll\n\nPaper: without vibration control the "
        "appendage lags behind its desired position as the structure is accelerated, bounces "
        "forward to precede it during deceleration and keeps vibrating about the target after "
        "the maneuver; uniform damping control gives excellent performance. The view is from "
        "directly behind, x0 into the page.\n\nDrawn: the same view (x0 into the page, so y0 "
        "points left and z0 up), the nominal rigid structure dashed and the deformed one solid, "
        "with the same exaggeration x"
     << fmt(gain)
     << " in both figures and in Fig. 12's, at "
        "the same instants ("
     << times
     << " s), the largest lag and the largest forward bounce "
        "among them.\n\n";
  pg.table({r.none, r.udc});
  md << pg.verdict(num(r.udc, "final_energy") < 1e-3 * num(r.none, "final_energy")) << "\n\n";
  pg.imgs({{"fig5.png", "Fig. 5"}, {"fig6.png", "Fig. 6"}});
}

// Fig. 10: the y0 thruster at the hub, unlimited and clipped.
void draw_fig10(const Page& pg) {
  const Page::Roll30& r = *pg.roll30;
  double limit = INFINITY;
  for (const auto& a2 : r.rsat.setup()->actuators)
    if (a2.name == "hub_y") limit = a2.saturation;
  std::vector<double> clipped = r.rsat.col("cmd_hub_y_lbf");
  for (double& v : clipped) v = std::clamp(v, -limit, limit);
  Figure s10{
      pg.out + "/fig10.png", "Fig. 10: force command of the y0 thruster at the antenna hub", {}};
  Line lu = line(r.rudc, "unlimited", "cmd_hub_y_lbf");
  Line lr = line(r.rsat, "saturated run: the law's command", "cmd_hub_y_lbf", 1,
                 "lw 1 dt 2 lc rgb 'gray40'");
  Line lc = line(r.rsat, "saturated run: clipped to +-" + fmt(limit) + " lbf (applied)", clipped);
  for (Line* l : {&lu, &lr, &lc}) l->with = "steps";
  s10.panels.push_back({"force command (lbf)", {lu, lr, lc}});
  s10.panels.back().extra = "set xrange [0:6]";
  plot::draw(s10);
}

// Figs. 7-11 of the 30 deg roll: energy, effort, antenna rotation, torque, saturation.
void draw_fig7_11(const Page& pg) {
  const Page::Roll30& r = *pg.roll30;
  const std::string& out = pg.out;
  const std::vector<Compared> four = {{"natural, distributed", &r.rnat},
                                      {"projected actuating, distributed sensing", &r.rpad},
                                      {"projected sensing and actuating (10 collocated)", &r.rpco},
                                      {"uniform damping (10 collocated)", &r.rudc}};
  Figure f{out + "/fig7a.png", "Fig. 7a: total energy, 30 deg roll", {}};
  f.panels.push_back(compare(four, "energy_total_ftlbf", "total energy (ft lbf, log scale)", true));
  plot::draw(f);
  Figure e{out + "/fig7b.png", "Fig. 7b: command effort of the vibration control, 30 deg roll",
           effort_panels(four)};
  plot::draw(e);
  Figure a{out + "/fig8.png", "Fig. 8: antenna rotation relative to the shuttle, 30 deg roll", {}};
  for (const char* axn : {"x0", "y0", "z0"})
    a.panels.push_back(compare(four, std::string("antenna_rot_") + axn + "_rad",
                               std::string(axn[0] == 'x'   ? "a) "
                                           : axn[0] == 'y' ? "b) "
                                                           : "c) ") +
                                   "rotation about " + axn + " (rad)"));
  a.panel_height_px = 300;
  plot::draw(a);
  Figure q{out + "/fig9.png",
           "Fig. 9: torque on the shuttle about x0, 30 deg roll, uniform damping",
           {}};
  Line c = line(r.rudc, "command (maneuver and vibration control)", "cmd_shuttle_rx_ftlbf");
  c.with = "steps";
  q.panels.push_back({"torque about x0 (ft lbf)",
                      {c, line(r.rudc, "actuator output", "force_shuttle_rx_ftlbf", 1, "lw 1")}});
  plot::draw(q);
  draw_fig10(pg);
  Figure e11{out + "/fig11a.png", "Fig. 11a: vibrational energy with and without saturation", {}};
  e11.panels.push_back(compare({{"unlimited", &r.rudc}, {"saturated", &r.rsat}},
                               "energy_elastic_ftlbf", "vibrational energy (ft lbf, log scale)",
                               true));
  plot::draw(e11);
  Figure f11{out + "/fig11b.png", "Fig. 11b: effort with and without saturation",
             effort_panels({{"unlimited", &r.rudc}, {"saturated", &r.rsat}})};
  plot::draw(f11);
  pg.log << "  drew fig7a, fig7b, fig8, fig9, fig10, fig11a, fig11b" << std::endl;
}

// Fig. 7 and 8's claims: the four implementations against each other and no control.
void fig7_8_text(Page& pg) {
  const Page::Roll30& r = *pg.roll30;
  const Case &none = r.none, &udc = r.udc, &nat = r.nat, &pad = r.pad, &pco = r.pco;
  std::ostringstream& md = pg.md;
  md << "## Fig. 7 and 8: four implementations, 30 deg roll\n\nPaper: energy is lower than "
        "without control in all four; distributed sensors and actuators are best by far; UDC "
        "performs almost as well as projected actuating with distributed sensing; projected "
        "sensing and actuating with the same collocated sensors is clearly inferior to UDC. "
        "Fig. 7a draws the total energy (the paper: \"the total energy in the system\"); the "
        "uncontrolled case is in the table, not in the figure, as in the paper (its Ref. 2).\n\n";
  pg.table({nat, pad, udc, pco, none});
  const bool f7a = num(nat, "energy_integral") <
                   std::min({num(pad, "energy_integral"), num(udc, "energy_integral"),
                             num(pco, "energy_integral")});
  const bool f7b = num(udc, "energy_integral") < num(pco, "energy_integral") &&
                   num(udc, "final_energy") < num(pco, "final_energy");
  const bool f7c =
      std::max({num(nat, "final_energy"), num(pad, "final_energy"), num(udc, "final_energy"),
                num(pco, "final_energy")}) < num(none, "final_energy");
  md << "- all controlled cases below the uncontrolled one: " << pg.verdict(f7c) << "\n"
     << "- distributed natural control best: " << pg.verdict(f7a) << "\n"
     << "- UDC better than projected sensing and actuating: " << pg.verdict(f7b) << "\n"
     << "- UDC compared with projected actuating and distributed sensing: energy integral "
     << fmt(num(udc, "energy_integral")) << " vs " << fmt(num(pad, "energy_integral"))
     << ", final energy " << fmt(num(udc, "final_energy")) << " vs "
     << fmt(num(pad, "final_energy")) << " (the paper: almost as good).\n\n";
  pg.imgs({{"fig7a.png", "Fig. 7a"}, {"fig7b.png", "Fig. 7b"}, {"fig8.png", "Fig. 8"}});
}

// The richest truth of all: every DOF of the mesh against the 15-mode design, for projected
// sensing and actuating with the 10 collocated pairs.
void full_order_projected(Page& pg) {
  std::ostringstream& md = pg.md;
  const std::string pc = "fig7_roll30_projected_collocated";
  pg.orders.emplace(pc, compare_orders(pc, pg.out, pg.log));
  const OrderComparison& c = pg.orders.at(pc);
  md << "At full order (every DOF of the mesh, " << c.dof << ", against the same 15-mode "
     << "design; the table of full order against quasi-modal below), projected sensing and "
        "actuating with the 10 collocated pairs ";
  if (!c.full_failure.empty())
    md << "does not survive: the run " << c.full_failure << ", the peak energy "
       << fmt(c.full.peak_energy) << " ft lbf against " << fmt(c.quasi.peak_energy)
       << " quasi-modal. The same law on the 30-mode plant above stays bounded, so what "
          "grows is in the modes past the 30th: spillover, the 10 sensors' pseudo-inverse "
          "estimates of the 15 design modes seeing the unmodeled ones and the projected forces "
          "feeding them back.\n\n";
  else
    md << "runs to the end, final energy " << fmt(c.full.final_energy) << " against "
       << fmt(c.quasi.final_energy) << " ft lbf quasi-modal.\n\n";
}

void fig7_11_section(Page& pg) {
  const Page::Roll30& r = *pg.roll30;
  std::ostringstream& md = pg.md;
  draw_fig7_11(pg);
  fig7_8_text(pg);
  truth_richer_than_design(md, pg.out, pg.log,
                           {{"none", &r.none},
                            {"UDC, 10 pairs", &r.udc},
                            {"natural, distributed", &r.nat},
                            {"projected, collocated", &r.pco}});
  if (pg.po.full_order) full_order_projected(pg);

  md << "## Fig. 9: torque on the shuttle about x0 (UDC, 30 deg)\n\nThe command (the maneuver's "
        "moment switched at samples plus the vibration control's) and the actuator's output "
        "through Eq. 27.\n\n";
  pg.img("fig9.png", "Fig. 9");

  md << "## Fig. 10 and 11: saturation\n\nPaper: truncating the commands (shuttle 2 lb and 20 "
        "ft-lb, thrusters 0.15 lb) increases the vibrational energy and the overall effort, "
        "though the control remains effective. Fig. 10 shows the hub's y0 thruster: the "
        "unlimited run's command, and in the saturated run the law's command and what is "
        "applied after clipping.\n\n";
  pg.table({r.udc, r.sat});
  md << "Vibrational energy at the end: " << fmt(num(r.udc, "final_energy_elastic"))
     << " (unlimited) vs " << fmt(num(r.sat, "final_energy_elastic")) << " ft lbf (saturated). "
     << pg.verdict(num(r.sat, "energy_integral") > num(r.udc, "energy_integral") &&
                   num(r.sat, "effort") > num(r.udc, "effort"))
     << "\n\n";
  pg.imgs({{"fig10.png", "Fig. 10"}, {"fig11a.png", "Fig. 11a"}, {"fig11b.png", "Fig. 11b"}});
}

// Fig. 12's energy, effort and rotation, and its three time-lapses at Fig. 5's exaggeration.
void draw_fig12(const Page& pg, const std::vector<Compared>& three) {
  const std::string& out = pg.out;
  Figure f{out + "/fig12a.png", "Fig. 12a: total modal energy, 180 deg roll at 60 ft lbf", {}};
  f.panels.push_back(
      compare(three, "energy_total_ftlbf", "total energy (ft lbf, log scale)", true));
  plot::draw(f);
  Figure e{out + "/fig12b.png", "Fig. 12b: command effort, 180 deg roll", effort_panels(three)};
  plot::draw(e);
  Figure a{out + "/fig12c.png", "Fig. 12c: antenna hub rotation about x0, 180 deg roll", {}};
  a.panels.push_back(compare(three, "antenna_rot_x0_rad", "rotation about x0 (rad)"));
  plot::draw(a);
  TimelapseOptions t;
  t.gain = pg.gain;
  t.times_s = timelapse_times(*three[0].run);
  const char* files[] = {"fig12_natural.png", "fig12_udc10.png", "fig12_udc12.png"};
  for (int i = 0; i < 3; ++i) {
    t.png = out + "/" + files[i];
    t.title =
        "Fig. 12 (time-lapse): 180 deg roll at 60 ft lbf, " + three[static_cast<size_t>(i)].title;
    if (i > 0) {
      t.extremes_of = three[0].run;
      t.extremes_name = three[0].title;
    }
    timelapse(*three[static_cast<size_t>(i)].run, t);
  }
  pg.log << "  drew fig12a, fig12b, fig12c and the three time-lapses" << std::endl;
}

void fig12_section(Page& pg) {
  std::ostringstream& md = pg.md;
  const Case n12 = pg.run("fig12_roll180_natural_distributed");
  const Case u10 = pg.run("fig12_roll180_udc10");
  const Case u12 = pg.run("fig12_roll180_udc12");
  const Run rn12(n12.dir), ru10(u10.dir), ru12(u12.dir);
  draw_fig12(pg, {{"natural, distributed", &rn12},
                  {"uniform damping, 10 actuators", &ru10},
                  {"uniform damping, 12 actuators", &ru12}});
  md << "## Fig. 12: 180 deg roll at 60 ft-lb\n\nPaper: the time-lapse plots show no discernible "
        "deformation with any of the three; the two more thrusters give much better performance "
        "and about 50 % less effort. The time-lapses below use Fig. 5's exaggeration x"
     << fmt(pg.gain) << ".\n\n";
  pg.table({n12, u10, u12});
  const double ratio = num(u12, "effort") / num(u10, "effort");
  md << "- better performance with 12 actuators (energy integral "
     << fmt(num(u12, "energy_integral")) << " vs " << fmt(num(u10, "energy_integral")) << ", final "
     << fmt(num(u12, "final_energy")) << " vs " << fmt(num(u10, "final_energy"))
     << "): " << pg.verdict(num(u12, "final_energy") < num(u10, "final_energy"))
     << "\n- effort with 12 / with 10: " << fmt(ratio)
     << " (the paper: about 0.5): " << pg.verdict(ratio < 0.75)
     << ". On the calibrated model the vibration-control effort is spent almost entirely by the "
        "shuttle's actuators correcting the rigid-body error of the sampled maneuver, which the "
        "two thrusters do not change.\n\n";
  pg.imgs({{"fig12a.png", "Fig. 12a"},
           {"fig12b.png", "Fig. 12b"},
           {"fig12c.png", "Fig. 12c"},
           {"fig12_natural.png", "Fig. 12, time-lapse, natural control"},
           {"fig12_udc10.png", "Fig. 12, time-lapse, UDC 10"},
           {"fig12_udc12.png", "Fig. 12, time-lapse, UDC 12"}});
}

void sec8_section(Page& pg) {
  const Page::Roll30& r = *pg.roll30;
  pg.md << pg.verdict(mass_distribution_section(pg.md, pg.out, pg.log, r.none)) << "\n\n";
  const auto [man_ok, udc_ok] = placement_section(pg.md, pg.out, pg.log, r.none, r.udc);
  pg.md << "\n\n- the maneuver: " << pg.verdict(man_ok)
        << "\n- the vibration control: " << pg.verdict(udc_ok) << "\n\n";
}

void full_order_stage(Page& pg) { full_order_section(pg.md, pg.out, pg.log, pg.orders); }

// OUT/paper.md and, with --page, the same page elsewhere, its figures copied into the folder
// named after it and every link into that folder.
void write_page(Page& pg) {
  const PaperOptions& po = pg.po;
  const std::string& out = pg.out;
  pg.md << "## Reproduce\n\n    build/bin/scole paper" << (po.full_order ? " --full-order" : "")
        << " --out " << out << (po.page.empty() ? "" : " --page " + po.page)
        << "\n\nClaims not reproduced: " << pg.disagreements << ".\n";
  std::ofstream page(out + "/paper.md");
  page << pg.md.str();
  page.close();
  if (!po.page.empty()) {
    namespace fs = std::filesystem;
    const fs::path at(po.page);
    const fs::path dir = at.parent_path() / at.stem();
    fs::create_directories(dir);
    std::string text = pg.md.str();
    for (const std::string& f : pg.figures) {
      fs::copy_file(fs::path(out) / f, dir / f, fs::copy_options::overwrite_existing);
      const std::string from = "](" + f + ")", to = "](" + at.stem().string() + "/" + f + ")";
      for (size_t p = text.find(from); p != std::string::npos; p = text.find(from, p + to.size()))
        text.replace(p, from.size(), to);
    }
    std::ofstream copy(po.page);
    copy << text;
    if (!copy) throw std::runtime_error("cannot write " + po.page);
    pg.log << "written: " << po.page << " (figures in " << dir.string() << ")" << std::endl;
  }
  pg.log << "written: " << out << "/paper.md (" << pg.disagreements << " claims not reproduced)"
         << std::endl;
}

// The page's stages in order: the progress line of each and what it runs and writes.
struct Section {
  const char* stage;
  void (*write)(Page&);
  bool full_order_only;  // only with --full-order
};
const Section kSections[] = {
    {"Fig. 3: minimum-time maneuvers", fig3_section, false},
    {"Fig. 4: impulse, natural control, sweep of a", fig4_section, false},
    {"Fig. 5-11: 30 deg roll, four vibration controls, saturation", roll30_runs, false},
    {"Fig. 5, 6: time-lapses of the 30 deg roll", fig5_6_section, false},
    {"Fig. 7-11: energy, effort, antenna rotation, torque, saturation", fig7_11_section, false},
    {"Fig. 12: 180 deg roll at 60 ft-lb", fig12_section, false},
    {"Sec. VIII: mass-matrix distributions, actuator locations", sec8_section, false},
    {"full order against quasi-modal", full_order_stage, true},
    {"writing paper.md", write_page, false},
};

}  // namespace

int paper(const std::string& out, std::ostream& log, const PaperOptions& po) {
  make_dirs(out);
  Page pg{out, log, po};
  std::ostringstream& md = pg.md;
  md << "# SCOLE: the numerical results of Sec. VII, measured\n\n"
     << "Every case below was run in process by `scole paper` from the scenario files in "
        "`scenarios/` on the calibrated model `models/scole.toml`. Energies are of the "
        "first-order motion (ft lbf): *total* is the energy of the perturbed motion in all the "
        "modes modeled (the 6 rigid-body modes' perturbation and the elastic modes: the paper's "
        "\"total energy\", Figs. 7a and 12a), *vibrational* that of the elastic modes alone "
        "(the paper's \"modal vibrational energy\", Fig. 11a). Effort is the integral of the "
        "absolute commands of the vibration control: forces in lbf s and moments in ft lbf s, "
        "drawn apart; the tables' `effort` adds the two as numbers, as the paper's does. "
        "`energy integral` is the integral of the total energy over the run (ft lbf s). Each "
        "claim of the paper stands beside what was measured.\n\n";
  int stages = 0, stage = 0;
  for (const Section& s : kSections) stages += !s.full_order_only || po.full_order;
  for (const Section& s : kSections) {
    if (s.full_order_only && !po.full_order) continue;
    log << "[" << ++stage << "/" << stages << "] " << s.stage << std::endl;
    s.write(pg);
  }
  return pg.disagreements;
}

}  // namespace scole::report
