// Internal: conversion between the facade's sample structs and the Fast DDS C++ types that
// fastddsgen generates (copies both ways).
#pragma once

#include "dds/transport.hpp"
#include "scole_idl/fastdds/scole.h"
#include "scole_idl/fastdds/scolePubSubTypes.h"

namespace scole::dds::fastdds {

template <class T>
struct Traits;

template <>
struct Traits<StepGrantSample> {
  using Wire = scole::StepGrant;
  using PubSub = scole::StepGrantPubSubType;
  static void to_wire(const StepGrantSample& s, Wire& w) {
    w.run_id(s.run_id);
    w.step_max(s.step_max);
    w.dt_ns(s.dt_ns);
    w.finish(s.finish);
    w.swap_step(std::vector<int64_t>(s.swap_step.begin(), s.swap_step.end()));
    w.swap_from(s.swap_from);
    w.swap_to(s.swap_to);
  }
  static StepGrantSample from_wire(const Wire& w) {
    return {w.run_id(),
            w.step_max(),
            w.dt_ns(),
            w.finish(),
            std::vector<std::int64_t>(w.swap_step().begin(), w.swap_step().end()),
            w.swap_from(),
            w.swap_to()};
  }
};

template <>
struct Traits<StatusSample> {
  using Wire = scole::Status;
  using PubSub = scole::StatusPubSubType;
  static void to_wire(const StatusSample& s, Wire& w) {
    w.run_id(s.run_id);
    w.component(s.component);
    w.step(s.step);
    w.state(s.state);
    w.text(s.text);
    w.pid(s.pid);
    w.ready(s.ready);
    w.rejected(s.rejected);
  }
  static StatusSample from_wire(const Wire& w) {
    return {w.run_id(), w.component(), w.step(), w.state(), w.text(),
            w.pid(),    w.ready(),     w.rejected()};
  }
};

template <>
struct Traits<PlantStateSample> {
  using Wire = scole::PlantState;
  using PubSub = scole::PlantStatePubSubType;
  static void to_wire(const PlantStateSample& s, Wire& w) {
    w.run_id(s.run_id);
    w.step(s.step);
    w.t_s(s.t_s);
    w.x(s.x);
    w.x_dot(s.x_dot);
    w.x_ddot(s.x_ddot);
    w.u(s.u);
    w.u_dot(s.u_dot);
    w.energy_total(s.energy_total);
    w.energy_elastic(s.energy_elastic);
    w.energy_mode(s.energy_mode);
  }
  static PlantStateSample from_wire(const Wire& w) {
    PlantStateSample s;
    s.run_id = w.run_id();
    s.step = w.step();
    s.t_s = w.t_s();
    s.x = w.x();
    s.x_dot = w.x_dot();
    s.x_ddot = w.x_ddot();
    s.u = w.u();
    s.u_dot = w.u_dot();
    s.energy_total = w.energy_total();
    s.energy_elastic = w.energy_elastic();
    s.energy_mode = w.energy_mode();
    return s;
  }
};

template <>
struct Traits<MeasurementSample> {
  using Wire = scole::Measurement;
  using PubSub = scole::MeasurementPubSubType;
  static void to_wire(const MeasurementSample& s, Wire& w) {
    w.run_id(s.run_id);
    w.step(s.step);
    w.values(s.values);
  }
  static MeasurementSample from_wire(const Wire& w) { return {w.run_id(), w.step(), w.values()}; }
};

template <>
struct Traits<CommandSample> {
  using Wire = scole::Command;
  using PubSub = scole::CommandPubSubType;
  static void to_wire(const CommandSample& s, Wire& w) {
    w.run_id(s.run_id);
    w.controller(s.controller);
    w.step(s.step);
    w.values(s.values);
  }
  static CommandSample from_wire(const Wire& w) {
    return {w.run_id(), w.controller(), w.step(), w.values()};
  }
};

template <>
struct Traits<ManeuverCommandSample> {
  using Wire = scole::ManeuverCommand;
  using PubSub = scole::ManeuverCommandPubSubType;
  static void to_wire(const ManeuverCommandSample& s, Wire& w) {
    w.run_id(s.run_id);
    w.step(s.step);
    w.values(s.values);
  }
  static ManeuverCommandSample from_wire(const Wire& w) {
    return {w.run_id(), w.step(), w.values()};
  }
};

template <>
struct Traits<ActuatorForceSample> {
  using Wire = scole::ActuatorForce;
  using PubSub = scole::ActuatorForcePubSubType;
  static void to_wire(const ActuatorForceSample& s, Wire& w) {
    w.run_id(s.run_id);
    w.step(s.step);
    w.dt_s(s.dt_s);
    w.F_start(s.F_start);
    w.Fc(s.Fc);
    w.a(s.a);
    w.b(s.b);
    w.command_total(s.command_total);
    w.feedback(s.feedback);
    w.force_end(s.force_end);
  }
  static ActuatorForceSample from_wire(const Wire& w) {
    ActuatorForceSample s;
    s.run_id = w.run_id();
    s.step = w.step();
    s.dt_s = w.dt_s();
    s.F_start = w.F_start();
    s.Fc = w.Fc();
    s.a = w.a();
    s.b = w.b();
    s.command_total = w.command_total();
    s.feedback = w.feedback();
    s.force_end = w.force_end();
    return s;
  }
};

template <>
struct Traits<DesignModelSampleData> {
  using Wire = scole::DesignModelSample;
  using PubSub = scole::DesignModelSamplePubSubType;
  static void to_wire(const DesignModelSampleData& s, Wire& w) {
    w.run_id(s.run_id);
    w.sensor_names(s.sensor_names);
    w.sensor_dof(s.sensor_dof);
    w.sensor_kind(s.sensor_kind);
    w.actuator_names(s.actuator_names);
    w.actuator_dof(s.actuator_dof);
    w.n_modes(s.n_modes);
    w.omega_rad_s(s.omega_rad_s);
    w.X_sensor(s.X_sensor);
    w.MX_sensor(s.MX_sensor);
    w.X_actuator(s.X_actuator);
    w.MX_actuator(s.MX_actuator);
    w.M_block(s.M_block);
    w.m_sensor_diag(s.m_sensor_diag);
    w.m_actuator_diag(s.m_actuator_diag);
    w.act_a_per_s(s.act_a_per_s);
    w.act_b(s.act_b);
    w.dt_s(s.dt_s);
  }
  static DesignModelSampleData from_wire(const Wire& w) {
    DesignModelSampleData s;
    s.run_id = w.run_id();
    s.sensor_names = w.sensor_names();
    s.sensor_dof = w.sensor_dof();
    s.sensor_kind = w.sensor_kind();
    s.actuator_names = w.actuator_names();
    s.actuator_dof = w.actuator_dof();
    s.n_modes = w.n_modes();
    s.omega_rad_s = w.omega_rad_s();
    s.X_sensor = w.X_sensor();
    s.MX_sensor = w.MX_sensor();
    s.X_actuator = w.X_actuator();
    s.MX_actuator = w.MX_actuator();
    s.M_block = w.M_block();
    s.m_sensor_diag = w.m_sensor_diag();
    s.m_actuator_diag = w.m_actuator_diag();
    s.act_a_per_s = w.act_a_per_s();
    s.act_b = w.act_b();
    s.dt_s = w.dt_s();
    return s;
  }
};

template <>
struct Traits<SwapRequestSample> {
  using Wire = scole::SwapRequest;
  using PubSub = scole::SwapRequestPubSubType;
  static void to_wire(const SwapRequestSample& s, Wire& w) {
    w.run_id(s.run_id);
    w.request_id(s.request_id);
    w.to(s.to);
    w.at_step(s.at_step);
  }
  static SwapRequestSample from_wire(const Wire& w) {
    return {w.run_id(), w.request_id(), w.to(), w.at_step()};
  }
};

template <>
struct Traits<SwapReplySample> {
  using Wire = scole::SwapReply;
  using PubSub = scole::SwapReplyPubSubType;
  static void to_wire(const SwapReplySample& s, Wire& w) {
    w.run_id(s.run_id);
    w.request_id(s.request_id);
    w.state(s.state);
    w.step(s.step);
    w.from(s.from);
    w.to(s.to);
    w.reason(s.reason);
  }
  static SwapReplySample from_wire(const Wire& w) {
    return {w.run_id(), w.request_id(), w.state(), w.step(), w.from(), w.to(), w.reason()};
  }
};

}  // namespace scole::dds::fastdds
