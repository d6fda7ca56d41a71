// scole-plant: the plant node as its own process.
#include "nodes/plant/plant_node.hpp"
#include "nodes/topics.hpp"

int main(int argc, char** argv) {
  return scole::lockstep::node_main<scole::PlantNode>("plant", argc, argv, scole::topic_writers());
}
