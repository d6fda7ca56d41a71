// scole-plant: the plant node as its own process (plant_node.hpp).
#include "plant_node.hpp"

int main(int argc, char** argv) { return scole::lockstep::node_main<scole::PlantNode>("plant", argc, argv); }
