// Free-free eigen-analysis K x = w^2 M x, mass-normalized so that X^T M X = I and
// X^T K X = Lambda (Eq. 24d,e). The first six columns are the rigid-body modes (exact rigid
// motions: translations of the centre of mass, then rotations about its principal axes), the
// rest the elastic modes in ascending frequency.
#pragma once

#include <Eigen/Dense>

#include "fem.hpp"

namespace scole {

struct ModalAnalysis {
  Eigen::VectorXd lambda;    // w^2 per column of X (rad^2/s^2); rigid ones as the solver found
  Eigen::VectorXd freq_hz;   // sign(lambda) sqrt(|lambda|) / 2 pi
  Eigen::MatrixXd X;         // dof x n_modes
  int n_rigid = 6;
  MassProperties mass;
  Eigen::Matrix3d principal_axes;  // columns, of the inertia about the centre of mass
  Eigen::Vector3d principal_inertia_slugft2;

  Eigen::VectorXd elastic_hz() const { return freq_hz.tail(freq_hz.size() - n_rigid); }
};

// n_modes < 0: all. Throws std::runtime_error if the model does not have exactly six rigid-body
// modes (a mechanism, or a structure that is not free-free).
ModalAnalysis modal_analysis(const FEModel& fe, int n_modes = -1);
// modal_analysis of the model read from `model_path`, every result finite; a failure is bad
// input: std::invalid_argument naming the file and the keys whose proportions decide it.
ModalAnalysis model_modal_analysis(const FEModel& fe, const std::string& model_path);

}  // namespace scole
