#include "scenario/setup.hpp"

#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <deque>
#include <iomanip>
#include <random>
#include <sstream>
#include <stdexcept>

#include "plant/lumped_mass.hpp"
#include "plant/scole_model.hpp"

namespace scole {

std::shared_ptr<const RunSetup> load_setup(const std::string& path, long long steps,
                                           SetupParts parts) {
  return std::make_shared<const RunSetup>(make_setup(load_for_run(path, steps), parts));
}

namespace {

// The maneuver's reference profile (continuous switching) and the profile its command follows
// (switched at samples when the scenario says so); an error names the keys that give it.
void plan_maneuver(const Scenario& sc, const Eigen::Vector3d& n, RunSetup& s) {
  ManeuverSpec ms;
  ms.axis = n;
  ms.theta_f_rad = sc.maneuver.angle_rad;
  ms.I_axis_slugft2 = s.I_axis;
  ms.M_max_ftlb = sc.maneuver.M_max_ftlb;
  ms.switching = Switching::Continuous;
  try {
    s.reference = Maneuver(ms);
    if (sc.maneuver.discrete_switching) {
      ms.switching = Switching::Discrete;
      ms.dt_s = sc.dt_s();
    }
    s.command = Maneuver(ms);
    if (!std::isfinite(s.command.duration()) || !std::isfinite(s.reference.duration()))
      throw std::invalid_argument("the maneuver's duration is not finite");
  } catch (const std::invalid_argument& e) {
    std::ostringstream os;
    os << std::setprecision(17) << sc.source_path
       << ": 'maneuver.angle_deg' = " << sc.maneuver.angle_rad * 180 / 3.14159265358979323846
       << ", 'maneuver.M_max_ftlb' = " << sc.maneuver.M_max_ftlb << " (about an axis of inertia "
       << s.I_axis << " slug ft^2): " << e.what();
    throw std::invalid_argument(os.str());
  }
}

// The distribution's mass error: each node's 6 entries of the Eq. (22) loads scaled by
// 1 +- error, the sign from the low bit of a fixed std::mt19937 sequence (the standard defines
// its output exactly, so the perturbation is the same everywhere).
void perturb_distribution(const Scenario& sc, RunSetup& s) {
  s.Fa_dist = s.rt.Fa;
  s.Fcen_dist = s.rt.Fcen;
  if (sc.maneuver.distribution_mass_error > 0) {
    std::mt19937 signs(15u);
    for (int i = 0; i < s.fe.dof() / 6; ++i) {
      const double f = 1 + ((signs() & 1u) ? 1 : -1) * sc.maneuver.distribution_mass_error;
      s.Fa_dist.segment<6>(6 * i) *= f;
      s.Fcen_dist.segment<6>(6 * i) *= f;
    }
  }
}

// The actuators' and sensors' specs from their scenario entries, and the moment node's moment
// actuators among them.
void place_actuators_and_sensors(const Scenario& sc, RunSetup& s) {
  const Structure& st = s.fe.structure;
  s.maneuver_actuators.assign(3, -1);
  // An actuator's or a sensor's name, node and direction, from its scenario entry.
  auto place = [&](auto& spec, const auto& e) {
    spec.name = e.name;
    spec.node = st.node_index(e.node);
    spec.dir = e.dir;
  };
  for (const auto& e : sc.actuators) {
    ActuatorSpec a;
    place(a, e);
    a.a_per_s = sc.act_a_per_s;
    a.b = sc.act_b;
    a.ideal = !sc.act_dynamics;
    a.saturation = e.limit;
    a.failure = e.failure;
    a.fail_step = e.fail_step;
    if (a.node == s.moment_node && a.dir >= 3)
      s.maneuver_actuators[a.dir - 3] = static_cast<int>(s.actuators.size());
    s.actuators.push_back(a);
  }
  for (const auto& e : sc.sensors) {
    SensorSpec k;
    place(k, e);
    k.kind = e.kind;
    k.noise_std = sc.sensor_noise_std;
    k.quantum = sc.sensor_quantum;
    k.bias = sc.sensor_bias;
    s.sensors.push_back(k);
  }
}

// Switched at samples, the distributed maneuver's Eq. (22) loads go through the actuators: one
// at every DOF that the loads reach.
void map_dof_actuators(const Scenario& sc, RunSetup& s) {
  const int dof = s.fe.dof();
  s.dof_actuator.assign(dof, -1);
  for (size_t i = 0; i < s.actuators.size(); ++i)
    s.dof_actuator[6 * s.actuators[i].node + s.actuators[i].dir] = static_cast<int>(i);
  for (int d = 0; d < dof; ++d)
    if (s.dof_actuator[d] < 0 && (s.rt.Fa(d) != 0 || s.rt.Fcen(d) != 0))
      throw std::invalid_argument(
          sc.source_path +
          ": 'maneuver.realization' = \"distributed\" with discrete switching needs an actuator "
          "at every DOF (actuators.set = \"distributed\")");
}

// The maneuver's applied load: the distributed Eq. (22) forces (equal to the inertial load of
// the rigid rotation), or a pure moment at the moment node (the shuttle unless
// maneuver.moment_node says otherwise) equal to that load's resultant about the centre of
// mass (continuous switching; so the rigid-body modes see no net load), or nothing here when
// that node's actuators apply the moment switched at samples.
void maneuver_loads(const Scenario& sc, RunSetup& s) {
  const int dof = s.fe.dof();
  s.Va = Eigen::VectorXd::Zero(dof);
  s.Vc = Eigen::VectorXd::Zero(dof);
  if (sc.maneuver.enabled && sc.maneuver.realization == ManeuverRealization::Distributed &&
      !sc.maneuver.discrete_switching) {
    s.Va = s.Fa_dist;
    s.Vc = s.Fcen_dist;
  } else if (sc.maneuver.enabled && !sc.maneuver.discrete_switching) {
    const Eigen::MatrixXd R = rigid_body_modes(s.fe.structure);  // about the origin
    const Eigen::Vector3d& c = s.ma.mass.cm_ft;
    for (int d = 0; d < 3; ++d) {
      // Generalized force of the inertial load on the rotation about e_d through c.
      const Eigen::Vector3d e = Eigen::Vector3d::Unit(d);
      const Eigen::VectorXd rot = R.middleCols(3, 3) * e - R.leftCols(3) * e.cross(c);
      s.Va(6 * s.moment_node + 3 + d) = rot.dot(s.rt.Fa);
      s.Vc(6 * s.moment_node + 3 + d) = rot.dot(s.rt.Fcen);
    }
  }
}

// The design model the controllers are built from (what the plant publishes): the first
// design.modes premaneuver modes, which may be fewer than the plant integrates.
void design_model(const Scenario& sc, RunSetup& s) {
  const Structure& st = s.fe.structure;
  const int p = static_cast<int>(s.actuators.size());
  DesignModel& dm = s.design;
  const int nm = sc.design_modes_or_plant();
  const Eigen::MatrixXd X = s.ma.X.leftCols(nm);
  const Eigen::MatrixXd MX = s.fe.M * X;
  dm.omega_rad_s.resize(nm);
  for (int r = 0; r < nm; ++r) dm.omega_rad_s(r) = r < 6 ? 0.0 : std::sqrt(s.ma.lambda(r));
  // The mass of Eq. (64) at each sensor and actuator: its node's lumped mass (lumped_mass.hpp),
  // which does not change as the mesh is refined. An actuator at every DOF (the "distributed"
  // set) realizes Eq. (50) and Eq. (60) exactly with the consistent mass matrix; discrete
  // actuators get the lumped mass in Eq. (50)'s projection and a diagonal Eq. (60) block, so that
  // no law's gains depend on the mesh.
  const bool every_dof = sc.actuator_set == "distributed";
  const int ns = static_cast<int>(s.sensors.size());
  dm.X_sensor.resize(ns, nm);
  dm.MX_sensor.resize(ns, nm);
  dm.m_sensor.resize(ns);
  for (int i = 0; i < ns; ++i) {
    const int d = 6 * s.sensors[i].node + s.sensors[i].dir;
    dm.sensors.push_back({s.sensors[i].name, d, static_cast<int>(s.sensors[i].kind)});
    dm.X_sensor.row(i) = X.row(d);
    dm.MX_sensor.row(i) = MX.row(d);
    dm.m_sensor(i) = lumped_node_mass(st, s.sensors[i].node, s.sensors[i].dir);
  }
  dm.X_actuator.resize(p, nm);
  dm.MX_actuator.resize(p, nm);
  dm.m_actuator.resize(p);
  dm.M_actuator.resize(p, p);
  for (int i = 0; i < p; ++i) {
    const int d = 6 * s.actuators[i].node + s.actuators[i].dir;
    dm.actuators.push_back({s.actuators[i].name, d, 0});
    dm.X_actuator.row(i) = X.row(d);
    dm.m_actuator(i) = lumped_node_mass(st, s.actuators[i].node, s.actuators[i].dir);
    if (every_dof) {
      dm.MX_actuator.row(i) = MX.row(d);
      for (int j = 0; j < p; ++j)
        dm.M_actuator(i, j) = s.fe.M(d, 6 * s.actuators[j].node + s.actuators[j].dir);
    } else {
      dm.MX_actuator.row(i) = dm.m_actuator(i) * X.row(d);
      dm.M_actuator.row(i).setZero();
      dm.M_actuator(i, i) = dm.m_actuator(i);
    }
  }
  dm.act_a_per_s = sc.act_a_per_s;
  dm.act_b = sc.act_b;
  dm.dt_s = sc.dt_s();
}

}  // namespace

RunSetup make_setup(const Scenario& sc, SetupParts parts) {
  const bool full = parts == SetupParts::Full;
  RunSetup s;
  s.parts = parts;
  s.sc = sc;
  const ModelFile mf = load_model_file(sc.model_path);
  s.fe = assemble(build_structure(mf.params));
  if (full)
    s.ma = model_modal_analysis(s.fe, sc.model_path);
  else
    s.ma.mass = modal_mass_properties(s.fe);  // the same, without the modes
  const Structure& st = s.fe.structure;
  s.shuttle = st.node_index("shuttle");
  s.hub = st.node_index("hub");
  const Eigen::Vector3d n = sc.maneuver.axis.normalized();
  s.rt = rotating_terms(s.fe, n, s.ma.mass.cm_ft, full ? RotatingParts::All : RotatingParts::Loads);
  s.I_axis = n.dot(s.ma.mass.inertia_cm_slugft2 * n);
  if (sc.maneuver.enabled) plan_maneuver(sc, n, s);
  s.moment_node = st.node_index(sc.maneuver.moment_node);
  perturb_distribution(sc, s);
  place_actuators_and_sensors(sc, s);
  if (sc.maneuver.enabled && sc.maneuver.realization == ManeuverRealization::Distributed &&
      sc.maneuver.discrete_switching)
    map_dof_actuators(sc, s);
  if (!full) return s;

  const int dof = s.fe.dof();
  const int p = static_cast<int>(s.actuators.size());
  s.B = Eigen::MatrixXd::Zero(dof, p + 1);
  s.B.leftCols(p) = actuator_matrix(dof, s.actuators);
  if (sc.disturbance.enabled)
    s.B(6 * st.node_index(sc.disturbance.node) + sc.disturbance.dir, p) = 1.0;
  maneuver_loads(sc, s);
  s.Xr = s.ma.X.leftCols(6);
  s.MXr = s.fe.M * s.Xr;
  design_model(sc, s);
  return s;
}

Eigen::VectorXd sensor_truth(const RunSetup& s, const PlantOutput& o) {
  return sensor_truth(s, o.x.data(), o.x_dot.data(), o.x_ddot.data());
}

Eigen::VectorXd sensor_truth(const RunSetup& s, const double* x, const double* x_dot,
                             const double* x_ddot) {
  Eigen::VectorXd y(s.sensors.size());
  for (size_t i = 0; i < s.sensors.size(); ++i) {
    const int d = 6 * s.sensors[i].node + s.sensors[i].dir;
    switch (s.sensors[i].kind) {
      case SensorSpec::Kind::Displacement:
        y(i) = x[d];
        break;
      case SensorSpec::Kind::Velocity:
        y(i) = x_dot[d];
        break;
      case SensorSpec::Kind::Acceleration:
        y(i) = x_ddot[d];
        break;
    }
  }
  return y;
}

Eigen::VectorXd maneuver_command(const RunSetup& s, long long k) {
  Eigen::VectorXd c = Eigen::VectorXd::Zero(s.actuators.size());
  if (!s.sc.maneuver.enabled || !s.sc.maneuver.discrete_switching) return c;
  if (s.sc.maneuver.realization == ManeuverRealization::Distributed) {
    // Eq. (22) at the sample: each DOF's share of the rigid rotation's inertial load for the
    // profile switched at samples, held over the step.
    const double wd = s.command.moment_at_step(k) / s.I_axis;
    const double w = s.command.theta_dot(k * s.sc.dt_s());
    for (size_t d = 0; d < s.dof_actuator.size(); ++d)
      if (s.dof_actuator[d] >= 0) c(s.dof_actuator[d]) = wd * s.Fa_dist(d) + w * w * s.Fcen_dist(d);
    return c;
  }
  const Eigen::Vector3d m = s.command.moment_at_step(k) * s.command.axis();
  for (int d = 0; d < 3; ++d)
    if (s.maneuver_actuators[d] >= 0) c(s.maneuver_actuators[d]) = m(d);
  return c;
}

Eigen::VectorXd actuator_input(const RunSetup& s, const Eigen::VectorXd& cmd) {
  (void)s;
  return cmd;
}

ForceProfile with_disturbance(const RunSetup& s, long long k, ForceProfile p) {
  const int n = static_cast<int>(p.F_start.size());
  auto grow = [n](Eigen::VectorXd& v, double last) {
    v.conservativeResize(n + 1);
    v(n) = last;
  };
  const Disturbance& d = s.sc.disturbance;
  const double f =
      d.enabled && k >= d.start_step && k < d.start_step + d.duration_steps ? d.force_lbf : 0.0;
  grow(p.F_start, f);
  grow(p.Fc_applied, 0.0);
  grow(p.a_per_s, 0.0);  // a = b = 0: constant over the interval
  grow(p.b, 0.0);
  return p;
}

Eigen::Vector3d antenna_rotation(const RunSetup& s, const Eigen::VectorXd& x) {
  return x.segment<3>(6 * s.hub + 3) - x.segment<3>(6 * s.shuttle + 3);
}

namespace {
// Whether every entry is finite, from the exponent bits (an integer OR that vectorizes; this
// runs every step on every DOF).
bool finite(const Eigen::VectorXd& v) {
  constexpr std::uint64_t kExponent = 0x7ff0000000000000ull, kOne = 1ull << 52;
  std::uint64_t any = 0;
  for (Eigen::Index i = 0; i < v.size(); ++i) {
    std::uint64_t bits;
    std::memcpy(&bits, v.data() + i, sizeof bits);
    any |= (bits & kExponent) + kOne;
  }
  return (any >> 63) == 0;
}
}  // namespace

std::string check_state(const RunSetup& s, const PlantOutput& o) {
  if (!finite(o.x) || !finite(o.x_dot) || !finite(o.x_ddot)) return "non-finite plant state";
  const Eigen::Vector3d rot = antenna_rotation(s, o.x);
  if (rot.cwiseAbs().maxCoeff() > s.sc.max_relative_rotation_rad) {
    std::ostringstream os;
    os << "small-motion assumption broken: antenna rotation relative to the shuttle "
       << rot.cwiseAbs().maxCoeff()
       << " rad > limits.max_relative_rotation_rad = " << s.sc.max_relative_rotation_rad;
    return os.str();
  }
  // Elastic displacement: x less its rigid-body part.
  // Without temporaries on the heap (this runs every step): the six rigid-body amplitudes,
  // then each node's translation less its rigid-body part.
  const Eigen::Matrix<double, 6, 1> rigid = s.MXr.transpose() * o.x;
  double worst = 0;
  for (int i = 0; i + 2 < o.x.size(); i += 6) {
    const Eigen::Vector3d el = o.x.segment<3>(i) - s.Xr.middleRows<3>(i) * rigid;
    worst = std::max(worst, el.norm());
  }
  if (worst > s.sc.max_displacement_ft) {
    std::ostringstream os;
    os << "small-motion assumption broken: elastic displacement " << worst
       << " ft > limits.max_displacement_ft = " << s.sc.max_displacement_ft;
    return os.str();
  }
  return "";
}

}  // namespace scole
