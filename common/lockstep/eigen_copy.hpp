// Copies between a sample's sequences and owned Eigen storage (bit-exact, element by element):
// a node computes only on owned, aligned Eigen objects, never on a view of the wire.
// Matrices travel row-major.
#pragma once

#include <Eigen/Dense>
#include <stdexcept>
#include <string>
#include <vector>

namespace scole::lockstep {

inline std::vector<double> vec(const Eigen::VectorXd& v) { return {v.data(), v.data() + v.size()}; }
inline Eigen::VectorXd vec(const std::vector<double>& v) {
  Eigen::VectorXd e(static_cast<Eigen::Index>(v.size()));
  for (size_t i = 0; i < v.size(); ++i) e(static_cast<Eigen::Index>(i)) = v[i];
  return e;
}
// One field either way: assign(from, to) for the field lists of the sample conversions, into
// the storage `to` already has (no allocation when the size is the same).
inline void assign(const Eigen::VectorXd& from, std::vector<double>& to) {
  to.assign(from.data(), from.data() + from.size());
}
inline void assign(const std::vector<double>& from, Eigen::VectorXd& to) {
  to.resize(static_cast<Eigen::Index>(from.size()));
  for (size_t i = 0; i < from.size(); ++i) to(static_cast<Eigen::Index>(i)) = from[i];
}
inline void assign(double from, double& to) { to = from; }
inline std::vector<double> rows(const Eigen::MatrixXd& m) {
  std::vector<double> v;
  v.reserve(static_cast<size_t>(m.size()));
  for (Eigen::Index i = 0; i < m.rows(); ++i)
    for (Eigen::Index j = 0; j < m.cols(); ++j) v.push_back(m(i, j));
  return v;
}
// Throws std::invalid_argument naming `what` when v does not hold r x c values.
inline Eigen::MatrixXd rows(const std::vector<double>& v, size_t r, size_t c, const char* what) {
  if (v.size() != r * c)
    throw std::invalid_argument(std::string("design model ") + what + ": " +
                                std::to_string(v.size()) + " values, expected " +
                                std::to_string(r * c));
  Eigen::MatrixXd m(static_cast<Eigen::Index>(r), static_cast<Eigen::Index>(c));
  for (size_t i = 0; i < r; ++i)
    for (size_t j = 0; j < c; ++j)
      m(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j)) = v[i * c + j];
  return m;
}

}  // namespace scole::lockstep
