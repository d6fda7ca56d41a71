// scole-maneuver: the maneuver command of a distributed run as its own process, started by the
// orchestrator (`scole run`) with --scenario --run-id --domain --dds; see orchestrator/processes.hpp.
#include "processes.hpp"

int main(int argc, char** argv) { return scole::distributed::component_main("maneuver", argc, argv); }
