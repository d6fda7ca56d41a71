// The table of component kinds: every kind of node a run is made of, in data-flow order, with
// what the conductors need to know of it. A run's members, their processes (scole-<kind>),
// their vendors under --dds mixed, their CPUs under --pin-chain, the in-process nodes, the
// DDS Security survey of their topics and the attribution of a stall all come from here; no
// other file lists the kinds. Adding a kind of component is a node class, a one-line main
// (scole-<kind>, built beside scole) and one row (add_component_kind() for a kind that lives
// outside the project's own table, as tests/run/toy_kind_test.cpp does).
//
// Which member writes which topic (the wiring the node runtime vets inputs by) is
// nodes/topics.hpp: a kind that writes a topic another kind reads adds it there.
#pragma once

#include <cstddef>
#include <deque>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "common/lockstep/node.hpp"
#include "scenario/roster.hpp"
#include "scenario/setup.hpp"

namespace scole {

// What a node of a kind is built from in a process that runs several (run_inprocess, the
// survey of the topics, replay): its context, the setup they share and, for a controller, a
// law of one's own (null: the project's laws).
struct NodeBuild {
  lockstep::NodeContext& ctx;
  std::shared_ptr<const RunSetup> setup;
  LawFactory law = nullptr;
};
using NodeFactory = std::function<std::unique_ptr<lockstep::Node>(const NodeBuild&)>;

struct ComponentKind {
  std::string name;  // the members' component name; the process is scole-<name>
  NodeFactory make;
  // One member per controller instance (named as the instance), not one named as the kind.
  bool per_instance = false;
  // Needs no input but the grants: runs ahead of the chain up to the grant (the maneuver).
  // Off the chain's CPU under --pin-chain; in a stall it is late only if it has not written
  // the step in flight.
  bool ahead_of_chain = false;
  // Closes the loop: its step k writes the state at k + 1 (the plant). Stepped last in
  // process; a failure of it at the recorded step K is stated at K + 1.
  bool closes_loop = false;
  // Under --dds mixed, on Fast DDS (the others and the orchestrator on Cyclone DDS).
  bool mixed_on_fastdds = false;
};

// The kinds, in data-flow order: plant, sensors, controller, maneuver, actuators, then any
// added (a deque: a kind added later leaves every reference to the others valid).
const std::deque<ComponentKind>& component_kinds();
// A kind's place in that order (0: the first).
std::size_t place_of(const ComponentKind& kind);
// Throws std::invalid_argument naming an unknown kind.
const ComponentKind& component_kind(const std::string& name);
// The kind whose members are the scenario's controller instances (per_instance).
const ComponentKind& instance_kind();
// Adds a kind after the others. Throws std::invalid_argument on a name already taken, one that
// is not a plain name (letters, digits, '_', '-'), a row without a factory, or a second
// per_instance kind (the instances are the scenario's controllers).
void add_component_kind(ComponentKind kind);
// The names of the kinds (in order).
std::vector<std::string> component_names();

}  // namespace scole
