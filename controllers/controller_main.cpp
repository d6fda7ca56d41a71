// scole-controller: one controller instance as its own process (controller_node.hpp).
#include "controller_node.hpp"

int main(int argc, char** argv) { return scole::lockstep::node_main<scole::ControllerNode>("controller", argc, argv); }
