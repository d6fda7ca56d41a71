#include "plant/lumped_mass.hpp"

#include <map>
#include <stdexcept>
#include <string>

namespace scole {

double lumped_node_mass(const Structure& s, int node, int dir) {
  if (node < 0 || node >= static_cast<int>(s.nodes.size()) || dir < 0 || dir > 5)
    throw std::invalid_argument("lumped_node_mass: node " + std::to_string(node) + ", dir " +
                                std::to_string(dir) + " out of range");
  double m = 0;
  for (const auto& rb : s.rigid_bodies) {
    if (rb.node != node) continue;
    if (dir < 3) {
      m += rb.mass_slug;
    } else {
      const Eigen::Vector3d& c = rb.cm_offset_ft;
      const int a = dir - 3;
      m += rb.inertia_cm_slugft2(a, a) + rb.mass_slug * (c.squaredNorm() - c(a) * c(a));
    }
  }
  if (dir >= 3) return m;
  for (const auto& pm : s.point_masses)
    if (pm.node == node) m += pm.mass_slug;
  // Members by name: an element called "base#k" belongs to member "base".
  std::map<std::string, std::pair<double, int>> member;  // mass, elements at the node
  std::map<std::string, double> at_node;                 // mass of its elements at the node
  for (const auto& e : s.elements) {
    const std::string base = e.name.substr(0, e.name.find('#'));
    const double L = (s.nodes[e.n2].p_ft - s.nodes[e.n1].p_ft).norm();
    const double me = s.materials.at(e.material).rho_slug_per_ft3 * e.section.area_ft2() * L;
    member[base].first += me;
    if (e.n1 == node || e.n2 == node) {
      ++member[base].second;
      at_node[base] += me;
    }
  }
  for (const auto& [base, mc] : member) {
    if (mc.second == 1)
      m += 0.5 * mc.first;  // the member ends here
    else if (mc.second > 1)
      m += 0.5 * at_node.at(base);  // a mesh node inside it
  }
  return m;
}

}  // namespace scole
