#include "analysis/model_modes.hpp"

#include <algorithm>

namespace scole {

ModelModes model_modes(const std::string& path, int count) {
  ModelModes m;
  m.path = path;
  m.file = load_model_file(path);
  m.fe = assemble(build_structure(m.file.params));
  m.ma = model_modal_analysis(m.fe, path, std::min(m.fe.dof() - 1, 6 + count));
  const std::vector<double>& t1 = table1_hz();
  const int n_el = std::min<int>(count, static_cast<int>(m.ma.freq_hz.size()) - 6);
  m.rigid_hz.resize(6);
  m.elastic_hz.resize(static_cast<size_t>(n_el));
  for (int i = 0; i < 6; ++i) m.rigid_hz[static_cast<size_t>(i)] = m.ma.freq_hz(i);
  for (int i = 0; i < n_el; ++i) m.elastic_hz[static_cast<size_t>(i)] = m.ma.freq_hz(6 + i);
  for (size_t i = 0; i < t1.size() && i < m.elastic_hz.size(); ++i)
    m.rel_err.push_back((m.elastic_hz[i] - t1[i]) / t1[i]);
  return m;
}

nlohmann::json to_json(const ModelModes& m) {
  const Eigen::Matrix3d& I = m.ma.mass.inertia_cm_slugft2;
  nlohmann::json j;
  j["model"] = m.path;
  j["rigid_hz"] = m.rigid_hz;
  j["elastic_hz"] = m.elastic_hz;
  j["table1_hz"] = table1_hz();
  j["rel_err"] = m.rel_err;
  j["dof"] = m.fe.dof();
  j["nodes"] = m.fe.structure.nodes.size();
  j["elements"] = m.fe.structure.elements.size();
  j["mass"] = m.ma.mass.mass_slug;
  j["mass_unit"] = "slug";
  j["cm_ft"] = {m.ma.mass.cm_ft.x(), m.ma.mass.cm_ft.y(), m.ma.mass.cm_ft.z()};
  j["inertia_cm"] = {
      {I(0, 0), I(0, 1), I(0, 2)}, {I(1, 0), I(1, 1), I(1, 2)}, {I(2, 0), I(2, 1), I(2, 2)}};
  j["inertia_unit"] = "slug ft^2";
  j["calibrated"] = m.file.calibration.has_value();
  return j;
}

}  // namespace scole
