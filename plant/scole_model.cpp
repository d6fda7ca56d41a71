#include "plant/scole_model.hpp"

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <iomanip>
#include <sstream>
#include <stdexcept>

#include "common/paths/paths.hpp"
#include "common/toml/toml_reader.hpp"

namespace scole {

namespace {
constexpr double kPi = 3.14159265358979323846;

void require(bool ok, const std::string& key, double value, const std::string& expected) {
  if (ok) return;
  std::ostringstream os;
  os << std::setprecision(17) << "'" << key << "' = " << value << ": expected " << expected;
  throw std::invalid_argument(os.str());
}
// A physical value in [lo, hi]: wide enough for any spacecraft model, narrow enough that the
// mass and stiffness matrices stay far from overflow and their eigen-analysis meaningful.
void require_in(const std::string& key, double v, double lo, double hi) {
  std::ostringstream os;
  os << std::setprecision(6) << "a number in [" << lo << ", " << hi << "]";
  require(v >= lo && v <= hi, key, v, os.str());
}
}  // namespace

const std::vector<double>& table1_hz() {
  static const std::vector<double> t = {0.95626111, 1.02205468, 2.85798288, 4.12238565, 7.13573328,
                                        11.8067296, 14.4703039, 29.3765971, 31.8650183, 35.5681068};
  return t;
}

std::map<std::string, Material> default_materials() {
  // 1 psi = 144 lbf/ft^2; density in slug/ft^3 = (lbm/in^3 * 1728) / 32.174.
  std::map<std::string, Material> m;
  m["steel"] = {"steel", 29.0e6 * 144, 11.2e6 * 144, 0.2836 * 1728 / 32.174};
  m["aluminum"] = {"aluminum", 10.0e6 * 144, 3.77e6 * 144, 0.0975 * 1728 / 32.174};
  return m;
}

void validate(const ScoleParams& p) {
  if (p.materials.empty()) throw std::invalid_argument("'materials': no material defined");
  for (const auto& [name, mat] : p.materials) {
    // Steel: E = 4.2e9 lbf/ft^2, rho = 15 slug/ft^3.
    require_in("materials." + name + ".E_lbf_per_ft2", mat.E_lbf_per_ft2, 1e5, 1e12);
    require_in("materials." + name + ".G_lbf_per_ft2", mat.G_lbf_per_ft2, 1e5, 1e12);
    require_in("materials." + name + ".rho_slug_per_ft3", mat.rho_slug_per_ft3, 1e-3, 1e3);
  }
  auto known = [&](const std::string& key, const std::string& mat) {
    if (!p.materials.count(mat))
      throw std::invalid_argument("'" + key + "' = \"" + mat +
                                  "\": unknown material (no [materials." + mat + "])");
  };
  known("shuttle.material", p.shuttle_material);
  known("mast.material", p.mast_material);
  known("antenna.material", p.antenna_material);
  require_in("shuttle.mass_slug", p.shuttle_mass_slug, 1e-3, 1e6);
  require_in("shuttle.plate_length_x_ft", p.plate_length_x_ft, 1e-2, 1e3);
  require_in("shuttle.plate_width_y_ft", p.plate_width_y_ft, 1e-2, 1e3);
  require_in("mast.length_ft", p.mast_length_ft, 1e-2, 1e4);
  require_in("mast.outer_diameter_ft", p.mast_section.outer_diameter_ft, 1e-4, 1e2);
  require_in("mast.wall_ft", p.mast_section.wall_ft, 1e-6, 1e2);
  require(p.mast_section.wall_ft <= p.mast_section.outer_diameter_ft / 2, "mast.wall_ft",
          p.mast_section.wall_ft, "at most half of mast.outer_diameter_ft");
  require(p.mast_elements >= 1 && p.mast_elements <= kMaxTubeElements, "mast.elements",
          static_cast<double>(p.mast_elements),
          "an integer in [1, " + std::to_string(kMaxTubeElements) + "]");
  require_in("antenna.tube_length_ft", p.antenna_tube_length_ft, 1e-2, 1e4);
  require_in("antenna.outer_diameter_ft", p.antenna_section.outer_diameter_ft, 1e-4, 1e2);
  require_in("antenna.wall_ft", p.antenna_section.wall_ft, 1e-6, 1e2);
  require(p.antenna_section.wall_ft <= p.antenna_section.outer_diameter_ft / 2, "antenna.wall_ft",
          p.antenna_section.wall_ft, "at most half of antenna.outer_diameter_ft");
  require(p.antenna_elements_per_tube >= 1 && p.antenna_elements_per_tube <= kMaxAntennaElements,
          "antenna.elements_per_tube", static_cast<double>(p.antenna_elements_per_tube),
          "an integer in [1, " + std::to_string(kMaxAntennaElements) + "]");
  require_in("antenna.orientation_deg", p.orientation_deg, -3600, 3600);
  require_in("joints.mast_tip_mass_slug", p.joint_mass_mast_tip_slug, 0, 1e6);
  require_in("joints.hub_mass_slug", p.joint_mass_hub_slug, 0, 1e6);
  if (p.target_elastic_hz.empty() || p.target_elastic_hz.size() > 1000)
    throw std::invalid_argument("'targets.elastic_hz': expected 1 to 1000 frequencies");
  for (size_t i = 0; i < p.target_elastic_hz.size(); ++i)
    require_in("targets.elastic_hz[" + std::to_string(i) + "]", p.target_elastic_hz[i], 1e-6, 1e6);
}

namespace {

// Adds nodes, and tubes as equal beam elements, to a structure; a tube's inner nodes are named
// after it (base_1 .. base_{n-1}), its elements base#1 .. base#n.
struct StructureBuilder {
  Structure& s;

  int add_node(const std::string& name, const Eigen::Vector3d& x) {
    s.nodes.push_back({name, x});
    return static_cast<int>(s.nodes.size()) - 1;
  }
  void add_tube(const std::string& base, int a, int b, int n_el, const TubeSection& sec,
                const std::string& mat) {
    int prev = a;
    const Eigen::Vector3d pa = s.nodes[a].p_ft, pb = s.nodes[b].p_ft;
    for (int k = 1; k <= n_el; ++k) {
      int next = b;
      if (k < n_el)
        next = add_node(base + "_" + std::to_string(k), pa + (pb - pa) * (double(k) / n_el));
      s.elements.push_back({base + "#" + std::to_string(k), prev, next, sec, mat});
      prev = next;
    }
  }
  // The index of node `node`, or -1 when the structure has none of that name.
  int find(const std::string& node) const {
    try {
      return s.node_index(node);
    } catch (const std::invalid_argument&) {
      return -1;
    }
  }
};

// Shuttle: a uniform plate whose centre is the shuttle node; the mast root is there too (the
// plate is thin: its half thickness, well under an inch, is neglected as an offset).
int add_shuttle(StructureBuilder& b, const ScoleParams& p) {
  const Material& plate_mat = p.materials.at(p.shuttle_material);
  const double a = p.plate_length_x_ft, w = p.plate_width_y_ft;
  const double t = p.shuttle_mass_slug / (plate_mat.rho_slug_per_ft3 * a * w);
  const int shuttle = b.add_node("shuttle", Eigen::Vector3d::Zero());
  RigidBody plate;
  plate.name = "shuttle_plate";
  plate.node = shuttle;
  plate.mass_slug = p.shuttle_mass_slug;
  const double m = p.shuttle_mass_slug;
  plate.inertia_cm_slugft2 =
      Eigen::Vector3d(m * (w * w + t * t) / 12, m * (a * a + t * t) / 12, m * (a * a + w * w) / 12)
          .asDiagonal();
  b.s.rigid_bodies.push_back(plate);
  return shuttle;
}

// Antenna geometry in the plane z0 = L: the mast's top, the hub and the six rim vertices.
struct AntennaLayout {
  Eigen::Vector3d top, hub;
  std::vector<Eigen::Vector3d> rim;
};
AntennaLayout antenna_layout(const ScoleParams& p) {
  const double L = p.mast_length_ft, r = p.antenna_tube_length_ft;
  const double phi = p.orientation_deg * kPi / 180;
  AntennaLayout g;
  g.top = Eigen::Vector3d(0, 0, L);
  const Eigen::Vector3d u(std::cos(phi), std::sin(phi), 0);
  Eigen::Vector3d rim0_dir;
  if (p.mast_joint == MastJoint::Rim) {
    g.hub = g.top + r * u;
    rim0_dir = -u;
  } else {
    g.hub = g.top;
    rim0_dir = u;
  }
  const double th0 = std::atan2(rim0_dir.y(), rim0_dir.x());
  g.rim.resize(6);
  for (int j = 0; j < 6; ++j)
    g.rim[j] =
        g.hub + r * Eigen::Vector3d(std::cos(th0 + j * kPi / 3), std::sin(th0 + j * kPi / 3), 0);
  if (p.mast_joint == MastJoint::Rim) g.rim[0] = g.top;  // exact, not through trigonometry
  return g;
}

// The mast's nodes, then the joint node it ends on, the antenna's nodes and tubes (spokes, then
// the rim), the aliases and the joint masses.
void add_mast_and_antenna(StructureBuilder& b, const ScoleParams& p, int shuttle) {
  const AntennaLayout g = antenna_layout(p);
  Structure& s = b.s;
  int hub = -1;
  std::vector<int> rim(6, -1);
  const int joint = b.add_node(p.mast_joint == MastJoint::Rim ? "rim_0" : "hub", g.top);
  if (p.mast_joint == MastJoint::Rim)
    rim[0] = joint;
  else
    hub = joint;
  b.add_tube("mast", shuttle, joint, p.mast_elements, p.mast_section, p.mast_material);
  if (hub < 0) hub = b.add_node("hub", g.hub);
  for (int j = 0; j < 6; ++j)
    if (rim[j] < 0) rim[j] = b.add_node("rim_" + std::to_string(j), g.rim[j]);
  const int ne = p.antenna_elements_per_tube;
  for (int j = 0; j < 6; ++j)
    b.add_tube("spoke_" + std::to_string(j), hub, rim[j], ne, p.antenna_section,
               p.antenna_material);
  for (int j = 0; j < 6; ++j)
    b.add_tube("rimtube_" + std::to_string(j), rim[j], rim[(j + 1) % 6], ne, p.antenna_section,
               p.antenna_material);
  s.aliases["mast_tip"] = joint;
  s.aliases["antenna_hub"] = hub;
  s.aliases["antenna_tip"] = rim[3];

  if (p.joint_mass_mast_tip_slug > 0)
    s.point_masses.push_back({"joint_mast_tip", joint, p.joint_mass_mast_tip_slug});
  if (p.joint_mass_hub_slug > 0)
    s.point_masses.push_back({"joint_hub", hub, p.joint_mass_hub_slug});
}

// An [[extra_tube]] between two nodes already in the structure.
void add_extra_tube(StructureBuilder& b, const ScoleParams::ExtraTube& t) {
  const std::string what = "extra_tube '" + t.name + "'";
  auto lookup = [&](const std::string& node, const char* key) {
    const int i = b.find(node);
    if (i < 0) throw std::invalid_argument(what + ": " + key + " = \"" + node + "\" is not a node");
    return i;
  };
  const int a = lookup(t.from, "from"), e = lookup(t.to, "to");
  if (!b.s.materials.count(t.material))
    throw std::invalid_argument(what + ": unknown material '" + t.material + "'");
  require_in(what + ".outer_diameter_ft", t.section.outer_diameter_ft, 1e-4, 1e2);
  require_in(what + ".wall_ft", t.section.wall_ft, 1e-6, t.section.outer_diameter_ft / 2);
  require(t.elements >= 1 && t.elements <= kMaxTubeElements, what + ".elements",
          static_cast<double>(t.elements),
          "an integer in [1, " + std::to_string(kMaxTubeElements) + "]");
  if (a == e) throw std::invalid_argument(what + ": from and to are the same node");
  b.add_tube(t.name, a, e, t.elements, t.section, t.material);
}

// Additions from the model file: nodes, then tubes, then point masses.
void add_extras(StructureBuilder& b, const ScoleParams& p) {
  for (const auto& n : p.extra_nodes) {
    if (b.find(n.name) >= 0)
      throw std::invalid_argument("extra_node '" + n.name + "': name already in use");
    b.add_node(n.name, n.p_ft);
  }
  for (const auto& t : p.extra_tubes) add_extra_tube(b, t);
  for (const auto& m : p.extra_masses) {
    const int node = b.find(m.node);
    if (node < 0)
      throw std::invalid_argument("extra_mass '" + m.name + "': node = \"" + m.node +
                                  "\" is not a node");
    require_in("extra_mass '" + m.name + "'.mass_slug", m.mass_slug, 1e-9, 1e6);
    b.s.point_masses.push_back({m.name, node, m.mass_slug});
  }
}

}  // namespace

Structure build_structure(const ScoleParams& p) {
  validate(p);
  Structure s;
  s.materials = p.materials;
  StructureBuilder b{s};
  const int shuttle = add_shuttle(b, p);
  add_mast_and_antenna(b, p, shuttle);
  add_extras(b, p);
  s.validate();
  return s;
}

// ---------------------------------------------------------------------------------------------
// TOML model file.

namespace {

// [materials.<name>]: each material's constants.
void read_materials(const Reader& r, ScoleParams& p) {
  const toml::table& mats = r.table("materials");
  for (const auto& [k, v] : mats) {
    const std::string name(k.str());
    r.safe_name("materials." + Reader::quote_key(name) + " (the material's name)", name);
    if (!v.is_table()) r.fail("'materials." + name + "' must be a table");
    const toml::table& mt = *v.as_table();
    const std::string tn = "materials." + name;
    r.only(mt, tn, {"E_lbf_per_ft2", "G_lbf_per_ft2", "rho_slug_per_ft3"});
    p.materials[name] = {name, r.number(mt, tn, "E_lbf_per_ft2"), r.number(mt, tn, "G_lbf_per_ft2"),
                         r.number(mt, tn, "rho_slug_per_ft3")};
  }
}

// [shuttle], [mast], [antenna], [joints]: the generated structure's parameters.
void read_shuttle_and_mast(const Reader& r, ScoleParams& p) {
  const toml::table& sh = r.table("shuttle");
  r.only(sh, "shuttle", {"material", "mass_slug", "plate_length_x_ft", "plate_width_y_ft"});
  p.shuttle_material = r.string(sh, "shuttle", "material");
  p.shuttle_mass_slug = r.number(sh, "shuttle", "mass_slug");
  p.plate_length_x_ft = r.number(sh, "shuttle", "plate_length_x_ft");
  p.plate_width_y_ft = r.number(sh, "shuttle", "plate_width_y_ft");

  const toml::table& ma = r.table("mast");
  r.only(ma, "mast", {"material", "length_ft", "outer_diameter_ft", "wall_ft", "elements"});
  p.mast_material = r.string(ma, "mast", "material");
  p.mast_length_ft = r.number(ma, "mast", "length_ft");
  p.mast_section.outer_diameter_ft = r.number(ma, "mast", "outer_diameter_ft");
  p.mast_section.wall_ft = r.number(ma, "mast", "wall_ft");
  p.mast_elements = static_cast<int>(r.integer_in(ma, "mast", "elements", 1, kMaxTubeElements));
}
void read_antenna_and_joints(const Reader& r, ScoleParams& p) {
  const toml::table& an = r.table("antenna");
  r.only(an, "antenna",
         {"material", "tube_length_ft", "outer_diameter_ft", "wall_ft", "elements_per_tube",
          "mast_joint", "orientation_deg"});
  p.antenna_material = r.string(an, "antenna", "material");
  p.antenna_tube_length_ft = r.number(an, "antenna", "tube_length_ft");
  p.antenna_section.outer_diameter_ft = r.number(an, "antenna", "outer_diameter_ft");
  p.antenna_section.wall_ft = r.number(an, "antenna", "wall_ft");
  p.antenna_elements_per_tube =
      static_cast<int>(r.integer_in(an, "antenna", "elements_per_tube", 1, kMaxAntennaElements));
  p.mast_joint =
      r.one_of<MastJoint>("antenna.mast_joint", r.string(an, "antenna", "mast_joint"),
                          {{"rim", MastJoint::Rim}, {"hub", MastJoint::Hub}}, "\"rim\" or \"hub\"");
  p.orientation_deg = r.number(an, "antenna", "orientation_deg");

  const toml::table& jo = r.table("joints");
  r.only(jo, "joints", {"mast_tip_mass_slug", "hub_mass_slug"});
  p.joint_mass_mast_tip_slug = r.number(jo, "joints", "mast_tip_mass_slug");
  p.joint_mass_hub_slug = r.number(jo, "joints", "hub_mass_slug");
}

// [[extra_node]], [[extra_tube]], [[extra_mass]].
void read_extras(const Reader& r, ScoleParams& p) {
  r.each_table("extra_node", [&](const toml::table& t, const std::string& tn) {
    r.only(t, tn, {"name", "x_ft", "y_ft", "z_ft"});
    p.extra_nodes.push_back({r.safe_name(tn + ".name", r.string(t, tn, "name")),
                             Eigen::Vector3d(r.number_in(t, tn, "x_ft", -1e4, 1e4),
                                             r.number_in(t, tn, "y_ft", -1e4, 1e4),
                                             r.number_in(t, tn, "z_ft", -1e4, 1e4))});
  });
  r.each_table("extra_tube", [&](const toml::table& t, const std::string& tn) {
    r.only(t, tn, {"name", "from", "to", "material", "outer_diameter_ft", "wall_ft", "elements"});
    ScoleParams::ExtraTube e;
    e.name = r.string(t, tn, "name");
    e.from = r.string(t, tn, "from");
    e.to = r.string(t, tn, "to");
    e.material = r.string(t, tn, "material");
    e.section.outer_diameter_ft = r.number(t, tn, "outer_diameter_ft");
    e.section.wall_ft = r.number(t, tn, "wall_ft");
    e.elements = static_cast<int>(r.integer_in(t, tn, "elements", 1, kMaxTubeElements));
    p.extra_tubes.push_back(e);
  });
  r.each_table("extra_mass", [&](const toml::table& t, const std::string& tn) {
    r.only(t, tn, {"name", "node", "mass_slug"});
    p.extra_masses.push_back(
        {r.string(t, tn, "name"), r.string(t, tn, "node"), r.number(t, tn, "mass_slug")});
  });
}

// [calibration]: what was fitted, to what, with which residuals.
Calibration read_calibration(const Reader& r) {
  const toml::table& ca = r.table("calibration");
  r.only(ca, "calibration",
         {"method", "fitted", "residual_rel", "max_abs_rel_err", "roll_180deg_time_s",
          "roll_time_bound_s", "iterations", "date", "mesh_change_rel", "refined_max_abs_rel_err"});
  Calibration c;
  c.method = r.string(ca, "calibration", "method");
  if (ca.get("fitted")) c.fitted = r.strings(ca, "calibration", "fitted");
  c.residual_rel = r.numbers(ca, "calibration", "residual_rel");
  c.max_abs_rel_err = r.number(ca, "calibration", "max_abs_rel_err");
  c.roll_180deg_time_s = r.number(ca, "calibration", "roll_180deg_time_s");
  c.roll_time_bound_s = r.number(ca, "calibration", "roll_time_bound_s");
  c.iterations = static_cast<int>(r.integer_in(ca, "calibration", "iterations", 0, 1'000'000'000));
  if (ca.get("date")) c.date = r.string(ca, "calibration", "date");
  if (ca.get("mesh_change_rel")) c.mesh_change_rel = r.number(ca, "calibration", "mesh_change_rel");
  if (ca.get("refined_max_abs_rel_err"))
    c.refined_max_abs_rel_err = r.number(ca, "calibration", "refined_max_abs_rel_err");
  return c;
}

}  // namespace

ModelFile parse_model_text(const std::string& text, const std::string& source_name) {
  const toml::table root = parse_toml(text, source_name);
  Reader r(root, source_name);
  r.only_tables({"model", "materials", "shuttle", "mast", "antenna", "joints", "targets",
                 "calibration", "extra_node", "extra_tube", "extra_mass"});
  ModelFile mf;
  mf.path = source_name;
  ScoleParams& p = mf.params;
  const toml::table& model = r.table("model");
  r.only(model, "model", {"name", "description"});
  p.name = r.string(model, "model", "name");
  if (model.get("description")) p.description = r.string(model, "model", "description");
  read_materials(r, p);
  read_shuttle_and_mast(r, p);
  read_antenna_and_joints(r, p);
  if (r.has("targets")) {
    const toml::table& tg = r.table("targets");
    r.only(tg, "targets", {"elastic_hz"});
    p.target_elastic_hz = r.numbers(tg, "targets", "elastic_hz");
  } else {
    p.target_elastic_hz = table1_hz();
  }
  read_extras(r, p);
  if (r.has("calibration")) mf.calibration = read_calibration(r);
  try {
    validate(p);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(source_name + ": " + e.what());
  }
  return mf;
}

ModelFile load_model_file(const std::string& path) {
  ModelFile m = parse_model_text(read_input_file(path, "model file"), path);
  try {
    build_structure(m.params);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(path + ": " + e.what());
  }
  return m;
}

std::string model_to_toml(const ModelFile& m) {
  const ScoleParams& p = m.params;
  std::ostringstream o;
  o << std::setprecision(17);
  auto q = [](const std::string& s) {
    std::string out = "\"";
    for (char c : s) out += (c == '"' || c == '\\') ? std::string("\\") + c : std::string(1, c);
    return out + "\"";
  };
  auto arr = [&](const std::vector<double>& v) {
    std::ostringstream a;
    a << std::setprecision(17) << "[";
    for (size_t i = 0; i < v.size(); ++i) a << (i ? ", " : "") << v[i];
    a << "]";
    return a.str();
  };
  o << "# SCOLE finite-element model (Meirovitch & Quinn, Sec. VII, Fig. 2).\n"
    << "# Units: ft, slug, s, lbf; every key names its unit.\n"
    << "# Not given by the paper (its Ref. 2 has them), and therefore calibrated to Table 1:\n"
    << "# tube sections, plate planform, joint masses, where the mast meets the antenna and the\n"
    << "# hexagon's orientation. See [calibration] for what was fitted and the residuals.\n\n";
  o << "[model]\nname = " << q(p.name) << "\n";
  if (!p.description.empty()) o << "description = " << q(p.description) << "\n";
  for (const auto& [name, mat] : p.materials)
    o << "\n[materials." << name << "]\nE_lbf_per_ft2 = " << mat.E_lbf_per_ft2
      << "\nG_lbf_per_ft2 = " << mat.G_lbf_per_ft2
      << "\nrho_slug_per_ft3 = " << mat.rho_slug_per_ft3 << "\n";
  o << "\n[shuttle]\nmaterial = " << q(p.shuttle_material)
    << "\nmass_slug = " << p.shuttle_mass_slug << "\nplate_length_x_ft = " << p.plate_length_x_ft
    << "\nplate_width_y_ft = " << p.plate_width_y_ft << "\n";
  o << "\n[mast]\nmaterial = " << q(p.mast_material) << "\nlength_ft = " << p.mast_length_ft
    << "\nouter_diameter_ft = " << p.mast_section.outer_diameter_ft
    << "\nwall_ft = " << p.mast_section.wall_ft << "\nelements = " << p.mast_elements << "\n";
  o << "\n[antenna]\nmaterial = " << q(p.antenna_material)
    << "\ntube_length_ft = " << p.antenna_tube_length_ft
    << "\nouter_diameter_ft = " << p.antenna_section.outer_diameter_ft
    << "\nwall_ft = " << p.antenna_section.wall_ft
    << "\nelements_per_tube = " << p.antenna_elements_per_tube
    << "\nmast_joint = " << q(p.mast_joint == MastJoint::Rim ? "rim" : "hub")
    << "\norientation_deg = " << p.orientation_deg << "\n";
  o << "\n[joints]\nmast_tip_mass_slug = " << p.joint_mass_mast_tip_slug
    << "\nhub_mass_slug = " << p.joint_mass_hub_slug << "\n";
  o << "\n[targets]\nelastic_hz = " << arr(p.target_elastic_hz) << "\n";
  for (const auto& n : p.extra_nodes)
    o << "\n[[extra_node]]\nname = " << q(n.name) << "\nx_ft = " << n.p_ft.x()
      << "\ny_ft = " << n.p_ft.y() << "\nz_ft = " << n.p_ft.z() << "\n";
  for (const auto& t : p.extra_tubes)
    o << "\n[[extra_tube]]\nname = " << q(t.name) << "\nfrom = " << q(t.from)
      << "\nto = " << q(t.to) << "\nmaterial = " << q(t.material)
      << "\nouter_diameter_ft = " << t.section.outer_diameter_ft
      << "\nwall_ft = " << t.section.wall_ft << "\nelements = " << t.elements << "\n";
  for (const auto& m : p.extra_masses)
    o << "\n[[extra_mass]]\nname = " << q(m.name) << "\nnode = " << q(m.node)
      << "\nmass_slug = " << m.mass_slug << "\n";
  if (m.calibration) {
    const Calibration& c = *m.calibration;
    o << "\n[calibration]\nmethod = " << q(c.method) << "\nfitted = [";
    for (size_t i = 0; i < c.fitted.size(); ++i) o << (i ? ", " : "") << q(c.fitted[i]);
    o << "]\nresidual_rel = " << arr(c.residual_rel) << "\nmax_abs_rel_err = " << c.max_abs_rel_err
      << "\nroll_180deg_time_s = " << c.roll_180deg_time_s
      << "\nroll_time_bound_s = " << c.roll_time_bound_s << "\niterations = " << c.iterations
      << "\n";
    if (c.mesh_change_rel >= 0)
      o << "# the same parameters at twice the elements (mast and every antenna tube):\n"
        << "mesh_change_rel = " << c.mesh_change_rel
        << "\nrefined_max_abs_rel_err = " << c.refined_max_abs_rel_err << "\n";
    if (!c.date.empty()) o << "date = " << q(c.date) << "\n";
  }
  return o.str();
}

void save_model_file(const ModelFile& m, const std::string& path) {
  std::ofstream out(path);
  if (!out) throw std::runtime_error(path + ": cannot write model file");
  out << model_to_toml(m);
  if (!out) throw std::runtime_error(path + ": write failed");
}

std::string default_model_path() {
  if (const char* env = std::getenv("SCOLE_MODEL")) return env;
  return data_dir() + "/models/scole.toml";
}

}  // namespace scole
