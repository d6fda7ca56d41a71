// scole._scole: the C++ side of the Python package (python/scole/__init__.py is the API).
//
//   modes_json(model, count)            `scole modes --json` (analysis/model_modes), as its text
//   set_key / get_key                   scenario_edit: a dotted key of a scenario's text
//   check_scenario(text, path)          parse_scenario: the parsed scenario's name, steps, ...
//   run_inprocess(text, path, ...)      the in-process run: summary.json's text and the record
//                                       kept in memory (quantities, rows x width, row major)
//   run_controller(factory, argv)       a controller process whose law is a Python object:
//                                       the shipped ControllerNode (roster, shadow, retire,
//                                       resend) on the node runtime, the law's command(k, y)
//                                       calling the object's compute(k, y)
//   instance_inputs / law_commands      an instance's design model and settings, and its C++
//                                       law's commands for given measurements (comparisons)
//
// The GIL is released while C++ runs and taken back only to call into Python.
#include <pybind11/eigen.h>
#include <pybind11/functional.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cstring>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "analysis/model_modes.hpp"
#include "common/paths/paths.hpp"
#include "nodes/controller/controller_node.hpp"
#include "record/record.hpp"
#include "run/inprocess.hpp"
#include "scenario/roster.hpp"
#include "scenario/scenario_edit.hpp"
#include "scenario/setup.hpp"

namespace py = pybind11;

namespace {

using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

std::string modes_json(const std::string& model, int count) {
  py::gil_scoped_release nogil;
  const std::string path = model.empty() ? scole::default_model_path() : model;
  return scole::to_json(scole::model_modes(path, count)).dump(2) + "\n";
}

py::dict scenario_facts(const std::string& text, const std::string& path) {
  const scole::Scenario sc = scole::parse_scenario(text, path);
  py::dict d;
  d["name"] = sc.name;
  d["description"] = sc.description;
  d["model_path"] = sc.model_path;
  d["steps"] = sc.steps;
  d["dt_s"] = sc.dt_s();
  py::list ctl;
  for (const auto& c : sc.controllers) {
    py::dict e;
    e["name"] = c.name;
    e["type"] = c.law.type;
    e["active"] = c.active;
    e["per_node"] = c.per_node;
    ctl.append(e);
  }
  d["controllers"] = ctl;
  py::list act;
  for (const auto& a : sc.actuators) act.append(a.name);
  d["actuators"] = act;
  return d;
}

py::list quantities(const std::vector<scole::Quantity>& qs) {
  py::list out;
  for (const auto& q : qs) {
    py::dict d;
    d["name"] = q.name;
    d["description"] = q.description;
    d["columns"] = q.columns;
    d["units"] = q.units;
    out.append(d);
  }
  return out;
}

py::array_t<double> rows_array(const std::vector<double>& flat,
                               const std::vector<scole::Quantity>& qs) {
  std::size_t width = 0;
  for (const auto& q : qs) width += q.columns.size();
  const std::size_t n = width ? flat.size() / width : 0;
  py::array_t<double> a({n, width});
  if (n) std::memcpy(a.mutable_data(), flat.data(), n * width * sizeof(double));
  return a;
}

// The design model an instance's law is built from, as numpy arrays.
py::dict design_dict(const scole::DesignModel& d) {
  py::dict o;
  auto channels = [](const std::vector<scole::DesignModel::Channel>& cs) {
    py::list l;
    for (const auto& c : cs) {
      py::dict e;
      e["name"] = c.name;
      e["dof"] = c.dof;
      e["kind"] = c.kind;
      l.append(e);
    }
    return l;
  };
  o["sensors"] = channels(d.sensors);
  o["actuators"] = channels(d.actuators);
  o["omega_rad_s"] = d.omega_rad_s;
  o["X_sensor"] = RowMajor(d.X_sensor);
  o["MX_sensor"] = RowMajor(d.MX_sensor);
  o["X_actuator"] = RowMajor(d.X_actuator);
  o["MX_actuator"] = RowMajor(d.MX_actuator);
  o["M_actuator"] = RowMajor(d.M_actuator);
  o["m_sensor"] = d.m_sensor;
  o["m_actuator"] = d.m_actuator;
  o["act_a_per_s"] = d.act_a_per_s;
  o["act_b"] = d.act_b;
  o["dt_s"] = d.dt_s;
  return o;
}

py::dict settings_dict(const scole::ControllerSettings& s) {
  py::dict o;
  o["type"] = s.type;
  o["numbers"] = s.numbers;
  o["words"] = s.words;
  o["key"] = s.key;
  return o;
}

// A law computed by a Python object: compute(k, y) -> one command per actuator.
class PythonLaw : public scole::Controller {
 public:
  PythonLaw(py::object obj, std::size_t actuators) : obj_(std::move(obj)), p_(actuators) {
    py::gil_scoped_acquire gil;
    name_ = py::hasattr(obj_, "name")
                ? py::str(obj_.attr("name")).cast<std::string>()
                : py::str(py::type::of(obj_).attr("__name__")).cast<std::string>();
  }
  ~PythonLaw() override {
    py::gil_scoped_acquire gil;
    obj_ = py::object();
  }
  std::string name() const override { return name_; }
  Eigen::VectorXd command(long long k, const Eigen::VectorXd& y) override {
    py::gil_scoped_acquire gil;
    try {
      py::array_t<double> in(static_cast<py::ssize_t>(y.size()), y.data());
      py::object r = obj_.attr("compute")(k, in);
      auto a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(r);
      if (!a || a.ndim() != 1 || static_cast<std::size_t>(a.shape(0)) != p_)
        throw std::runtime_error(name_ + ".compute(" + std::to_string(k) + ", y): expected " +
                                 std::to_string(p_) + " commands (a 1-D array of floats), got " +
                                 py::repr(r).cast<std::string>());
      Eigen::VectorXd out(static_cast<Eigen::Index>(p_));
      std::memcpy(out.data(), a.data(), p_ * sizeof(double));
      return out;
    } catch (py::error_already_set& e) {
      throw std::runtime_error(name_ + ".compute at step " + std::to_string(k) + ": " + e.what());
    }
  }

 private:
  py::object obj_;
  std::size_t p_;
  std::string name_;
};

// A law factory calling factory(design, settings), a Python object. The handle is borrowed:
// copies of the factory (a node keeps one) touch no reference count without the GIL; the
// caller keeps the object alive while the factory is used.
scole::LawFactory python_factory(py::handle factory) {
  PyObject* f = factory.ptr();
  return [f](const scole::DesignModel& d, const scole::ControllerSettings& s) {
    py::gil_scoped_acquire gil;
    try {
      py::object law = py::handle(f)(design_dict(d), settings_dict(s));
      return std::unique_ptr<scole::Controller>(
          std::make_unique<PythonLaw>(std::move(law), d.actuators.size()));
    } catch (py::error_already_set& e) {
      // What the law rejects is a scenario error (ControllerNode names the controller).
      throw std::invalid_argument(e.what());
    }
  };
}

// Runs a scenario's text in process (steps > 0: that many; out_dir empty: no files, the
// record is kept in memory only).
// laws: controller name -> a Python factory, for the scenario's controllers of type
// "external".
py::dict run_inprocess(const std::string& text, const std::string& path, long long steps,
                       const std::string& out_dir, bool record_dofs, const std::string& record,
                       const py::dict& laws) {
  std::map<std::string, scole::LawFactory> external;
  for (auto item : laws)
    external[py::str(item.first).cast<std::string>()] = python_factory(item.second);
  std::vector<scole::Quantity> q, mq;
  std::vector<double> rows, meas;
  nlohmann::json j;
  {
    py::gil_scoped_release nogil;
    scole::Scenario sc = scole::parse_scenario(text, path);
    if (steps > 0) sc.steps = steps;
    const scole::RunSetup setup = scole::make_setup(sc);
    scole::check_controllers(sc, setup.design);
    scole::RunOptions ro;
    ro.out_dir = out_dir;
    ro.record_dofs = record_dofs;
    ro.record = scole::record_format_from_string(record);
    ro.external_laws = external;
    ro.on_recorder = [](scole::RecordComponent& r) { r.keep_rows(true); };
    ro.on_finish = [&](const scole::RecordComponent& r) {
      q = r.quantities();
      mq = r.measurement_quantities();
      rows = r.kept_rows();
      meas = r.kept_measurements();
    };
    j = scole::run_inprocess(setup, ro);
  }
  py::dict d;
  d["summary"] = j.dump();
  d["quantities"] = quantities(q);
  d["rows"] = rows_array(rows, q);
  d["measurement_quantities"] = quantities(mq);
  d["measurements"] = rows_array(meas, mq);
  return d;
}

// The main of a controller process whose law is factory(design, settings), a Python object.
int run_controller(py::object factory, std::vector<std::string> argv) {
  const scole::LawFactory make = python_factory(factory);
  std::vector<char*> args;
  for (auto& a : argv) args.push_back(a.data());
  args.push_back(nullptr);
  py::gil_scoped_release nogil;
  return scole::controller_main(static_cast<int>(argv.size()), args.data(), make);
}

// What the law of a scenario's controller instance is built from, as a controller process gets
// it: {design, settings, sensors} (sensors: the instance's channels in the full measurement).
py::dict instance_inputs(const std::string& text, const std::string& path,
                         const std::string& name) {
  scole::DesignModel sub;
  scole::ControllerSettings settings;
  std::vector<int> sensors;
  {
    py::gil_scoped_release nogil;
    const scole::Scenario sc = scole::parse_scenario(text, path);
    const scole::RunSetup setup = scole::make_setup(sc);
    const scole::InstanceLaw il = scole::make_instance_law(
        setup.design, sc, scole::find_instance(sc, name),
        [&](const scole::DesignModel& d, const scole::ControllerSettings& st) {
          sub = d;
          settings = st;
          return std::unique_ptr<scole::Controller>();
        });
    sensors = il.sensors;
  }
  py::dict o;
  o["design"] = design_dict(sub);
  o["settings"] = settings_dict(settings);
  o["sensors"] = sensors;
  return o;
}

// The commands the project's own law of an instance gives for each row of Y (full
// measurements, steps x channels; row i is step k0 + i).
RowMajor law_commands(const std::string& text, const std::string& path, const std::string& name,
                      const RowMajor& Y, long long k0) {
  py::gil_scoped_release nogil;
  const scole::Scenario sc = scole::parse_scenario(text, path);
  const scole::RunSetup setup = scole::make_setup(sc);
  const scole::InstanceLaw il =
      scole::make_instance_law(setup.design, sc, scole::find_instance(sc, name));
  RowMajor out(Y.rows(), static_cast<Eigen::Index>(il.inst.actuators.size()));
  Eigen::VectorXd y(static_cast<Eigen::Index>(il.sensors.size()));
  for (Eigen::Index i = 0; i < Y.rows(); ++i) {
    for (Eigen::Index j = 0; j < y.size(); ++j) {
      const int c = il.sensors[static_cast<std::size_t>(j)];
      if (c < 0 || c >= Y.cols())
        throw std::invalid_argument("law_commands: Y has too few channels");
      y(j) = Y(i, c);
    }
    out.row(i) = il.law->command(k0 + i, y).transpose();
  }
  return out;
}

}  // namespace

PYBIND11_MODULE(_scole, m) {
  m.doc() = "SCOLE co-simulation: the C++ side of the scole package";
  m.attr("version") = scole::project_version();
  m.def("modes_json", &modes_json, py::arg("model") = "", py::arg("count") = 20);
  m.def("run_registry_dir", &scole::run_registry_dir);
  m.def(
      "set_key",
      [](const std::string& text, const std::string& key, const std::string& value_toml,
         const std::string& where) {
        return scole::set_scenario_key(text, key, value_toml, where);
      },
      py::arg("text"), py::arg("key"), py::arg("value_toml"), py::arg("where"));
  m.def("get_key", &scole::get_scenario_key, py::arg("text"), py::arg("key"), py::arg("where"));
  m.def("check_scenario", &scenario_facts, py::arg("text"), py::arg("path"));
  m.def("resolve_scenario", &scole::resolve_scenario, py::arg("name_or_path"));
  m.def("default_scenario_name", &scole::default_scenario_name);
  m.def("run_inprocess", &run_inprocess, py::arg("text"), py::arg("path"), py::arg("steps") = -1,
        py::arg("out_dir") = "", py::arg("record_dofs") = false, py::arg("record") = "csv",
        py::arg("laws") = py::dict());
  m.def("instance_inputs", &instance_inputs, py::arg("text"), py::arg("path"), py::arg("instance"));
  m.def("law_commands", &law_commands, py::arg("text"), py::arg("path"), py::arg("instance"),
        py::arg("Y"), py::arg("k0") = 0);
  m.def("run_controller", &run_controller, py::arg("factory"), py::arg("argv"));
}
