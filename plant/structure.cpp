#include "plant/structure.hpp"

#include <cmath>
#include <numeric>
#include <stdexcept>

namespace scole {

namespace {
constexpr double kPi = 3.14159265358979323846;
}

double TubeSection::area_ft2() const {
  const double di = outer_diameter_ft - 2 * wall_ft;
  return kPi / 4 * (outer_diameter_ft * outer_diameter_ft - di * di);
}
double TubeSection::I_ft4() const {
  const double di = outer_diameter_ft - 2 * wall_ft;
  return kPi / 64 * (std::pow(outer_diameter_ft, 4) - std::pow(di, 4));
}
double TubeSection::J_ft4() const { return 2 * I_ft4(); }

int Structure::node_index(const std::string& name) const {
  for (size_t i = 0; i < nodes.size(); ++i)
    if (nodes[i].name == name) return static_cast<int>(i);
  auto a = aliases.find(name);
  if (a != aliases.end()) return a->second;
  throw std::invalid_argument("unknown node '" + name + "'");
}

void Structure::validate() const {
  const int n = static_cast<int>(nodes.size());
  if (n == 0) throw std::invalid_argument("structure has no nodes");
  for (const auto& nd : nodes)
    if (!nd.p_ft.allFinite())
      throw std::invalid_argument("node '" + nd.name + "': position is not finite");
  auto check_node = [&](int idx, const std::string& what) {
    if (idx < 0 || idx >= n) throw std::invalid_argument(what + ": node index out of range");
  };
  for (const auto& m : materials) {
    const Material& mat = m.second;
    for (double v : {mat.E_lbf_per_ft2, mat.G_lbf_per_ft2, mat.rho_slug_per_ft3})
      if (!(v > 0) || !std::isfinite(v))
        throw std::invalid_argument("material '" + mat.name +
                                    "': E, G and rho must be positive and finite");
  }
  for (const auto& e : elements) {
    const std::string what = "element '" + e.name + "'";
    check_node(e.n1, what);
    check_node(e.n2, what);
    if (e.n1 == e.n2) throw std::invalid_argument(what + ": both ends on one node");
    if (!((nodes[e.n2].p_ft - nodes[e.n1].p_ft).norm() > 1e-9))
      throw std::invalid_argument(what + ": zero length");
    if (!materials.count(e.material))
      throw std::invalid_argument(what + ": unknown material '" + e.material + "'");
    const TubeSection& s = e.section;
    if (!(s.outer_diameter_ft > 0) || !std::isfinite(s.outer_diameter_ft))
      throw std::invalid_argument(what + ": outer diameter must be positive, got " +
                                  std::to_string(s.outer_diameter_ft));
    if (!(s.wall_ft > 0) || !(s.wall_ft <= s.outer_diameter_ft / 2))
      throw std::invalid_argument(what + ": wall must be in (0, D/2], got " +
                                  std::to_string(s.wall_ft));
  }
  for (const auto& pm : point_masses) {
    check_node(pm.node, "point mass '" + pm.name + "'");
    if (!(pm.mass_slug >= 0) || !std::isfinite(pm.mass_slug))
      throw std::invalid_argument("point mass '" + pm.name + "': mass must be >= 0");
  }
  for (const auto& rb : rigid_bodies) {
    check_node(rb.node, "rigid body '" + rb.name + "'");
    if (!(rb.mass_slug > 0) || !std::isfinite(rb.mass_slug))
      throw std::invalid_argument("rigid body '" + rb.name + "': mass must be positive");
    if (!rb.inertia_cm_slugft2.allFinite() || !rb.cm_offset_ft.allFinite())
      throw std::invalid_argument("rigid body '" + rb.name + "': inertia or offset not finite");
  }
  // Connectivity: union-find over elements; a node touched by no element is a separate body
  // (unless it is the only node).
  std::vector<int> parent(n);
  std::iota(parent.begin(), parent.end(), 0);
  auto find = [&](int i) {
    while (parent[i] != i) i = parent[i] = parent[parent[i]];
    return i;
  };
  for (const auto& e : elements) parent[find(e.n1)] = find(e.n2);
  const int root = find(0);
  for (int i = 0; i < n; ++i)
    if (find(i) != root)
      throw std::invalid_argument("structure falls apart: node '" + nodes[i].name +
                                  "' is not connected to node '" + nodes[0].name + "'");
}

Dir parse_dir(const std::string& text) {
  static const char* names[] = {"x", "y", "z", "rx", "ry", "rz"};
  for (int i = 0; i < 6; ++i)
    if (text == names[i]) return static_cast<Dir>(i);
  throw std::invalid_argument("unknown direction '" + text + "' (expected x, y, z, rx, ry, rz)");
}

const char* dir_name(int dir) {
  static const char* names[] = {"x", "y", "z", "rx", "ry", "rz"};
  return (dir >= 0 && dir < 6) ? names[dir] : "?";
}

}  // namespace scole
