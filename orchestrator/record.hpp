// The record of a run: record.csv (one row per sample, units in the column names, flushed
// every row so a run that dies leaves a valid file up to its last complete step), the digest
// (SHA-256 over the recorded plant state doubles, x then x_dot of every DOF, in step order)
// and summary.json.
#pragma once

#include <Eigen/Dense>
#include <cstdio>
#include <memory>
#include <stdexcept>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "setup.hpp"

namespace scole {

class Sha256 {
 public:
  Sha256();
  ~Sha256();
  void update(const void* data, size_t n);
  void update(const Eigen::VectorXd& v) { update(v.data(), sizeof(double) * v.size()); }
  std::string hex();  // finishes; further updates are an error
 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// An output of a run that could not be written (a full disk, a directory that cannot be made):
// the run ends with exit code 4. The message says what is left of the outputs.
struct OutputError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

class CsvWriter {
 public:
  // Creates the directory if needed; throws OutputError naming the path on failure.
  CsvWriter(const std::string& path, const std::vector<std::string>& columns);
  ~CsvWriter();
  CsvWriter(const CsvWriter&) = delete;
  CsvWriter& operator=(const CsvWriter&) = delete;
  // Same length as columns; flushed. A row that cannot be written whole is cut off again, so
  // the file ends with its last complete row, and OutputError is thrown.
  void row(const std::vector<double>& values);
  // Closes the file; throws OutputError if what was written did not reach it.
  void close();
  size_t columns() const { return n_; }
  long long rows() const { return rows_; }

 private:
  [[noreturn]] void failed(const std::string& what);
  std::FILE* f_ = nullptr;
  size_t n_ = 0;
  std::string path_;
  std::string buf_;
  long good_bytes_ = 0;  // the header and every complete row
  long long rows_ = 0;
};

// Throw OutputError naming the path on failure.
void make_dirs(const std::string& dir);
// Written whole to <path>.tmp, then renamed: `path` is either the complete JSON or absent.
void write_json(const std::string& path, const nlohmann::json& j);

// The recorder of a run (in process and distributed alike): PlantState(k) with the
// ActuatorStep(k-1) that led to it, in step order.
class RecordComponent {
 public:
  // out_dir empty: digest and summary only, no files.
  RecordComponent(const RunSetup& s, const std::string& out_dir, bool record_dofs);
  // Step k's plant output; `a` is the actuator step k-1 that led to it (null for k = 0).
  void add(long long k, const PlantOutput& o, const ActuatorStep* a);
  // Writes summary.json (when there is an out_dir) and returns it.
  nlohmann::json finish(const nlohmann::json& failure, double wall_s, const nlohmann::json& extra);
  long long steps_recorded() const { return rows_; }

 private:
  const RunSetup& s_;
  std::string dir_;
  bool dofs_;
  std::unique_ptr<CsvWriter> csv_;
  Sha256 sha_;
  double effort_ = 0, effort_total_ = 0, peak_ = 0, final_ = 0, final_elastic_ = 0;
  // The same efforts split into forces (lbf s) and moments (ft lbf s).
  double effort_f_ = 0, effort_m_ = 0, effort_total_f_ = 0, effort_total_m_ = 0;
  double energy_integral_ = 0;  // int E dt, ft lbf s
  Eigen::Vector3d rot_peak_ = Eigen::Vector3d::Zero();
  Eigen::VectorXd last_cmd_, last_force_;
  std::vector<double> row_;
  long long rows_ = 0;
};

}  // namespace scole
