// scole-toy: the toy kind as its own process (a one-line main, as every kind's).
#include "tests/run/toy/toy_node.hpp"

int main(int argc, char** argv) {
  return scole::lockstep::node_main<toy::ToyNode>("toy", argc, argv, scole::topic_writers());
}
