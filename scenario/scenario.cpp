#include "scenario/scenario.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <fstream>
#include <set>

#include "common/paths/paths.hpp"
#include "common/toml/toml_reader.hpp"
#include "controllers/laws.hpp"
#include "plant/scole_model.hpp"
#include "scenario/roster.hpp"

namespace scole {

namespace {
constexpr double kPi = 3.14159265358979323846;

std::string dir_of(const std::string& path) {
  const auto p = path.find_last_of('/');
  return p == std::string::npos ? "." : path.substr(0, p);
}
bool file_exists(const std::string& p) { return std::ifstream(p).good(); }

ActuatorSpec::Failure parse_failure(const Reader& r, const std::string& key, const std::string& v) {
  using F = ActuatorSpec::Failure;
  return r.one_of<F>(key, v, {{"none", F::None}, {"dead", F::Dead}, {"stuck", F::Stuck}},
                     "\"none\", \"dead\" or \"stuck\"");
}
SensorSpec::Kind parse_kind(const Reader& r, const std::string& key, const std::string& v) {
  using K = SensorSpec::Kind;
  return r.one_of<K>(key, v,
                     {{"displacement", K::Displacement},
                      {"velocity", K::Velocity},
                      {"acceleration", K::Acceleration}},
                     "displacement, velocity or acceleration");
}
// A direction as a unit vector: scaled by its largest component first, so that no component
// of a finite vector overflows on the way.
Eigen::Vector3d unit_vector(const Reader& r, const std::string& key, const std::vector<double>& v) {
  const Eigen::Vector3d a(v[0], v[1], v[2]);
  const double m = a.cwiseAbs().maxCoeff();
  if (!(m > 0)) r.fail("'" + key + "' = [0, 0, 0]: must not be zero");
  return (a / m).normalized();
}
// The optional direction `key` of table `tname` as a unit vector; `def` when it is absent.
Eigen::Vector3d direction_or(const Reader& r, const toml::table& t, const std::string& tname,
                             const std::string& key, const Eigen::Vector3d& def) {
  if (!t.get(key)) return def;
  const auto v = r.numbers(t, tname, key);
  if (v.size() != 3) r.fail("'" + tname + "." + key + "' must have 3 components");
  return unit_vector(r, tname + "." + key, v);
}
int parse_dir_key(const Reader& r, const std::string& key, const std::string& v) {
  try {
    return static_cast<int>(parse_dir(v));
  } catch (const std::invalid_argument& e) {
    r.fail("'" + key + "': " + e.what());
  }
}
}  // namespace

std::string scenarios_dir() {
  if (const char* env = std::getenv("SCOLE_SCENARIOS")) return env;
  return data_dir() + "/scenarios";
}
std::string default_scenario_name() { return "fig6_roll30_udc10"; }

std::string resolve_scenario(const std::string& name_or_path) {
  if (name_or_path.find('/') != std::string::npos || file_exists(name_or_path)) return name_or_path;
  const std::string p = scenarios_dir() + "/" + name_or_path + ".toml";
  if (file_exists(p)) return p;
  throw std::invalid_argument("unknown scenario '" + name_or_path + "' (no file " + p + ")");
}

std::vector<ActuatorEntry> actuator_set(const std::string& name, const Structure& s, bool limits) {
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<ActuatorEntry> out;
  auto add = [&](const std::string& node, const std::string& dir, double limit) {
    ActuatorEntry e;
    e.node = node;
    e.dir = static_cast<int>(parse_dir(dir));
    e.name = node + "_" + dir;
    e.limit = limits ? limit : inf;
    out.push_back(e);
  };
  if (name == "none") return out;
  if (name == "distributed") {
    for (const auto& n : s.nodes)
      for (int d = 0; d < 6; ++d) add(n.name, dir_name(d), inf);
    return out;
  }
  if (name == "shuttle6" || name == "scole10" || name == "scole12") {
    // Sec. VII: 6 on the shuttle (3 forces limited to 2 lb, 3 moments to 20 ft-lb).
    for (const char* d : {"x", "y", "z"}) add("shuttle", d, 2.0);
    for (const char* d : {"rx", "ry", "rz"}) add("shuttle", d, 20.0);
  }
  if (name == "scole10" || name == "scole12") {
    // Two thrusters at the end of the mast and two at the antenna hub (0.15 lb), across the
    // mast (x0, y0).
    add("mast_tip", "x", 0.15);
    add("mast_tip", "y", 0.15);
    add("hub", "x", 0.15);
    add("hub", "y", 0.15);
  }
  if (name == "scole12") {
    // The two more thrusters of Fig. 12: z0 at the hub, y0 at the antenna tip.
    add("hub", "z", 0.15);
    add("antenna_tip", "y", 0.15);
  }
  if (out.empty())
    throw std::invalid_argument("unknown actuator set '" + name +
                                "' (expected none, shuttle6, scole10, scole12, distributed)");
  return out;
}

namespace {

// A law's table: its type, and each parameter checked against the law's own list (kind and
// range) so that a wrong type, an unknown key or a value out of range names the key. An
// external law's keys are its own process's: numbers and strings, passed on as they are.
ControllerSettings parse_law(const Reader& r, const toml::table& c, const std::string& tn,
                             std::initializer_list<const char*> structural) {
  ControllerSettings law;
  law.key = tn;
  law.type = r.string(c, tn, "type");
  std::set<std::string> skip(structural.begin(), structural.end());
  skip.insert("type");
  const std::vector<LawParam>* params = law_params(law.type);
  if (!params && law.type != "external") {
    std::string types;
    for (const auto& t : law_types()) types += t + ", ";
    r.fail("'" + tn + ".type' = " + Reader::quote(law.type) + ": expected " + types +
           "or external");
  }
  for (const auto& [k, v] : c) {
    const std::string key(k.str());
    if (skip.count(key)) continue;
    const std::string full = tn + "." + Reader::quote_key(key);
    if (!params) {  // external
      if (v.is_string())
        law.words[key] = v.as_string()->get();
      else
        law.numbers[key] = r.number(c, tn, key);
      continue;
    }
    const LawParam* lp = nullptr;
    for (const auto& q : *params)
      if (q.key == key) lp = &q;
    if (!lp) {
      std::string keys;
      for (const auto& q : *params) keys += (keys.empty() ? "" : ", ") + q.key;
      r.fail("unknown key '" + full + "' for type \"" + law.type +
             "\" (its keys: " + (keys.empty() ? std::string("none") : keys) + ")");
    }
    switch (lp->kind) {
      case LawParamKind::Real: {
        const double x = r.number(c, tn, key);
        if (!lp->admits(x))
          r.fail("'" + full + "' = " + num(x) + ": expected a number in " + lp->range());
        law.numbers[key] = x;
        break;
      }
      case LawParamKind::Integer: {
        const long long x = r.integer(c, tn, key);
        if (!lp->admits(static_cast<double>(x)))
          r.fail("'" + full + "' = " + std::to_string(x) + ": expected an integer in " +
                 lp->range());
        law.numbers[key] = static_cast<double>(x);
        break;
      }
      case LawParamKind::Flag: {
        double x = 0;
        if (auto b = v.as_boolean())
          x = b->get() ? 1 : 0;
        else if (auto i = v.as_integer(); i && (i->get() == 0 || i->get() == 1))
          x = static_cast<double>(i->get());
        else
          r.fail("'" + full + "' = " + Reader::show(v) + ": expected true, false, 0 or 1");
        law.numbers[key] = x;
        break;
      }
      case LawParamKind::Word: {
        const std::string x = r.string(c, tn, key);
        std::string words;
        bool ok = false;
        for (const auto& w : lp->words) {
          ok = ok || w == x;
          words += (words.empty() ? "\"" : ", \"") + w + "\"";
        }
        if (!ok) r.fail("'" + full + "' = " + Reader::quote(x) + ": expected " + words);
        law.words[key] = x;
        break;
      }
    }
  }
  return law;
}

std::vector<int> actuator_indices(const Reader& r, const toml::table& c, const std::string& tn,
                                  const Scenario& sc) {
  std::vector<int> idx;
  for (const std::string& n : r.strings(c, tn, "actuators")) {
    int found = -1;
    for (size_t i = 0; i < sc.actuators.size(); ++i)
      if (sc.actuators[i].name == n) found = static_cast<int>(i);
    if (found < 0)
      r.fail("'" + tn + ".actuators': unknown actuator " + Reader::quote(n) +
             " (not among those of 'actuators.set' = \"" + sc.actuator_set +
             "\" and [[actuator]])");
    if (std::find(idx.begin(), idx.end(), found) != idx.end())
      r.fail("'" + tn + ".actuators': \"" + n + "\" named twice");
    idx.push_back(found);
  }
  if (idx.empty()) r.fail("'" + tn + ".actuators' must name at least one actuator");
  std::sort(idx.begin(), idx.end());
  return idx;
}

void valid_name(const Reader& r, const std::string& key, const std::string& name) {
  if (name.empty() || name.size() > 64)
    r.fail("'" + key + "' = \"" + name + "\": expected 1 to 64 characters");
  for (char ch : name)
    if (!(std::isalnum(static_cast<unsigned char>(ch)) || ch == '_' || ch == '-'))
      r.fail("'" + key + "' = \"" + name + "\": only letters, digits, '_' and '-'");
}

// [[controllers]]: the controllers beside the main one, in the order listed.
std::vector<ControllerDef> read_extra_controllers(const Reader& r, const Scenario& sc) {
  const int p = static_cast<int>(sc.actuators.size());
  std::vector<ControllerDef> extra;
  r.each_table("controllers", [&](const toml::table& t, const std::string& tn) {
    ControllerDef d;
    d.name = r.string(t, tn, "name");
    valid_name(r, tn + ".name", d.name);
    d.law = parse_law(r, t, tn, {"name", "actuators", "per_node", "active", "shadow"});
    if (t.get("actuators"))
      d.actuators = actuator_indices(r, t, tn, sc);
    else
      for (int a = 0; a < p; ++a) d.actuators.push_back(a);
    d.per_node = r.boolean_or(t, tn, "per_node", false);
    d.active = r.boolean_or(t, tn, "active", false);
    d.shadow = r.boolean_or(t, tn, "shadow", false);
    if (d.active && d.shadow) r.fail("'" + tn + "': 'active' and 'shadow' exclude each other");
    extra.push_back(d);
  });
  return extra;
}

// [controller]: the main controller, active from step 0.
ControllerDef read_main_controller(const Reader& r, const Scenario& sc) {
  ControllerDef main;
  main.name = "controller";
  main.active = true;
  if (const toml::table* c = r.table_opt("controller")) {
    main.law = parse_law(r, *c, "controller", {"name", "actuators", "per_node"});
    main.name = r.string_or(*c, "controller", "name", "controller");
    valid_name(r, "controller.name", main.name);
    main.per_node = r.boolean_or(*c, "controller", "per_node", false);
    if (c->get("actuators")) main.actuators = actuator_indices(r, *c, "controller", sc);
  }
  return main;
}

// The main controller without 'controller.actuators' drives every actuator no other active
// controller drives; when none is left, the others drive everything and it stands by.
void give_main_the_rest(const Reader& r, const std::vector<ControllerDef>& extra, int p,
                        ControllerDef& main) {
  std::vector<bool> taken(p, false);
  for (const auto& d : extra)
    if (d.active)
      for (int a : d.actuators) taken[a] = true;
  for (int a = 0; a < p; ++a)
    if (!taken[a]) main.actuators.push_back(a);
  if (main.actuators.empty()) {
    if (r.table_opt("controller") && main.law.type != "none")
      r.fail(
          "'controller' drives no actuator: the active [[controllers]] drive them all "
          "(give 'controller.actuators', or make the other controllers standbys)");
    main.active = false;
  }
}

// Every actuator driven by exactly one active controller.
void check_actuator_owners(const Reader& r, const Scenario& sc) {
  const int p = static_cast<int>(sc.actuators.size());
  std::vector<std::string> owner(p);
  for (const auto& d : sc.controllers) {
    if (!d.active) continue;
    for (int a : d.actuators) {
      if (!owner[a].empty())
        r.fail("actuator '" + sc.actuators[a].name + "' is driven by two active controllers, '" +
               owner[a] + "' and '" + d.name + "' (set 'active' or 'actuators')");
      owner[a] = d.name;
    }
  }
  std::string keys;  // where the actuators are given out
  for (const auto& d : sc.controllers)
    if (d.active) keys += (keys.empty() ? "'" : ", '") + d.law.key + ".actuators'";
  for (int a = 0; a < p; ++a)
    if (owner[a].empty())
      r.fail("actuator '" + sc.actuators[a].name +
             "' is driven by no active controller (the actuators of 'controller' and of the "
             "active [[controllers]]: " +
             (keys.empty() ? std::string("none") : keys) + ")");
}

// [[swap]]: the scheduled changes of controller, in step order.
void read_swaps(const Reader& r, Scenario& sc) {
  r.each_table("swap", [&](const toml::table& t, const std::string& tn) {
    r.only(t, tn, {"step", "to", "from"});
    SwapEntry e;
    const toml::node* st = t.get("step");
    if (!st || !st->as_integer()) r.fail("'" + tn + ".step' must be an integer step");
    e.step = st->as_integer()->get();
    e.to = r.string(t, tn, "to");
    e.from = r.string_or(t, tn, "from", "");
    e.how = "scheduled";
    if (e.step < 1 || e.step >= sc.steps)
      r.fail("'" + tn + ".step' = " + std::to_string(e.step) + ": expected 1 to " +
             std::to_string(sc.steps - 1) + " (the run's " + std::to_string(sc.steps) +
             " steps: 'scenario.duration_s' / 'scenario.dt_s')");
    if (!sc.swaps.empty() && e.step < sc.swaps.back().step)
      r.fail("'" + tn + ".step': swaps must be listed in step order");
    sc.swaps.push_back(e);
  });
}

// [faults]: what a controller's failure leads to.
void read_faults(const Reader& r, Scenario& sc) {
  const toml::table* f = r.table_opt("faults");
  if (!f) return;
  r.only(*f, "faults", {"controller", "fallback", "max_restarts", "restart_timeout_s", "lease_s"});
  sc.faults.lease_s = r.number_in_or(*f, "faults", "lease_s", 0.1, 60, 1.0);
  using P = ControllerFaultPolicy;
  sc.faults.controller =
      r.one_of<P>("faults.controller", r.string_or(*f, "faults", "controller", "abort"),
                  {{"abort", P::Abort}, {"restart", P::Restart}, {"fallback", P::Fallback}},
                  "abort, restart or fallback");
  sc.faults.fallback = r.string_or(*f, "faults", "fallback", "");
  sc.faults.max_restarts =
      static_cast<int>(r.integer_in_or(*f, "faults", "max_restarts", 0, 1000, 3));
  sc.faults.restart_timeout_s = r.number_in_or(*f, "faults", "restart_timeout_s", 0, 86400, 30);
  if (!(sc.faults.restart_timeout_s > 0)) r.fail("'faults.restart_timeout_s' must be positive");
  if (sc.faults.controller == ControllerFaultPolicy::Fallback) {
    if (sc.faults.fallback.empty())
      r.fail("'faults.fallback': policy fallback needs the standby's name");
    const int i = controller_index(sc, sc.faults.fallback);
    if (i < 0) r.fail("'faults.fallback' = \"" + sc.faults.fallback + "\": no such controller");
    if (sc.controllers[i].active)
      r.fail("'faults.fallback' = \"" + sc.faults.fallback +
             "\" is active from step 0, not a standby");
  }
}

// [[launch]]: how the components are started.
void read_launch(const Reader& r, Scenario& sc) {
  r.each_table("launch", [&](const toml::table& t, const std::string& tn) {
    r.only(t, tn, {"components", "command", "join", "exe"});
    LaunchEntry e;
    e.components = r.strings(t, tn, "components");
    e.command = r.string_or(t, tn, "command", "");
    e.join = r.boolean_or(t, tn, "join", false);
    e.exe = r.string_or(t, tn, "exe", "");
    if (!e.exe.empty() && e.join)
      r.fail("'" + tn + ".exe': a joined component is started by someone else");
    if (!e.exe.empty() && e.command.empty()) e.command = "{exe} {args}";
    if (e.join == !e.command.empty())
      r.fail("'" + tn + "': give either 'command' (a template) or 'join = true'");
    if (!e.command.empty() && e.command.find("{exe}") == std::string::npos)
      r.fail("'" + tn + ".command' must contain {exe} (and usually {args})");
    for (const auto& c : e.components)
      if (c != "plant" && c != "sensors" && c != "maneuver" && c != "actuators" &&
          c != "controllers" && controller_index(sc, c) < 0)
        r.fail("'" + tn + ".components': unknown component \"" + c + "\"");
    sc.launch.push_back(e);
  });
}

// [controller], [[controllers]], [[swap]], [faults], [[launch]].
void parse_controllers(const Reader& r, Scenario& sc) {
  const int p = static_cast<int>(sc.actuators.size());
  std::vector<ControllerDef> extra = read_extra_controllers(r, sc);
  ControllerDef main = read_main_controller(r, sc);
  auto needs_actuators = [&](const ControllerSettings& law) {
    if (p == 0 && law.type != "none")
      r.fail("'" + law.key + ".type' = \"" + law.type + "\" needs actuators: 'actuators.set' = \"" +
             sc.actuator_set + "\" with no [[actuator]] gives none");
  };
  needs_actuators(main.law);
  for (const auto& d : extra) needs_actuators(d.law);
  if (main.actuators.empty()) give_main_the_rest(r, extra, p, main);
  sc.controller = main.law;
  sc.controllers.clear();
  sc.controllers.push_back(main);
  for (auto& d : extra) {
    if (controller_index(sc, d.name) >= 0)
      r.fail("'controllers': the name \"" + d.name + "\" is used twice");
    sc.controllers.push_back(d);
  }
  if (p > 0) check_actuator_owners(r, sc);
  read_swaps(r, sc);
  read_faults(r, sc);
  read_launch(r, sc);
}

}  // namespace

int controller_index(const Scenario& sc, const std::string& name) {
  for (size_t i = 0; i < sc.controllers.size(); ++i)
    if (sc.controllers[i].name == name) return static_cast<int>(i);
  return -1;
}

namespace {

// [scenario]: the name, the model and the time grid.
void read_scenario_table(const Reader& r, Scenario& sc) {
  const toml::table& s = r.table("scenario");
  r.only(s, "scenario",
         {"name", "description", "model", "dt_s", "duration_s", "command_delay_steps", "seed",
          "secure"});
  sc.name = r.safe_name("scenario.name", r.string(s, "scenario", "name"));
  sc.description = r.string_or(s, "scenario", "description", "");
  const std::string model = r.string_or(s, "scenario", "model", "");
  for (char ch : model)
    if (static_cast<unsigned char>(ch) < 0x20)
      r.fail("'scenario.model' = " + Reader::quote(model) + ": a path has no control character");
  sc.model_path = model.empty()     ? default_model_path()
                  : model[0] == '/' ? model
                                    : dir_of(sc.source_path) + "/" + model;
  const double dt = r.number(s, "scenario", "dt_s");
  if (!(dt >= 1e-6) || dt > 10)
    r.fail("'scenario.dt_s' = " + num(dt) + ": expected 1e-6 <= dt_s <= 10");
  sc.dt_ns = std::llround(dt * 1e9);
  if (std::abs(sc.dt_ns * 1e-9 - dt) > 1e-15 * dt + 1e-18 || sc.dt_ns <= 0)
    r.fail("'scenario.dt_s' must be a whole number of nanoseconds");
  const double dur = r.number(s, "scenario", "duration_s");
  if (!(dur > 0)) r.fail("'scenario.duration_s' = " + num(dur) + ": must be positive");
  if (!(dur / dt <= static_cast<double>(kMaxScenarioSteps)))
    r.fail("'scenario.duration_s' = " + num(dur) + ": " + num(std::round(dur / dt)) +
           " steps of 'scenario.dt_s' = " + num(dt) + "; at most " +
           std::to_string(kMaxScenarioSteps));
  sc.steps = std::llround(dur / dt);
  if (sc.steps < 1)
    r.fail("'scenario.duration_s' = " + num(dur) + ": shorter than one step of 'scenario.dt_s'");
  sc.command_delay_steps =
      static_cast<int>(r.integer_in_or(s, "scenario", "command_delay_steps", 0, 1000, 0));
  sc.seed = static_cast<std::uint64_t>(
      r.integer_in_or(s, "scenario", "seed", 0, std::numeric_limits<long long>::max(), 1));
  sc.secure = r.string_or(s, "scenario", "secure", "none");
  if (sc.secure != "none" && sc.secure != "sign" && sc.secure != "encrypt")
    r.fail("'scenario.secure' = " + Reader::quote(sc.secure) + ": expected none, sign or encrypt");
}

// plant.integrator: quasi-modal, CVODE (default) or exact stepping where the coefficients are
// constant; full order, the exponential integrator in the complete modal basis (default) or
// CVODE's BDF.
void read_integrator(const Reader& r, const toml::table& p, PlantOptions& ps) {
  const bool full = ps.order == PlantOrder::Full;
  const std::string integ = r.string_or(p, "plant", "integrator", full ? "exponential" : "cvode");
  ps.exact_when_constant = false;
  ps.full_integrator = FullOrderIntegrator::Exponential;
  if (integ == "cvode")
    ps.full_integrator = FullOrderIntegrator::Cvode;
  else if (integ == "exact_when_constant" && !full)
    ps.exact_when_constant = true;
  else if (integ == "exponential" && full)
    ps.full_integrator = FullOrderIntegrator::Exponential;
  else
    r.fail("'plant.integrator' = \"" + integ + "\": expected " +
           (full ? "\"exponential\" or \"cvode\" with 'plant.order' = \"full\""
                 : "\"cvode\" or \"exact_when_constant\" with 'plant.order' = \"quasi_modal\""));
}

// [plant]: the equations, their integrator and the gravity gradient.
void read_plant(const Reader& r, Scenario& sc) {
  const toml::table* p = r.table_opt("plant");
  if (!p) return;
  r.only(*p, "plant",
         {"order", "modes", "rtol", "atol", "integrator", "gravity_gradient", "orbit_radius_ft",
          "local_vertical"});
  // The orbit keys are checked whether or not gravity_gradient uses them.
  const bool gg = r.boolean_or(*p, "plant", "gravity_gradient", false);
  // Earth: mu = 1.407645e16 ft^3/s^2; default orbit radius 6678 km (300 km altitude).
  const double R = r.number_or(*p, "plant", "orbit_radius_ft", 6678e3 / 0.3048);
  if (!(R > 2.09e7) || R > 1e12)
    r.fail("'plant.orbit_radius_ft' = " + num(R) +
           ": expected more than the Earth's radius (2.09e7 ft) and at most 1e12");
  const Eigen::Vector3d lv =
      direction_or(r, *p, "plant", "local_vertical", sc.plant.local_vertical);
  if (gg) {
    sc.plant.orbit_rate2_per_s2 = 1.407645e16 / (R * R * R);
    sc.plant.local_vertical = lv;
  }
  sc.plant.order =
      r.one_of<PlantOrder>("plant.order", r.string_or(*p, "plant", "order", "quasi_modal"),
                           {{"quasi_modal", PlantOrder::QuasiModal}, {"full", PlantOrder::Full}},
                           "\"quasi_modal\" or \"full\"");
  read_integrator(r, *p, sc.plant);
  // At least the 6 rigid-body modes; at most the model's DOF (checked below).
  sc.plant.modes = static_cast<int>(r.integer_in_or(*p, "plant", "modes", 6, 100000, 15));
  sc.plant.rtol = r.number_or(*p, "plant", "rtol", sc.plant.rtol);
  sc.plant.atol = r.number_or(*p, "plant", "atol", sc.plant.atol);
  if (!(sc.plant.rtol >= 1e-14) || sc.plant.rtol > 0.1)
    r.fail("'plant.rtol' = " + num(sc.plant.rtol) + ": expected a number in [1e-14, 0.1]");
  if (!(sc.plant.atol >= 1e-300) || sc.plant.atol > 1)
    r.fail("'plant.atol' = " + num(sc.plant.atol) + ": expected a number in [1e-300, 1]");
}

// [design]: how many modes the controllers are designed with.
void read_design(const Reader& r, Scenario& sc) {
  const toml::table* d = r.table_opt("design");
  if (!d) return;
  r.only(*d, "design", {"modes"});
  sc.design_modes = r.integer_or(*d, "design", "modes", 0);
  if (sc.design_modes < 6 || sc.design_modes > sc.plant.modes)
    r.fail("'design.modes' = " + std::to_string(sc.design_modes) +
           ": expected from 6 (the rigid-body modes) to plant.modes = " +
           std::to_string(sc.plant.modes) + " (the design model is the plant's or smaller)");
}

// [limits]: where the small-motion assumption ends the run.
void read_limits(const Reader& r, Scenario& sc) {
  const toml::table* l = r.table_opt("limits");
  if (!l) return;
  r.only(*l, "limits", {"max_relative_rotation_rad", "max_displacement_ft"});
  sc.max_relative_rotation_rad =
      r.number_or(*l, "limits", "max_relative_rotation_rad", sc.max_relative_rotation_rad);
  sc.max_displacement_ft = r.number_or(*l, "limits", "max_displacement_ft", sc.max_displacement_ft);
  if (!(sc.max_relative_rotation_rad > 0) || sc.max_relative_rotation_rad > 1e6)
    r.fail("'limits.max_relative_rotation_rad' = " + num(sc.max_relative_rotation_rad) +
           ": expected a number in (0, 1e6]");
  if (!(sc.max_displacement_ft > 0) || sc.max_displacement_ft > 1e6)
    r.fail("'limits.max_displacement_ft' = " + num(sc.max_displacement_ft) +
           ": expected a number in (0, 1e6]");
}

// [maneuver]: the rest-to-rest rotation and how its moment is applied.
void read_maneuver(const Reader& r, Scenario& sc) {
  const toml::table* m = r.table_opt("maneuver");
  if (!m) return;
  r.only(*m, "maneuver",
         {"axis", "angle_deg", "M_max_ftlb", "switching", "realization", "moment_node",
          "distribution_mass_error"});
  ManeuverSettings& ms = sc.maneuver;
  ms.enabled = true;
  ms.axis = direction_or(r, *m, "maneuver", "axis", ms.axis);
  // Up to 100 turns, up to 1e6 ft-lbf: every derived time and moment stays finite.
  ms.angle_rad = r.number_in(*m, "maneuver", "angle_deg", -36000, 36000) * kPi / 180;
  ms.M_max_ftlb = r.number(*m, "maneuver", "M_max_ftlb");
  if (!(ms.M_max_ftlb > 0) || ms.M_max_ftlb > 1e6)
    r.fail("'maneuver.M_max_ftlb' = " + num(ms.M_max_ftlb) + ": expected a number in (0, 1e6]");
  ms.discrete_switching =
      r.one_of<bool>("maneuver.switching", r.string_or(*m, "maneuver", "switching", "discrete"),
                     {{"discrete", true}, {"continuous", false}}, "\"discrete\" or \"continuous\"");
  using MR = ManeuverRealization;
  ms.realization =
      r.one_of<MR>("maneuver.realization", r.string_or(*m, "maneuver", "realization", "shuttle"),
                   {{"shuttle", MR::Shuttle}, {"distributed", MR::Distributed}},
                   "\"shuttle\" or \"distributed\"");
  ms.moment_node = r.string_or(*m, "maneuver", "moment_node", "shuttle");
  if (m->get("moment_node") && ms.realization != ManeuverRealization::Shuttle)
    r.fail("'maneuver.moment_node' is for 'maneuver.realization' = \"shuttle\" only");
  ms.distribution_mass_error =
      r.number_in_or(*m, "maneuver", "distribution_mass_error", 0, 0.99, 0);
  if (m->get("distribution_mass_error") && ms.realization != ManeuverRealization::Distributed)
    r.fail(
        "'maneuver.distribution_mass_error' is for 'maneuver.realization' = "
        "\"distributed\" only");
}

// [actuators]: the set and its dynamics; whether the set's limits apply.
bool read_actuators_table(const Reader& r, Scenario& sc) {
  const toml::table* a = r.table_opt("actuators");
  if (!a) {
    sc.actuator_set = "none";
    return false;
  }
  r.only(*a, "actuators", {"set", "a_per_s", "b", "dynamics", "saturation"});
  sc.actuator_set = r.string_or(*a, "actuators", "set", "none");
  sc.act_a_per_s = r.number_in_or(*a, "actuators", "a_per_s", -1e6, 0, -10);
  sc.act_b = r.number_in_or(*a, "actuators", "b", -1e6, 1e6, -sc.act_a_per_s);
  sc.act_dynamics = r.boolean_or(*a, "actuators", "dynamics", true);
  const bool limits = r.boolean_or(*a, "actuators", "saturation", false);
  if (!(sc.act_a_per_s < 0)) r.fail("'actuators.a_per_s' must be negative (a stable lag)");
  if (sc.act_b == 0) r.fail("'actuators.b' must not be zero");
  return limits;
}

// [sensors]: the set and its errors.
void read_sensors_table(const Reader& r, Scenario& sc) {
  const toml::table* sn = r.table_opt("sensors");
  if (!sn) {
    sc.sensor_set = "none";
    return;
  }
  r.only(*sn, "sensors", {"set", "noise_std", "quantum", "bias"});
  sc.sensor_set = r.string_or(*sn, "sensors", "set", "none");
  // Bounded so that a measurement stays far from overflow.
  sc.sensor_noise_std = r.number_in_or(*sn, "sensors", "noise_std", 0, 1e6, 0);
  sc.sensor_quantum = r.number_in_or(*sn, "sensors", "quantum", 0, 1e6, 0);
  sc.sensor_bias = r.number_in_or(*sn, "sensors", "bias", -1e6, 1e6, 0);
  if (sc.sensor_set != "none" && sc.sensor_set != "collocated" && sc.sensor_set != "distributed" &&
      sc.sensor_set != "custom")
    r.fail("'sensors.set' = \"" + sc.sensor_set +
           "\": expected none, collocated, distributed or custom");
}

// A node the scenario names (key `key`) must be one of the model's, else an error listing them.
void check_node(const Reader& r, const Structure& st, const std::string& key,
                const std::string& node) {
  try {
    st.node_index(node);
  } catch (const std::invalid_argument&) {
    std::string valid;
    for (const auto& n : st.nodes) valid += (valid.empty() ? "" : ", ") + n.name;
    for (const auto& [alias, i] : st.aliases) valid += ", " + alias;
    r.fail("'" + key + "' = \"" + node + "\": unknown node (the model's nodes: " + valid + ")");
  }
}

// One [[actuator]]: an entry naming an actuator of the set modifies it (node and dir may then be
// left out: the set's are kept); another adds one (node and dir required).
void read_actuator_entry(const Reader& r, const Structure& st, const toml::table& t,
                         const std::string& tn, Scenario& sc) {
  r.only(t, tn, {"name", "node", "dir", "limit", "failure", "fail_step"});
  ActuatorEntry* existing = nullptr;
  if (t.contains("name"))
    for (auto& a : sc.actuators)
      if (a.name == r.string(t, tn, "name")) existing = &a;
  ActuatorEntry e = existing ? *existing : ActuatorEntry{};
  if (!existing || t.contains("node")) {
    e.node = r.string(t, tn, "node");
    check_node(r, st, tn + ".node", e.node);
  }
  if (!existing || t.contains("dir")) e.dir = parse_dir_key(r, tn + ".dir", r.string(t, tn, "dir"));
  e.name = r.safe_name(tn + ".name", r.string_or(t, tn, "name", e.node + "_" + dir_name(e.dir)));
  e.limit =
      r.number_or(t, tn, "limit", existing ? e.limit : std::numeric_limits<double>::infinity());
  if (!(e.limit > 0) || (t.get("limit") && e.limit > 1e9))
    r.fail("'" + tn + ".limit' = " + num(e.limit) + ": expected a number in (0, 1e9]");
  e.failure = parse_failure(r, tn + ".failure", r.string_or(t, tn, "failure", "none"));
  e.fail_step = r.integer_in_or(t, tn, "fail_step", -1, std::numeric_limits<long long>::max(), -1);
  if (existing) {
    *existing = e;
    return;
  }
  bool merged = false;  // an unnamed entry at a DOF of the set (its default name) modifies it
  for (auto& a : sc.actuators)
    if (a.name == e.name) {
      a = e;
      merged = true;
    }
  if (!merged) sc.actuators.push_back(e);
}

// The actuators: the set's, then each [[actuator]]'s change or addition.
void read_actuators(const Reader& r, const Structure& st, bool limits, Scenario& sc) {
  try {
    sc.actuators = actuator_set(sc.actuator_set, st, limits);
  } catch (const std::invalid_argument& e) {
    r.fail(std::string("'actuators.set': ") + e.what());
  }
  r.each_table("actuator", [&](const toml::table& t, const std::string& tn) {
    read_actuator_entry(r, st, t, tn, sc);
  });
  for (const auto& a : sc.actuators) check_node(r, st, "actuator '" + a.name + "'.node", a.node);
}

// The sensors: the set's (a sensor of each kind at each actuator or at each DOF), then each
// [[sensor]].
void read_sensors(const Reader& r, const Structure& st, Scenario& sc) {
  auto kinds_all = {SensorSpec::Kind::Displacement, SensorSpec::Kind::Velocity,
                    SensorSpec::Kind::Acceleration};
  static const char* kind_names[] = {"disp", "vel", "acc"};
  if (sc.sensor_set == "collocated") {
    for (const auto& a : sc.actuators)
      for (auto k : kinds_all)
        sc.sensors.push_back({a.name + "_" + kind_names[static_cast<int>(k)], a.node, a.dir, k});
  } else if (sc.sensor_set == "distributed") {
    for (const auto& n : st.nodes)
      for (int d = 0; d < 6; ++d)
        for (auto k : kinds_all)
          sc.sensors.push_back(
              {n.name + "_" + dir_name(d) + "_" + kind_names[static_cast<int>(k)], n.name, d, k});
  }
  r.each_table("sensor", [&](const toml::table& t, const std::string& tn) {
    r.only(t, tn, {"name", "node", "dir", "kind"});
    SensorEntry e;
    e.node = r.string(t, tn, "node");
    check_node(r, st, tn + ".node", e.node);
    e.dir = parse_dir_key(r, tn + ".dir", r.string(t, tn, "dir"));
    e.kind = parse_kind(r, tn + ".kind", r.string(t, tn, "kind"));
    e.name = r.safe_name(tn + ".name", r.string_or(t, tn, "name",
                                                   e.node + "_" + dir_name(e.dir) + "_" +
                                                       kind_names[static_cast<int>(e.kind)]));
    sc.sensors.push_back(e);
  });
}

// [disturbance]: a force pulse at one DOF.
void read_disturbance(const Reader& r, const Structure& st, Scenario& sc) {
  const toml::table* d = r.table_opt("disturbance");
  if (!d) return;
  r.only(*d, "disturbance", {"node", "dir", "force_lbf", "start_step", "duration_steps"});
  Disturbance& ds = sc.disturbance;
  ds.enabled = true;
  ds.node = r.string(*d, "disturbance", "node");
  check_node(r, st, "disturbance.node", ds.node);
  ds.dir = parse_dir_key(r, "disturbance.dir", r.string(*d, "disturbance", "dir"));
  ds.force_lbf = r.number_in(*d, "disturbance", "force_lbf", -1e6, 1e6);
  ds.start_step = r.integer_in_or(*d, "disturbance", "start_step", 0, kMaxScenarioSteps, 0);
  ds.duration_steps = r.integer_in_or(*d, "disturbance", "duration_steps", 1, kMaxScenarioSteps, 1);
}

// What only the model can tell: enough DOF for plant.modes, and moment actuators at the
// maneuver's node when its moment is switched at samples.
void check_against_model(const Reader& r, const Structure& st, const Scenario& sc) {
  if (sc.plant.modes > st.dof())
    r.fail("'plant.modes' = " + std::to_string(sc.plant.modes) + ": the model has only " +
           std::to_string(st.dof()) + " DOF");
  if (sc.maneuver.enabled && sc.maneuver.realization == ManeuverRealization::Shuttle)
    check_node(r, st, "maneuver.moment_node", sc.maneuver.moment_node);
  if (sc.maneuver.enabled && sc.maneuver.realization == ManeuverRealization::Shuttle &&
      sc.maneuver.discrete_switching) {
    const int at = st.node_index(sc.maneuver.moment_node);
    bool has = false;
    for (const auto& a : sc.actuators)
      if (st.node_index(a.node) == at && a.dir >= 3) has = true;
    if (!has)
      r.fail("'maneuver': discrete switching at '" + sc.maneuver.moment_node +
             "' ('maneuver.moment_node') needs moment actuators there (actuators.set = "
             "shuttle6, scole10 or scole12 at the shuttle, or [[actuator]] with dir rx, ry, rz)");
  }
}

}  // namespace

Scenario parse_scenario(const std::string& text, const std::string& source_path) {
  const toml::table root = parse_toml(text, source_path);
  Reader r(root, source_path);
  r.only_tables({"scenario", "plant", "limits", "maneuver", "actuators", "actuator", "sensors",
                 "sensor", "disturbance", "controller", "controllers", "swap", "faults", "launch",
                 "design"});
  Scenario sc;
  sc.source_path = source_path;
  sc.text = text;
  read_scenario_table(r, sc);
  read_plant(r, sc);
  read_design(r, sc);
  read_limits(r, sc);
  read_maneuver(r, sc);
  const bool limits = read_actuators_table(r, sc);
  read_sensors_table(r, sc);
  // The model: nodes named in actuators and sensors must exist in it.
  const ModelFile mf = load_model_file(sc.model_path);
  const Structure st = build_structure(mf.params);
  read_actuators(r, st, limits, sc);
  read_sensors(r, st, sc);
  read_disturbance(r, st, sc);
  parse_controllers(r, sc);
  check_against_model(r, st, sc);
  Roster check_swaps(sc);  // throws naming a [[swap]] that cannot happen
  return sc;
}

Scenario load_for_run(const std::string& path, long long steps) {
  Scenario sc = load_scenario(path);
  if (steps >= 0) sc.steps = steps;
  return sc;
}

Scenario load_scenario(const std::string& path) {
  return parse_scenario(read_input_file(path, "scenario file"), path);
}

}  // namespace scole
