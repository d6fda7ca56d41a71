// Internal: conversion between the facade's sample structs and the Cyclone DDS C types that
// idlc generates. Writing lends the sample's storage to the wire struct (dds_write serializes
// before returning); reading copies the wire struct into owned storage.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "dds/transport.hpp"
#include "scole_idl/cyclone/scole.h"

namespace scole::dds::cyclone {

inline char* lend(const std::string& s) { return const_cast<char*>(s.c_str()); }

inline void lend(dds_sequence_double& q, const std::vector<double>& v) {
  q._maximum = q._length = static_cast<uint32_t>(v.size());
  q._buffer = const_cast<double*>(v.data());
  q._release = false;
}
inline void lend(dds_sequence_long& q, const std::vector<std::int32_t>& v) {
  q._maximum = q._length = static_cast<uint32_t>(v.size());
  q._buffer = const_cast<std::int32_t*>(v.data());
  q._release = false;
}
inline void lend(dds_sequence_long_long& q, const std::vector<std::int64_t>& v) {
  q._maximum = q._length = static_cast<uint32_t>(v.size());
  q._buffer = const_cast<int64_t*>(reinterpret_cast<const int64_t*>(v.data()));
  q._release = false;
}
// `ptrs` holds the char* array for the lifetime of the write.
inline void lend(dds_sequence_string& q, const std::vector<std::string>& v,
                 std::vector<char*>& ptrs) {
  ptrs.clear();
  for (const auto& s : v) ptrs.push_back(lend(s));
  q._maximum = q._length = static_cast<uint32_t>(v.size());
  q._buffer = ptrs.data();
  q._release = false;
}

inline std::string copy(const char* s) { return s != nullptr ? s : ""; }
inline std::vector<double> copy(const dds_sequence_double& q) {
  return q._length == 0 ? std::vector<double>{}
                        : std::vector<double>(q._buffer, q._buffer + q._length);
}
inline std::vector<std::int32_t> copy(const dds_sequence_long& q) {
  return q._length == 0 ? std::vector<std::int32_t>{}
                        : std::vector<std::int32_t>(q._buffer, q._buffer + q._length);
}
inline std::vector<std::int64_t> copy(const dds_sequence_long_long& q) {
  return q._length == 0 ? std::vector<std::int64_t>{}
                        : std::vector<std::int64_t>(q._buffer, q._buffer + q._length);
}
inline std::vector<std::string> copy(const dds_sequence_string& q) {
  std::vector<std::string> v;
  for (uint32_t i = 0; i < q._length; ++i) v.push_back(copy(q._buffer[i]));
  return v;
}

// Lent pointer arrays of string sequences, alive while the wire struct is written.
struct Lending {
  std::vector<char*> a, b;
};

template <class T>
struct Traits;

template <>
struct Traits<StepGrantSample> {
  using Wire = scole_StepGrant;
  static const dds_topic_descriptor_t& desc() { return scole_StepGrant_desc; }
  static void to_wire(const StepGrantSample& s, Wire& w, Lending& l) {
    w.run_id = lend(s.run_id);
    w.step_max = s.step_max;
    w.dt_ns = s.dt_ns;
    w.finish = s.finish;
    lend(w.swap_step, s.swap_step);
    lend(w.swap_from, s.swap_from, l.a);
    lend(w.swap_to, s.swap_to, l.b);
  }
  static StepGrantSample from_wire(const Wire& w) {
    return {copy(w.run_id), w.step_max, w.dt_ns, w.finish, copy(w.swap_step),
            copy(w.swap_from), copy(w.swap_to)};
  }
};

template <>
struct Traits<StatusSample> {
  using Wire = scole_Status;
  static const dds_topic_descriptor_t& desc() { return scole_Status_desc; }
  static void to_wire(const StatusSample& s, Wire& w, Lending&) {
    w.run_id = lend(s.run_id);
    w.component = lend(s.component);
    w.step = s.step;
    w.state = s.state;
    w.text = lend(s.text);
    w.pid = s.pid;
    w.ready = s.ready;
    w.rejected = s.rejected;
  }
  static StatusSample from_wire(const Wire& w) {
    return {copy(w.run_id), copy(w.component), w.step, w.state, copy(w.text),
            w.pid,          w.ready,           w.rejected};
  }
};

template <>
struct Traits<PlantStateSample> {
  using Wire = scole_PlantState;
  static const dds_topic_descriptor_t& desc() { return scole_PlantState_desc; }
  static void to_wire(const PlantStateSample& s, Wire& w, Lending&) {
    w.run_id = lend(s.run_id);
    w.step = s.step;
    w.t_s = s.t_s;
    lend(w.x, s.x);
    lend(w.x_dot, s.x_dot);
    lend(w.x_ddot, s.x_ddot);
    lend(w.u, s.u);
    lend(w.u_dot, s.u_dot);
    w.energy_total = s.energy_total;
    w.energy_elastic = s.energy_elastic;
    lend(w.energy_mode, s.energy_mode);
  }
  static PlantStateSample from_wire(const Wire& w) {
    PlantStateSample s;
    s.run_id = copy(w.run_id);
    s.step = w.step;
    s.t_s = w.t_s;
    s.x = copy(w.x);
    s.x_dot = copy(w.x_dot);
    s.x_ddot = copy(w.x_ddot);
    s.u = copy(w.u);
    s.u_dot = copy(w.u_dot);
    s.energy_total = w.energy_total;
    s.energy_elastic = w.energy_elastic;
    s.energy_mode = copy(w.energy_mode);
    return s;
  }
};

template <>
struct Traits<MeasurementSample> {
  using Wire = scole_Measurement;
  static const dds_topic_descriptor_t& desc() { return scole_Measurement_desc; }
  static void to_wire(const MeasurementSample& s, Wire& w, Lending&) {
    w.run_id = lend(s.run_id);
    w.step = s.step;
    lend(w.values, s.values);
  }
  static MeasurementSample from_wire(const Wire& w) {
    return {copy(w.run_id), w.step, copy(w.values)};
  }
};

template <>
struct Traits<CommandSample> {
  using Wire = scole_Command;
  static const dds_topic_descriptor_t& desc() { return scole_Command_desc; }
  static void to_wire(const CommandSample& s, Wire& w, Lending&) {
    w.run_id = lend(s.run_id);
    w.controller = lend(s.controller);
    w.step = s.step;
    lend(w.values, s.values);
  }
  static CommandSample from_wire(const Wire& w) {
    return {copy(w.run_id), copy(w.controller), w.step, copy(w.values)};
  }
};

template <>
struct Traits<ManeuverCommandSample> {
  using Wire = scole_ManeuverCommand;
  static const dds_topic_descriptor_t& desc() { return scole_ManeuverCommand_desc; }
  static void to_wire(const ManeuverCommandSample& s, Wire& w, Lending&) {
    w.run_id = lend(s.run_id);
    w.step = s.step;
    lend(w.values, s.values);
  }
  static ManeuverCommandSample from_wire(const Wire& w) {
    return {copy(w.run_id), w.step, copy(w.values)};
  }
};

template <>
struct Traits<ActuatorForceSample> {
  using Wire = scole_ActuatorForce;
  static const dds_topic_descriptor_t& desc() { return scole_ActuatorForce_desc; }
  static void to_wire(const ActuatorForceSample& s, Wire& w, Lending&) {
    w.run_id = lend(s.run_id);
    w.step = s.step;
    w.dt_s = s.dt_s;
    lend(w.F_start, s.F_start);
    lend(w.Fc, s.Fc);
    lend(w.a, s.a);
    lend(w.b, s.b);
    lend(w.command_total, s.command_total);
    lend(w.feedback, s.feedback);
    lend(w.force_end, s.force_end);
  }
  static ActuatorForceSample from_wire(const Wire& w) {
    ActuatorForceSample s;
    s.run_id = copy(w.run_id);
    s.step = w.step;
    s.dt_s = w.dt_s;
    s.F_start = copy(w.F_start);
    s.Fc = copy(w.Fc);
    s.a = copy(w.a);
    s.b = copy(w.b);
    s.command_total = copy(w.command_total);
    s.feedback = copy(w.feedback);
    s.force_end = copy(w.force_end);
    return s;
  }
};

template <>
struct Traits<DesignModelSampleData> {
  using Wire = scole_DesignModelSample;
  static const dds_topic_descriptor_t& desc() { return scole_DesignModelSample_desc; }
  static void to_wire(const DesignModelSampleData& s, Wire& w, Lending& l) {
    w.run_id = lend(s.run_id);
    lend(w.sensor_names, s.sensor_names, l.a);
    lend(w.sensor_dof, s.sensor_dof);
    lend(w.sensor_kind, s.sensor_kind);
    lend(w.actuator_names, s.actuator_names, l.b);
    lend(w.actuator_dof, s.actuator_dof);
    w.n_modes = s.n_modes;
    lend(w.omega_rad_s, s.omega_rad_s);
    lend(w.X_sensor, s.X_sensor);
    lend(w.MX_sensor, s.MX_sensor);
    lend(w.X_actuator, s.X_actuator);
    lend(w.MX_actuator, s.MX_actuator);
    lend(w.M_block, s.M_block);
    lend(w.m_sensor_diag, s.m_sensor_diag);
    lend(w.m_actuator_diag, s.m_actuator_diag);
    w.act_a_per_s = s.act_a_per_s;
    w.act_b = s.act_b;
    w.dt_s = s.dt_s;
  }
  static DesignModelSampleData from_wire(const Wire& w) {
    DesignModelSampleData s;
    s.run_id = copy(w.run_id);
    s.sensor_names = copy(w.sensor_names);
    s.sensor_dof = copy(w.sensor_dof);
    s.sensor_kind = copy(w.sensor_kind);
    s.actuator_names = copy(w.actuator_names);
    s.actuator_dof = copy(w.actuator_dof);
    s.n_modes = w.n_modes;
    s.omega_rad_s = copy(w.omega_rad_s);
    s.X_sensor = copy(w.X_sensor);
    s.MX_sensor = copy(w.MX_sensor);
    s.X_actuator = copy(w.X_actuator);
    s.MX_actuator = copy(w.MX_actuator);
    s.M_block = copy(w.M_block);
    s.m_sensor_diag = copy(w.m_sensor_diag);
    s.m_actuator_diag = copy(w.m_actuator_diag);
    s.act_a_per_s = w.act_a_per_s;
    s.act_b = w.act_b;
    s.dt_s = w.dt_s;
    return s;
  }
};

template <>
struct Traits<SwapRequestSample> {
  using Wire = scole_SwapRequest;
  static const dds_topic_descriptor_t& desc() { return scole_SwapRequest_desc; }
  static void to_wire(const SwapRequestSample& s, Wire& w, Lending&) {
    w.run_id = lend(s.run_id);
    w.request_id = lend(s.request_id);
    w.to = lend(s.to);
    w.at_step = s.at_step;
  }
  static SwapRequestSample from_wire(const Wire& w) {
    return {copy(w.run_id), copy(w.request_id), copy(w.to), w.at_step};
  }
};

template <>
struct Traits<SwapReplySample> {
  using Wire = scole_SwapReply;
  static const dds_topic_descriptor_t& desc() { return scole_SwapReply_desc; }
  static void to_wire(const SwapReplySample& s, Wire& w, Lending&) {
    w.run_id = lend(s.run_id);
    w.request_id = lend(s.request_id);
    w.state = s.state;
    w.step = s.step;
    w.from = lend(s.from);
    w.to = lend(s.to);
    w.reason = lend(s.reason);
  }
  static SwapReplySample from_wire(const Wire& w) {
    return {copy(w.run_id), copy(w.request_id), w.state, w.step, copy(w.from), copy(w.to),
            copy(w.reason)};
  }
};

}  // namespace scole::dds::cyclone
