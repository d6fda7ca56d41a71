#include "cli/commands.hpp"

#include <algorithm>
#include <cmath>
#include <ctime>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>

#include "analysis/model_modes.hpp"
#include "analysis/report.hpp"
#include "bench/system/bench.hpp"
#include "campaigns/sweep.hpp"
#include "common/paths/paths.hpp"
#include "common/text/number.hpp"
#include "plant/calibrate.hpp"
#include "plant/fem.hpp"
#include "plant/modes.hpp"
#include "plant/scole_model.hpp"
#include "record/record.hpp"
#include "run/distributed.hpp"
#include "run/inprocess.hpp"
#include "scenario/roster.hpp"
#include "scenario/setup.hpp"

namespace scole::cli {

namespace {
std::string start_model_path() { return data_dir() + "/models/scole_start.toml"; }
}  // namespace

namespace {
int modes_refine(const ModesOptions& o, const std::string& path, const ModelFile& mf,
                 std::ostream& out) {
  const std::vector<double>& t1 = table1_hz();
  const int nt = static_cast<int>(t1.size());
  nlohmann::json rows = nlohmann::json::array();
  std::vector<double> prev;
  if (!o.json)
    out << "model: " << path << "\nmesh refinement: mast elements x elements per antenna "
        << "tube; first " << nt << " elastic frequencies (Hz)\n\n";
  for (int level = 0; level < o.refine_levels; ++level) {
    ScoleParams p = mf.params;
    const int f = 1 << level;
    p.mast_elements *= f;
    p.antenna_elements_per_tube *= f;
    if (p.mast_elements > 200 || p.antenna_elements_per_tube > 50) break;  // the model's limits
    const SparseFEModel fe = assemble_sparse(build_structure(p));
    ModalOptions mo;
    mo.solver = EigenSolver::Sparse;
    const ModalAnalysis ma = modal_analysis(fe, 6 + nt, mo);
    std::vector<double> hz(nt), err(nt), change;
    double max_err = 0, max_change = 0;
    for (int i = 0; i < nt; ++i) {
      hz[i] = ma.freq_hz(6 + i);
      err[i] = (hz[i] - t1[i]) / t1[i];
      max_err = std::max(max_err, std::abs(err[i]));
      if (!prev.empty()) {
        change.push_back((hz[i] - prev[i]) / prev[i]);
        max_change = std::max(max_change, std::abs(change.back()));
      }
    }
    nlohmann::json row = {{"mast_elements", p.mast_elements},
                          {"elements_per_tube", p.antenna_elements_per_tube},
                          {"dof", fe.dof()},
                          {"elastic_hz", hz},
                          {"rel_err", err},
                          {"max_abs_rel_err", max_err}};
    if (!prev.empty()) {
      row["rel_change"] = change;
      row["max_abs_rel_change"] = max_change;
    }
    rows.push_back(row);
    if (!o.json) {
      out << "mast " << p.mast_elements << " x tube " << p.antenna_elements_per_tube << " ("
          << fe.dof() << " DOF): max |error| against Table 1 " << std::fixed << std::setprecision(4)
          << 100 * max_err << " %";
      if (!prev.empty())
        out << ", max |change| from the mesh before " << std::scientific << std::setprecision(2)
            << max_change;
      out << std::defaultfloat << "\n mode   model (Hz)   Table 1 (Hz)   rel. error"
          << (prev.empty() ? "" : "     change") << "\n";
      for (int i = 0; i < nt; ++i) {
        out << std::setw(5) << i + 1 << "  " << std::fixed << std::setprecision(6) << std::setw(11)
            << hz[i] << "  " << std::setw(13) << t1[i] << "   " << std::showpos
            << std::setprecision(4) << std::setw(8) << 100 * err[i] << " %";
        if (!prev.empty())
          out << "  " << std::scientific << std::setprecision(2) << std::setw(9) << change[i];
        out << std::noshowpos << std::defaultfloat << "\n";
      }
      out << "\n";
    }
    prev = hz;
  }
  if (o.json) {
    nlohmann::json j;
    j["model"] = path;
    j["table1_hz"] = t1;
    j["refine"] = rows;
    out << j.dump(2) << "\n";
  }
  return 0;
}
}  // namespace

int modes(const ModesOptions& o, std::ostream& out) {
  const std::string path = o.model_path.empty() ? default_model_path() : o.model_path;
  if (o.refine) return modes_refine(o, path, load_model_file(path), out);
  const ModelModes m = model_modes(path, o.count);
  if (o.json) {
    out << to_json(m).dump(2) << "\n";
    return 0;
  }
  const FEModel& fe = m.fe;
  const ModalAnalysis& ma = m.ma;
  const std::vector<double>& t1 = table1_hz();
  const std::vector<double>&elastic = m.elastic_hz, &rel = m.rel_err;
  const int n_el = static_cast<int>(elastic.size());
  const Eigen::Matrix3d& I = ma.mass.inertia_cm_slugft2;
  out << "model: " << path << (m.file.calibration ? " (calibrated to Table 1)" : "") << "\n";
  out << "DOF " << fe.dof() << ", " << fe.structure.nodes.size() << " nodes, "
      << fe.structure.elements.size() << " elements\n";
  out << std::setprecision(6) << "mass " << ma.mass.mass_slug << " slug, centre of mass ("
      << ma.mass.cm_ft.x() << ", " << ma.mass.cm_ft.y() << ", " << ma.mass.cm_ft.z()
      << ") ft\ninertia about the centre of mass (slug ft^2):\n";
  for (int r = 0; r < 3; ++r)
    out << "  " << std::setw(12) << I(r, 0) << " " << std::setw(12) << I(r, 1) << " "
        << std::setw(12) << I(r, 2) << "\n";
  out << "\nrigid-body modes (Hz):";
  for (double f : m.rigid_hz) out << " " << std::scientific << std::setprecision(2) << f;
  out << std::defaultfloat << "\n\n mode   model (Hz)   Table 1 (Hz)   rel. error\n";
  for (int i = 0; i < n_el; ++i) {
    out << std::setw(5) << i + 1 << "  " << std::fixed << std::setprecision(6) << std::setw(11)
        << elastic[i];
    if (i < static_cast<int>(t1.size()))
      out << "  " << std::setw(13) << t1[i] << "   " << std::showpos << std::setprecision(4)
          << std::setw(8) << 100 * rel[i] << " %" << std::noshowpos;
    out << "\n";
  }
  out << std::defaultfloat;
  return 0;
}

int calibrate(const CalibrateOptions& o, std::ostream& out) {
  const std::string path = o.start_path.empty() ? start_model_path() : o.start_path;
  const ModelFile start = load_model_file(path);
  CalibrationOptions opt;
  opt.max_iterations = o.max_iterations;
  if (!o.quiet)
    out << "calibrating " << path << " to Table 1 (at most " << o.max_iterations << " iterations)"
        << std::endl;
  if (!o.quiet)
    opt.progress = [&out](int it, double cost, double max_err) {
      out << "iteration " << std::setw(4) << it << "  cost " << std::scientific
          << std::setprecision(4) << cost << "  max |rel err| " << std::defaultfloat
          << 100 * max_err << " %\n";
    };
  CalibrationResult res = calibrate(start, opt);
  res.model.params.name = start.params.name + "-calibrated";
  res.model.params.description = "calibrated by `scole calibrate` from " + path;
  {
    std::time_t now = std::time(nullptr);
    char buf[32];
    std::strftime(buf, sizeof buf, "%Y-%m-%d", std::gmtime(&now));
    res.model.calibration->date = buf;
  }
  save_model_file(res.model, o.out_path);
  const auto& t = res.model.params.target_elastic_hz;
  out << "\n mode   model (Hz)   target (Hz)   rel. error\n";
  for (size_t i = 0; i < res.model_hz.size(); ++i)
    out << std::setw(5) << i + 1 << "  " << std::fixed << std::setprecision(6) << std::setw(11)
        << res.model_hz[i] << "  " << std::setw(11) << t[i] << "   " << std::showpos
        << std::setprecision(4) << 100 * (res.model_hz[i] - t[i]) / t[i] << " %\n"
        << std::noshowpos;
  out << std::defaultfloat << std::setprecision(6) << "max |rel err| " << 100 * res.max_abs_rel_err
      << " %, 180 deg roll at 60 ft-lb: " << res.roll_time_s << " s (bound "
      << opt.roll_time_bound_s << " s), " << res.iterations << " iterations\n";
  const ScoleParams& q = res.model.params;
  const bool converged = res.mesh_change < 1e-4;
  out << "mesh: mast " << q.mast_elements << " elements, " << q.antenna_elements_per_tube
      << " per antenna tube (" << 6 * build_structure(q).nodes.size()
      << " DOF); at twice the elements the frequencies change by at most " << std::scientific
      << std::setprecision(2) << res.mesh_change << std::defaultfloat << std::setprecision(6)
      << " (max |rel err| there " << 100 * res.refined_max_abs_rel_err << " %)"
      << (converged ? "" : ": NOT converged to 1e-4, refine the starting model's mesh") << "\n"
      << "written: " << o.out_path << "\n";
  return converged && res.max_abs_rel_err < 0.005 && res.roll_time_s < opt.roll_time_bound_s ? 0
                                                                                             : 3;
}

namespace {
bool given(const RunOptions& o, const std::string& opt) {
  return std::find(o.given.begin(), o.given.end(), opt) != o.given.end();
}

// Throws std::invalid_argument naming an option out of range, or one an in-process run cannot
// honour (it has no DDS, no run id of its own, no deadline: its steps are called in turn).
void check_run_options(const RunOptions& o) {
  if (o.dds != "cyclone" && o.dds != "fastdds" && o.dds != "mixed")
    throw std::invalid_argument("--dds " + o.dds + ": expected cyclone, fastdds or mixed");
  if (o.steps == 0 || o.steps < -1)
    throw std::invalid_argument("--steps " + std::to_string(o.steps) + ": expected >= 1");
  if (o.d.domain < -1 || o.d.domain > 230)
    throw std::invalid_argument("--domain " + std::to_string(o.d.domain) + ": expected 0..230");
  if (!o.d.secure.empty() && o.d.secure != "none" && o.d.secure != "sign" &&
      o.d.secure != "encrypt")
    throw std::invalid_argument("--secure=" + o.d.secure + ": expected sign, encrypt or none");
  if (!(o.d.step_deadline_s >= 0.05 && o.d.step_deadline_s <= 3600))
    throw std::invalid_argument("--step-deadline-s " + num(o.d.step_deadline_s) +
                                ": expected a number in [0.05, 3600]");
  if (o.inprocess)
    for (const char* opt : {"--run-id", "--dds-profile", "--dds", "--domain", "--step-deadline-s",
                            "--record-batch-us", "--lease-s", "--secure", "--pin-chain"})
      if (given(o, opt))
        throw std::invalid_argument(std::string(opt) +
                                    ": a distributed run's option; an in-process run has no "
                                    "DDS, run id or step deadline (leave out --inprocess)");
}

// Throws std::invalid_argument when the output folder `dir` is, or passes through, a symlink
// owned by a user other than this one or root: that user could point it anywhere this user
// may write (docs/security.md, "The run's files").
void check_out_dir(const std::string& dir, bool given) {
  if (const std::string bad = foreign_symlink_on(dir); !bad.empty())
    throw std::invalid_argument((given ? "--out " : "the output folder ") + dir + ": " + bad +
                                ": refused (it could point anywhere this user may write)");
}

// Throws std::invalid_argument when the run is longer than kLongRunSteps and --allow-long is
// not given, with what it would take.
void check_run_length(const RunOptions& o, const Scenario& sc) {
  if (sc.steps <= kLongRunSteps || o.allow_long) return;
  // record.csv: about 20 bytes a value; the node displacements come on top (--no-dofs).
  const double cols = 14.0 + 2.0 * static_cast<double>(sc.actuators.size()) + 2.0 * sc.plant.modes;
  std::ostringstream os;
  os << std::setprecision(3) << sc.source_path << ": " << sc.steps << " steps ("
     << static_cast<double>(sc.steps) * sc.dt_s() << " s simulated"
     << (o.steps > 0 ? ", from --steps" : ", from 'scenario.duration_s'")
     << "); record.csv would take at least " << static_cast<double>(sc.steps) * cols * 20 / 1e9
     << " GB; more than " << kLongRunSteps << " steps need --allow-long";
  throw std::invalid_argument(os.str());
}
}  // namespace

namespace {
// Runs the scenario in process or distributed into dir; the run's summary.
nlohmann::json start_run(const RunOptions& o, const Scenario& sc, const std::string& path,
                         const std::string& dir, RecordFormat record) {
  if (o.inprocess) {
    const RunSetup setup = make_setup(sc);
    check_controllers(sc, setup.design);
    scole::RunOptions ro;
    ro.out_dir = dir;
    ro.record_dofs = !o.no_dofs;
    ro.grant_window = o.d.grant_window;
    ro.record_batch = o.d.record_batch;
    ro.record = record;
    ro.realtime = o.realtime;
    return run_inprocess(setup, ro);
  }
  distributed::Options d = o.d;
  d.scenario_path = path;
  d.out_dir = dir;
  d.record_dofs = !o.no_dofs;
  d.record = record;
  d.realtime = o.realtime;
  d.steps = o.steps;
  d.dds = o.dds;
  d.progress = true;
  d.announce = true;
  return distributed::run_distributed(d);
}

// The run's outcome: its speed, energies and effort, its pacing, its swaps, its digest and
// where its record is.
void print_run(std::ostream& out, nlohmann::json& j, const Scenario& sc, const std::string& dir,
               RecordFormat record) {
  out << "scenario " << sc.name << " (" << j["transport"].get<std::string>()
      << "): " << j["steps"].get<long long>() << " steps of " << sc.dt_s() << " s in "
      << j["wall_s"].get<double>() << " s wall\n"
      << "final energy " << j["final_energy"].get<double>() << " ft lbf, peak "
      << j["peak_energy"].get<double>() << ", effort " << j["effort"].get<double>() << " lbf s\n";
  if (j.contains("realtime")) {
    const auto& r = j["realtime"];
    out << "real time x" << r["factor"].get<double>() << ": " << r["misses"].get<long long>()
        << " deadline misses in " << r["steps"].get<long long>() << " steps";
    if (r.contains("late_max_s"))
      out << ", lateness max " << 1e3 * r["late_max_s"].get<double>() << " ms, p99 "
          << 1e3 * r["late_p99_s"].get<double>() << " ms";
    out << "\n";
  }
  if (j.contains("swaps"))
    for (const auto& w : j["swaps"])
      out << "swap at step " << w["step"].get<long long>() << ": " << w["from"].get<std::string>()
          << " -> " << w["to"].get<std::string>() << " (" << w["how"].get<std::string>() << ")\n";
  out << "digest " << j["digest"].get<std::string>() << "\nrecord: ";
  if (has_csv(record)) out << dir << "/record.csv, ";
  if (has_hdf5(record)) out << dir << "/record.h5, ";
  out << dir << "/summary.json\n";
}

// The run's figures unless --no-plots: 0 when drawn (or not asked for), 1 when drawing
// failed, 4 when they could not be written.
int plot_after_run(const RunOptions& o, bool failed, const std::string& dir, RecordFormat record,
                   std::ostream& out) {
  // A failed run ends at once: its figures (a second or more of gnuplot) are drawn on request.
  if (!o.no_plots && failed)
    out << "plots: not drawn (the run failed; scole plot " << dir << " draws them)\n";
  if (!o.no_plots && !failed && !has_csv(record))
    out << "plots: not drawn (they are drawn from record.csv: --record both draws them)\n";
  if (!o.no_plots && !failed && has_csv(record)) {
    try {
      report::plot_run(dir);
      out << "plots: " << dir << "/*.png\n";
    } catch (const OutputError& e) {
      out << "plots not written: " << e.what() << "\n";
      return 4;
    } catch (const std::exception& e) {
      // The record is complete regardless; the run's outcome says the figures are missing.
      std::cerr << "scole: failed: plots not drawn: " << e.what() << "\n";
      return 1;
    }
  }
  return 0;
}
}  // namespace

int run(const RunOptions& o, std::ostream& out) {
  const std::string path =
      resolve_scenario(o.scenario.empty() ? default_scenario_name() : o.scenario);
  check_run_options(o);
  Scenario sc = load_scenario(path);
  if (o.steps > 0) sc.steps = o.steps;
  check_run_length(o, sc);
  if (sc.plant.order == PlantOrder::Full &&
      sc.plant.full_integrator == FullOrderIntegrator::Cvode && sc.steps > 100)
    std::cerr << "scole: note: 'plant.integrator' = \"cvode\" at full order integrates every DOF "
                 "with BDF, about a second a step on 2 cores: "
              << sc.steps << " steps may take " << std::setprecision(2)
              << static_cast<double>(sc.steps) / 3600 << " h or more\n";
  if (!(o.realtime >= 0) || o.realtime > 1e6)
    throw std::invalid_argument("--realtime " + std::to_string(o.realtime) +
                                ": expected a factor > 0 (simulated seconds per wall second)");
  const RecordFormat record = record_format_from_string(o.record);
  const std::string dir = o.out_dir.empty() ? "out/" + sc.name : o.out_dir;
  check_out_dir(dir, !o.out_dir.empty());
  nlohmann::json j = start_run(o, sc, path, dir, record);
  print_run(out, j, sc, dir, record);
  const bool failed = !j["failure"].is_null();
  const int rc = plot_after_run(o, failed, dir, record, out);
  if (failed) {
    out << "FAILED: " << j["failure"].dump() << "\n";
    return 4;
  }
  return rc;
}

int sweep(const SweepOptions& o, std::ostream& out) {
  const sweep::Sweep s = sweep::load(o.file);
  const std::string dir =
      o.out_dir.empty() ? "out/sweep_" + std::filesystem::path(o.file).stem().string() : o.out_dir;
  check_out_dir(dir, !o.out_dir.empty());
  make_dirs(dir);
  if (o.case_index >= 0) {
    const nlohmann::json j = sweep::run_case(s, o.case_index, dir);
    out << "case " << o.case_index << ": " << (j["failure"].is_null() ? "ok" : "FAILED")
        << ", digest " << j.value("digest", "") << "\n";
    return j["failure"].is_null() ? 0 : 4;
  }
  if (o.collect) return sweep::collect(s, dir, &out) == 0 ? 0 : 4;
  if (o.slurm) {
    sweep::SlurmOptions so;
    so.scole_exe = o.scole_exe;
    so.partition = o.partition;
    so.wait = o.wait;
    return sweep::run_slurm(s, dir, so, out);
  }
  return sweep::run_local(s, dir, o.jobs, &out) == 0 ? 0 : 4;
}

int replay(const ReplayOptions& o, std::ostream& out) {
  const replay::Result r = replay::run(o.options);
  if (o.json) {
    out << r.json().dump(2) << "\n";
    return r.identical ? 0 : 4;
  }
  std::string names;
  for (const auto& c : r.controllers) names += (names.empty() ? "" : ", ") + c;
  out << "replay of " << names << " (" << r.scenario << ") against " << o.options.record << " ("
      << r.format << "): ";
  if (r.identical) {
    out << "identical: " << r.steps << " steps, " << r.channels << " channels each\n";
    return 0;
  }
  out << "differs at step " << r.step << ", channel " << r.channel << " (" << r.key
      << "): recorded " << std::setprecision(17) << r.recorded << ", replayed " << r.replayed
      << std::defaultfloat << " (" << r.steps << " steps compared)\n";
  return 4;
}

int plot(const std::string& dir, std::ostream& out) {
  out << "plotting " << dir << std::endl;
  const auto files = report::plot_run(dir, &out);
  out << files.size() << " figures written to " << dir << std::endl;
  return 0;
}

int paper(const std::string& dir, std::ostream& out, bool full_order, const std::string& page) {
  report::PaperOptions po;
  po.full_order = full_order;
  po.page = page;
  check_out_dir(dir, true);
  const int disagreements = report::paper(dir, out, po);
  (void)disagreements;  // reported on the page; measured disagreement is not a failure
  return 0;
}

int swap(const SwapOptions& o, std::ostream& out) {
  if (!(o.request.timeout_s >= 0.1 && o.request.timeout_s <= 3600))
    throw std::invalid_argument("--timeout-s " + num(o.request.timeout_s) +
                                ": expected a number in [0.1, 3600]");
  distributed::SwapRequestOptions r = o.request;
  r.wait_done = !o.no_wait;
  const nlohmann::json j = distributed::request_swap(r);
  const std::string state = j["state"];
  if (o.json) {
    out << j.dump(2) << "\n";
  } else if (state == "refused" || state == "no reply") {
    out << "swap to " << r.to << " " << state << ": " << j["reason"].get<std::string>() << "\n";
  } else {
    out << "swap " << j["from"].get<std::string>() << " -> " << r.to << " at step "
        << j["step"].get<long long>() << ": " << state;
    if (j.contains("done_after_s"))
      out << " (" << 1e3 * j["done_after_s"].get<double>() << " ms after the request)";
    out << "\n";
  }
  if (state == "done" || (o.no_wait && state == "scheduled")) return 0;
  return state == "refused" ? 2 : 1;
}

namespace {
// Each measured figure beside its target, with pass or fail.
void print_bench_verdicts(const nlohmann::json& j, std::ostream& err) {
  auto get = [](const nlohmann::json& x, std::initializer_list<const char*> path) {
    const nlohmann::json* p = &x;
    for (const char* k : path) {
      if (!p->is_object() || !p->contains(k)) return std::numeric_limits<double>::quiet_NaN();
      p = &(*p)[k];
    }
    return p->is_number() ? p->get<double>() : std::numeric_limits<double>::quiet_NaN();
  };
  auto row = [&](const std::string& what, double v, const std::string& target, bool ok) {
    err << "  " << std::left << std::setw(44) << what << std::right << std::setw(12)
        << std::setprecision(5) << v << "   target " << std::left << std::setw(12) << target
        << std::right
        << (std::isnan(v) ? "n/a"
            : ok          ? "pass"
                          : "FAIL")
        << "\n";
  };
  err << "bench: measured against the targets (medians of the repeats)\n";
  // The limits are the JSON's own (bench.cpp's "targets").
  auto target = [&](const std::string& key) { return get(j, {"targets", key.c_str()}); };
  auto shown = [](const char* relation, double limit) {
    std::ostringstream os;
    os << relation << " " << limit;
    return os.str();
  };
  const double cy = get(j, {"lockstep", "cyclone", "steps_per_s", "median"});
  const double cy_min = target("cyclone_steps_per_s");
  row("lockstep steps/s, Cyclone", cy, shown(">=", cy_min), cy >= cy_min);
  for (const char* v : {"cyclone", "fastdds", "mixed"}) {
    const double limit = target(std::string(v) + "_ratio_to_ring4");
    // The target is judged on the ring run just before each lockstep run (paired), when there
    // is one; the ratio to the rings measured first is shown beside it.
    const double rp = get(j, {"lockstep", v, "ratio_to_ring4_paired"});
    const double r = get(j, {"lockstep", v, "ratio_to_ring4"});
    const std::string bound = shown("<=", limit);
    if (!std::isnan(rp)) {
      row(std::string("step time / 4-ring just before, ") + v, rp, bound, rp <= limit);
      row(std::string("step time / 4-ring of the rings, ") + v, r, "(info)", true);
    } else {
      row(std::string("step time / bare 4-process ring, ") + v, r, bound, r <= limit);
    }
    const double b = get(j, {"lockstep", v, "ratio_to_bound"});
    row(std::string("step time / 4 one-way latencies, ") + v, b, "(info)", true);
    const bool eq = j["lockstep"][v].value("digest_equal_inprocess", false);
    row(std::string("digest equal to in process, ") + v, eq ? 1 : 0, "1 (equal)", eq);
  }
  if (j.contains("per_node")) {
    const double p = get(j, {"per_node", "steps_per_s", "median"});
    const double p_min = target("per_node_12_steps_per_s");
    row("steps/s with 12 per-node controllers", p, shown(">=", p_min), p >= p_min);
    const int n = j["per_node"].value("ring_processes", 17);
    const double r = get(j, {"per_node", ("ratio_to_ring" + std::to_string(n)).c_str()});
    const double r_max = target("per_node_ratio_to_ring17");
    row("per-node step time / bare " + std::to_string(n) + "-process ring", r, shown("<=", r_max),
        r <= r_max);
  }
  if (j.contains("swap_latency")) {
    const double a = get(j, {"swap_latency", "to_running_standby", "takeover_ms"});
    const double b = get(j, {"swap_latency", "to_standby_started_on_request", "takeover_ms"});
    const double ms = target("swap_latency_ms");
    row("swap to a running standby (ms)", a, shown("<=", ms), a >= 0 && a <= ms);
    row("swap to a standby started on request (ms)", b, shown("<=", ms), b >= 0 && b <= ms);
  }
  if (j.contains("memory")) {
    const bool ok = j["memory"].value("within_10_percent", false);
    row("peak RSS 100,000 vs 1,000 steps within 10 %", ok ? 1 : 0, "1 (within)", ok);
  }
  err << std::flush;
}

// A number of the bench's JSON, 0 where it has none.
double field(const nlohmann::json& x, const char* k) {
  return x.contains(k) && x[k].is_number() ? x[k].get<double>() : 0.0;
}
std::string fixed(double v, int prec) {
  std::ostringstream s;
  s << std::fixed << std::setprecision(prec) << v;
  return s.str();
}

// One row of a spread: min, median and max us and the rate of the median, then `extra`.
void spread_row(std::ostream& err, const std::string& what, const nlohmann::json& us,
                const std::string& extra) {
  if (!us.is_object()) return;
  err << "  " << std::left << std::setw(40) << what << std::right << std::setw(8)
      << fixed(field(us, "min"), 0) << std::setw(8) << fixed(field(us, "median"), 0) << std::setw(8)
      << fixed(field(us, "max"), 0) << "  " << fixed(1e6 / std::max(1e-9, field(us, "median")), 0)
      << "/s" << extra << "\n";
}

// "  x1.23 ring4" for the ratio "ratio_to_ring4" of x, when it has it.
std::string ratio_text(const nlohmann::json& x, const std::string& k) {
  return x.contains(k) ? "  x" + fixed(x[k].get<double>(), 2) + " " + k.substr(9) : std::string();
}

// The min-max of a lockstep run's ratios to the ring of 4 run just before each of its runs.
std::string paired_text(const nlohmann::json& x) {
  if (!x.contains("paired_ring4") || !x["paired_ring4"].contains("ratio")) return std::string();
  const nlohmann::json& p = x["paired_ring4"];
  return "  x" + fixed(field(p["ratio"], "min"), 2) + "-" + fixed(field(p["ratio"], "max"), 2) +
         " ring4 just before (" + fixed(field(p["ring_us_per_lap"], "median"), 0) + " us)";
}

// The spreads of the rings, the lockstep runs (plain and secure) and the per-node run.
void print_spreads(const nlohmann::json& j, std::ostream& err) {
  err << "bench: us per lap (ring) and per step (lockstep), min / median / max; the machine's "
         "load counts\n";
  if (j.contains("ring"))
    for (const auto& [v, by_n] : j["ring"].items())
      for (const auto& [n, r] : by_n.items())
        spread_row(err, "ring of " + n + ", " + v, r.value("us_per_lap", nlohmann::json()),
                   "  cpu " + fixed(field(r, "cpu_us_per_lap_all"), 0) + " us/lap");
  if (j.contains("lockstep"))
    for (const auto& [v, r] : j["lockstep"].items())
      spread_row(
          err, "lockstep, " + v + " (" + std::to_string(r.value("processes", 0)) + " processes)",
          r["us_per_step"],
          ratio_text(r, "ratio_to_ring4") + ratio_text(r, "ratio_to_ring5") + paired_text(r));
  if (j.contains("secure"))
    for (const auto& [v, r] : j["secure"].items()) {
      nlohmann::json us;  // steps/s spread as us per step (min and max swap)
      const auto& s = r["steps_per_s"];
      for (const auto& [k, from] : {std::pair{"min", "max"}, {"median", "median"}, {"max", "min"}})
        us[k] = field(s, from) > 0 ? 1e6 / field(s, from) : 0.0;
      spread_row(err, "lockstep, " + v + " --secure", us,
                 "  x" + fixed(field(r, "ratio_to_plain"), 2) + " plain");
    }
  if (j.contains("per_node"))
    spread_row(err, "lockstep, 12 per-node controllers", j["per_node"]["us_per_step"],
               ratio_text(j["per_node"], "ratio_to_ring" + std::to_string(j["per_node"].value(
                                                               "ring_processes", 17))));
}

// A lockstep run's cost of a step per process and in all.
void print_cost(std::ostream& err, const std::string& what, const nlohmann::json& c) {
  if (!c.is_object() || !c.contains("processes")) return;
  err << "bench: cost of a step, " << what
      << " (CPU us, context switches (involuntary), samples written, taken, take calls)\n";
  for (const auto& p : c["processes"])
    err << "  " << std::left << std::setw(16) << p["process"].get<std::string>() << std::right
        << std::setw(8) << fixed(field(p, "cpu_us_per_step"), 1) << std::setw(8)
        << fixed(field(p, "switches_per_step"), 2) << " ("
        << fixed(field(p, "involuntary_per_step"), 2) << ")" << std::setw(8)
        << fixed(field(p, "written_per_step"), 2) << std::setw(8)
        << fixed(field(p, "taken_per_step"), 2) << std::setw(8)
        << fixed(field(p, "take_calls_per_step"), 2) << "\n";
  const auto& t = c["total"];
  err << "  " << std::left << std::setw(16) << "all" << std::right << std::setw(8)
      << fixed(field(t, "cpu_us_per_step"), 1) << std::setw(8)
      << fixed(field(t, "switches_per_step"), 2) << "       " << std::setw(8)
      << fixed(field(t, "written_per_step"), 2) << std::setw(8)
      << fixed(field(t, "taken_per_step"), 2) << "\n";
}

// Where each process's CPU goes: its main thread's compute, writes, takes and runtime, and its
// other threads (DDS's receive and event threads).
void print_split(std::ostream& err, const std::string& what, const nlohmann::json& c) {
  if (!c.is_object() || !c.contains("processes")) return;
  const auto& t = c["total"];
  static const char* kParts[] = {"compute", "write", "take", "runtime", "other_threads"};
  err << "bench: CPU us of a step split, " << what << " (a run of its own, "
      << fixed(field(c, "steps_per_s"), 0) << " steps/s; compute, write, take, runtime: the"
      << " main thread; other threads; all)\n";
  auto split_row = [&](const std::string& name, const nlohmann::json& s) {
    if (!s.is_object() || s.empty()) return;
    err << "  " << std::left << std::setw(16) << name << std::right;
    double all = 0;
    for (const char* k : kParts) {
      err << std::setw(8) << fixed(field(s, k), 1);
      all += field(s, k);
    }
    err << std::setw(8) << fixed(all, 1) << "\n";
  };
  for (const auto& p : c["processes"])
    split_row(p["process"].get<std::string>(), p.value("cpu_split_us_per_step", nlohmann::json()));
  split_row("all", t.value("cpu_split_us_per_step", nlohmann::json()));
}

// Each ring member's cost of a lap.
void print_ring_costs(const nlohmann::json& j, std::ostream& err) {
  if (!j.contains("ring")) return;
  for (const auto& [v, by_n] : j["ring"].items())
    for (const auto& [n, r] : by_n.items()) {
      if (!r.contains("members")) continue;
      err << "bench: cost of a lap, ring of " << n << ", " << v
          << " (CPU us, context switches (involuntary), written, taken)\n";
      for (const auto& m : r["members"])
        err << "  member " << std::left << std::setw(9) << m["member"].get<int>() << std::right
            << std::setw(8) << fixed(field(m, "cpu_us_per_lap"), 1) << std::setw(8)
            << fixed(field(m, "switches_per_lap"), 2) << " ("
            << fixed(field(m, "involuntary_per_lap"), 2) << ")" << std::setw(8)
            << fixed(field(m, "written_per_lap"), 2) << std::setw(8)
            << fixed(field(m, "taken_per_lap"), 2) << "\n";
    }
}

// The spreads of the rings and the lockstep runs, and the cost of a step per process.
void print_bench_tables(const nlohmann::json& j, std::ostream& err) {
  print_spreads(j, err);
  if (j.contains("lockstep"))
    for (const auto& [v, r] : j["lockstep"].items()) {
      print_cost(err, "lockstep over " + v + " (median run)", r["cost"]);
      print_split(err, "lockstep over " + v, r.value("cost_split", nlohmann::json()));
    }
  if (j.contains("per_node")) {
    print_cost(err, "12 per-node controllers (median run)", j["per_node"]["cost"]);
    print_split(err, "12 per-node controllers",
                j["per_node"].value("cost_split", nlohmann::json()));
  }
  print_ring_costs(j, err);
  err << std::flush;
}
}  // namespace

int bench(const BenchOptions& o, std::ostream& out) {
  std::string name = o.scenario;
  if (name.empty()) {
    // The default scenario when its controller exists, else Fig. 5 (no control).
    name = "fig5_roll30_none";
    try {
      const Scenario sc = load_scenario(resolve_scenario(default_scenario_name()));
      make_controller(make_setup(sc).design, sc.controller);
      name = default_scenario_name();
    } catch (const std::exception&) {
    }
  }
  distributed::BenchConfig c;
  c.scenario_path = resolve_scenario(name);
  c.steps = o.steps;
  c.roundtrips = o.roundtrips;
  c.memory = o.memory;
  c.domain = o.domain;
  c.per_node = o.per_node;
  c.swap = o.swap;
  c.ring = o.ring;
  c.secure = o.secure;
  c.repeats = o.repeats;
  c.pin_chain = o.pin_chain;
  // Progress and the verdicts go to stderr; stdout carries the JSON alone, for machines.
  c.progress = &std::cerr;
  const nlohmann::json j = distributed::bench(c);
  print_bench_tables(j, std::cerr);
  print_bench_verdicts(j, std::cerr);
  out << j.dump(2) << "\n";
  return 0;
}

}  // namespace scole::cli
