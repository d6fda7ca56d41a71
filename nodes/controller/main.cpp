// scole-controller: the controller node as its own process.
#include "nodes/controller/controller_node.hpp"
#include "nodes/topics.hpp"

int main(int argc, char** argv) {
  return scole::lockstep::node_main<scole::ControllerNode>("controller", argc, argv,
                                                           scole::topic_writers());
}
