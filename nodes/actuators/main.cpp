// scole-actuators: the actuators node as its own process.
#include "nodes/actuators/actuators_node.hpp"
#include "nodes/topics.hpp"

int main(int argc, char** argv) {
  return scole::lockstep::node_main<scole::ActuatorsNode>("actuators", argc, argv,
                                                          scole::topic_writers());
}
