// The mesh-independent mass of a node of a frame structure: what the laws of Eq. (64) and the
// projected actuation give an actuator or a sensor at the node.
#pragma once

#include "plant/structure.hpp"

namespace scole {

// The mass a node carries in direction dir (0-2 translations, slug; 3-5 rotations, slug ft^2),
// the same however finely the members are meshed: the point masses and rigid bodies at the
// node, plus, of each member (the tube an element belongs to: the mast, a spoke, a rim tube,
// an extra tube) that ends at the node, half its mass; at a node inside a member (a mesh
// node), half the mass of each adjacent element of it. The tubes' lumped mass carries no rotary
// inertia: a rotation's entry is the rigid bodies' inertia about the node. The mass of Eq. (64)
// that the UDC and projected laws give each actuator and sensor. Throws std::invalid_argument
// on a node or dir out of range.
double lumped_node_mass(const Structure& s, int node, int dir);

}  // namespace scole
