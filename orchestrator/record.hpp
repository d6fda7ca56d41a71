// The record of a run: record.csv (one row per sample, units in the column names, flushed
// every row so a run that dies leaves a valid file up to its last complete step), the digest
// (SHA-256 over the recorded plant state doubles, x then x_dot of every DOF, in step order)
// and summary.json.
#pragma once

#include <Eigen/Dense>
#include <cstdio>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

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

class CsvWriter {
 public:
  // Creates the directory if needed; throws std::runtime_error naming the path on failure.
  CsvWriter(const std::string& path, const std::vector<std::string>& columns);
  ~CsvWriter();
  CsvWriter(const CsvWriter&) = delete;
  CsvWriter& operator=(const CsvWriter&) = delete;
  void row(const std::vector<double>& values);  // same length as columns; flushed
  size_t columns() const { return n_; }

 private:
  std::FILE* f_ = nullptr;
  size_t n_ = 0;
  std::string path_;
  std::string buf_;
};

void make_dirs(const std::string& dir);
void write_json(const std::string& path, const nlohmann::json& j);

}  // namespace scole
