// scole-sensors: the sensors node as its own process.
#include "nodes/sensors/sensors_node.hpp"
#include "nodes/topics.hpp"

int main(int argc, char** argv) {
  return scole::lockstep::node_main<scole::SensorsNode>("sensors", argc, argv,
                                                        scole::topic_writers());
}
