// The SCOLE configuration (paper Sec. VII, Fig. 2) as parameters, the structure they generate,
// and the model file that holds them.
//
//   shuttle   one rigid-body node "shuttle" at the origin of x0y0z0: a uniform steel plate in the
//             x0y0 plane (length along x0, width along y0) whose mass is fixed (13.85 slug); its
//             thickness follows from the density.
//   mast      a steel tube from the shuttle node along +z0, `elements` elements; nodes mast_1 ..
//             mast_{n-1}, then the joint with the antenna.
//   antenna   12 aluminium tubes of 2 ft: a regular hexagon of side 2 ft, 6 rim tubes and 6 spokes
//             from the hub, in the plane z0 = mast length. The mast meets the antenna at a rim
//             vertex (rim_0, also called mast_tip) or at the hub; `orientation_deg` is the angle
//             in the x0y0 plane from x0 to the direction joint -> hub (rim joint) or hub ->
//             rim_0 (hub joint). rim_3 (alias antenna_tip) is the vertex farthest from rim_0.
//   joints    two lumped masses: at the mast/antenna joint and at the hub.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "plant/structure.hpp"

namespace scole {

enum class MastJoint { Rim, Hub };

struct ScoleParams {
  std::string name = "scole";
  std::string description;
  std::map<std::string, Material> materials;

  double shuttle_mass_slug = 13.85;
  std::string shuttle_material = "steel";
  double plate_length_x_ft = 0;
  double plate_width_y_ft = 0;

  std::string mast_material = "steel";
  double mast_length_ft = 10;
  TubeSection mast_section;
  int mast_elements = 5;

  std::string antenna_material = "aluminum";
  double antenna_tube_length_ft = 2;
  TubeSection antenna_section;
  int antenna_elements_per_tube = 2;
  MastJoint mast_joint = MastJoint::Rim;
  double orientation_deg = 0;

  double joint_mass_mast_tip_slug = 0;
  double joint_mass_hub_slug = 0;

  // Optional additions to the generated structure ([[extra_node]], [[extra_tube]],
  // [[extra_mass]] in the model file): an appendage, a payload, a sensor box.
  struct ExtraTube {
    std::string name, from, to, material;
    TubeSection section;
    int elements = 1;
  };
  struct ExtraMass {
    std::string name, node;
    double mass_slug = 0;
  };
  std::vector<Node> extra_nodes;
  std::vector<ExtraTube> extra_tubes;
  std::vector<ExtraMass> extra_masses;

  // The frequencies the model is meant to reproduce (Table 1), Hz.
  std::vector<double> target_elastic_hz;
};

// Provenance of a calibrated model: what was fitted, to what, with which residuals.
struct Calibration {
  std::string method;
  std::vector<std::string> fitted;   // parameter keys
  std::vector<double> residual_rel;  // (f_model - f_target) / f_target per target
  double max_abs_rel_err = 0;
  double mesh_change_rel = -1;          // max change of the fitted frequencies at twice the
                                        // elements (-1: not recorded)
  double refined_max_abs_rel_err = -1;  // max |rel err| against the targets at that mesh
  double roll_180deg_time_s = 0;        // 2 sqrt(pi Ixx / 60 ft-lb)
  double roll_time_bound_s = 0;
  int iterations = 0;
  std::string date;
};

struct ModelFile {
  ScoleParams params;
  std::optional<Calibration> calibration;
  std::string path;
};

// Table 1 of the paper: first ten elastic natural frequencies, zero gravity, Hz.
const std::vector<double>& table1_hz();

// Standard materials (steel, aluminum) with their constants in ft-slug-s units.
std::map<std::string, Material> default_materials();

// Generates the finite-element structure; throws std::invalid_argument naming the key.
Structure build_structure(const ScoleParams& p);

// Checks every parameter; throws std::invalid_argument naming the key, value and expectation.
void validate(const ScoleParams& p);
// The most beam elements of a tube (the mast, an extra tube) and of an antenna tube: the
// eigen-analysis of the largest model stays within seconds.
constexpr int kMaxTubeElements = 200;
constexpr int kMaxAntennaElements = 50;

// Reads a TOML model file; any missing, non-numeric, NaN, non-positive or unknown value throws
// std::invalid_argument whose message starts with the file path and names the key.
ModelFile load_model_file(const std::string& path);
ModelFile parse_model_text(const std::string& text, const std::string& source_name);
std::string model_to_toml(const ModelFile& m);
void save_model_file(const ModelFile& m, const std::string& path);

// The shipped default model (models/scole.toml in the source tree), or $SCOLE_MODEL if set.
std::string default_model_path();

}  // namespace scole
