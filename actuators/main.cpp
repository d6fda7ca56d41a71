// scole-actuators: the actuators node as its own process (actuators_node.hpp).
#include "actuators_node.hpp"

int main(int argc, char** argv) { return scole::lockstep::node_main<scole::ActuatorsNode>("actuators", argc, argv); }
