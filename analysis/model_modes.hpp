// A model file's modes as `scole modes` lists them: the FE model, its modal analysis (the
// listed modes and no more: a fine mesh goes to the sparse solver), the rigid and elastic
// frequencies and the elastic ones' relative error to the paper's Table 1. One computation for
// the command's text and JSON and for the Python package's modes().
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "plant/fem.hpp"
#include "plant/modes.hpp"
#include "plant/scole_model.hpp"

namespace scole {

struct ModelModes {
  std::string path;
  ModelFile file;
  FEModel fe;
  ModalAnalysis ma;
  std::vector<double> rigid_hz, elastic_hz;  // 6 rigid; at most `count` elastic
  std::vector<double> rel_err;               // (elastic - Table 1) / Table 1, where listed
};

// Throws std::invalid_argument naming the model file and key of a bad model.
ModelModes model_modes(const std::string& path, int count);

// `scole modes --json`'s object.
nlohmann::json to_json(const ModelModes& m);

}  // namespace scole
