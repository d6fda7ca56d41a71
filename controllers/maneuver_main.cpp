// scole-maneuver: the maneuver node as its own process (maneuver_node.hpp).
#include "maneuver_node.hpp"

int main(int argc, char** argv) { return scole::lockstep::node_main<scole::ManeuverNode>("maneuver", argc, argv); }
