// The finite-element description of a frame structure: nodes, tube elements, point masses and
// rigid bodies. Units: ft, slug, s, lbf. Every node has 6 DOF in the body frame x0y0z0:
// [u_x, u_y, u_z, theta_x, theta_y, theta_z] (ft, rad).
#pragma once

#include <Eigen/Dense>
#include <map>
#include <string>
#include <vector>

namespace scole {

struct Material {
  std::string name;
  double E_lbf_per_ft2 = 0;     // Young's modulus
  double G_lbf_per_ft2 = 0;     // shear modulus
  double rho_slug_per_ft3 = 0;  // density
};

// A thin-walled circular tube section.
struct TubeSection {
  double outer_diameter_ft = 0;
  double wall_ft = 0;
  double area_ft2() const;
  double I_ft4() const;  // second moment of area about a diameter
  double J_ft4() const;  // polar moment (torsion constant of a circular tube) = 2 I
};

struct Node {
  std::string name;
  Eigen::Vector3d p_ft = Eigen::Vector3d::Zero();  // position in x0y0z0
};

// A straight tube between two nodes (one Euler-Bernoulli frame element).
struct Element {
  std::string name;
  int n1 = -1, n2 = -1;
  TubeSection section;
  std::string material;
};

// A mass without rotary inertia lumped at a node (a joint).
struct PointMass {
  std::string name;
  int node = -1;
  double mass_slug = 0;
};

// A rigid body attached to one node: mass, centre of mass offset and inertia about its own CM.
struct RigidBody {
  std::string name;
  int node = -1;
  double mass_slug = 0;
  Eigen::Vector3d cm_offset_ft = Eigen::Vector3d::Zero();
  Eigen::Matrix3d inertia_cm_slugft2 = Eigen::Matrix3d::Zero();
};

struct Structure {
  std::vector<Node> nodes;
  std::vector<Element> elements;
  std::vector<PointMass> point_masses;
  std::vector<RigidBody> rigid_bodies;
  std::map<std::string, Material> materials;
  std::map<std::string, int> aliases;  // other names of nodes (e.g. mast_tip, antenna_tip)

  int dof() const { return 6 * static_cast<int>(nodes.size()); }
  // Index of the node called `name`; throws std::invalid_argument naming it when absent.
  int node_index(const std::string& name) const;
  // Throws std::invalid_argument naming the offending element, node or material when the
  // structure is not a single connected, well-formed body.
  void validate() const;
};

enum class Dir { X = 0, Y = 1, Z = 2, RX = 3, RY = 4, RZ = 5 };
// "x", "y", "z", "rx", "ry", "rz"; throws naming the text when unknown.
Dir parse_dir(const std::string& text);
const char* dir_name(int dir);

}  // namespace scole
