// scole-maneuver: the maneuver node as its own process.
#include "nodes/maneuver/maneuver_node.hpp"
#include "nodes/topics.hpp"

int main(int argc, char** argv) {
  return scole::lockstep::node_main<scole::ManeuverNode>("maneuver", argc, argv,
                                                         scole::topic_writers());
}
