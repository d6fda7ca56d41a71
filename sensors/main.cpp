// scole-sensors: the sensors node as its own process (sensors_node.hpp).
#include "sensors_node.hpp"

int main(int argc, char** argv) { return scole::lockstep::node_main<scole::SensorsNode>("sensors", argc, argv); }
