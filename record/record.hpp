// The record of a run: record.csv (one row per sample, units in the column names, flushed
// every row so a run that dies leaves a valid file up to its last complete step), the digest
// (SHA-256 over the recorded plant state doubles, x then x_dot of every DOF, in step order)
// and summary.json. With --record hdf5 (or both) the same quantities go to record.h5 as well
// (hdf5_record.hpp): one dataset per quantity with its units, the scenario text and the
// project's version as attributes, the noisy measurements the controllers saw (the group
// /measurement; measurements.csv beside record.csv) and the feedback commands the controllers
// gave (the group /command; commands.csv), which `scole replay` compares a controller with.
#pragma once

#include <Eigen/Dense>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "record/hdf5_record.hpp"
#include "scenario/setup.hpp"

namespace scole {

// Where a run's record goes: record.csv (the default), record.h5, or both.
enum class RecordFormat { Csv, Hdf5, Both };
// "csv", "hdf5" or "both"; throws std::invalid_argument naming the value otherwise, or hdf5 in
// a build without HDF5.
RecordFormat record_format_from_string(const std::string& s);
const char* to_string(RecordFormat f);
inline bool has_csv(RecordFormat f) { return f != RecordFormat::Hdf5; }
inline bool has_hdf5(RecordFormat f) { return f != RecordFormat::Csv; }
// The project's version (CMake's PROJECT_VERSION).
const char* project_version();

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
  // Same length as columns. The values are kept as they are and formatted off the caller's
  // thread: rows are handed to the writer's thread in batches (when about kFlushBytes of text
  // are staged or kFlushAge has passed since the last batch, and on close or destruction),
  // which formats them and writes them to the file (the kernel's page cache, which outlives
  // the process). A process killed outright loses at most the batch being written and the one
  // staged. A batch that cannot be written whole is cut off again, so the file ends with its
  // last complete row, and the next row() or close() throws OutputError.
  void row(const std::vector<double>& values);
  static constexpr std::size_t kFlushBytes = 64 * 1024;
  static constexpr std::chrono::milliseconds kFlushAge{20};
  // Closes the file; throws OutputError if what was written did not reach it.
  void close();
  size_t columns() const { return n_; }
  long long rows() const { return rows_; }

 private:
  struct Batch {
    std::vector<double> values;  // rows x n_, row major
    long long first_row = 0;     // 1-based number of its first row
  };
  // Gives the staged rows to the writer's thread, after the batch before them is written.
  void hand_off();
  // Waits until the writer's thread has written every batch it was given.
  void drain();
  // Ends the writer's thread once every batch is written.
  void stop();
  [[noreturn]] void throw_failure();
  void write_loop();
  // Writes one batch; false (errno set) when it did not all reach the file.
  bool write_batch(const Batch& b);

  std::FILE* f_ = nullptr;
  size_t n_ = 0;
  size_t batch_rows_ = 1;
  std::string path_;
  Batch staged_;        // rows given, not handed to the writer's thread yet
  long long rows_ = 0;  // rows given (written, in flight or staged)
  std::chrono::steady_clock::time_point last_handoff_;

  // Shared with the writer's thread, under mu_.
  std::mutex mu_;
  std::condition_variable cv_;
  Batch inflight_;
  bool busy_ = false;  // inflight_ holds a batch not written yet
  bool stopping_ = false;
  std::string failure_;  // the OutputError message, once a batch failed
  bool failed_ = false;  // the caller was told (row and close throw from then on)
  long good_bytes_ = 0;  // the header and every complete row written
  std::string text_;     // the writer thread's formatting buffer
  std::thread thread_;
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
  RecordComponent(const RunSetup& s, const std::string& out_dir, bool record_dofs,
                  RecordFormat format = RecordFormat::Csv);
  // Step k's plant output; `a` is the actuator step k-1 that led to it (null for k = 0).
  void add(long long k, const PlantOutput& o, const ActuatorStep* a);
  // Writes summary.json (when there is an out_dir) and returns it.
  nlohmann::json finish(const nlohmann::json& failure, double wall_s, const nlohmann::json& extra);
  long long steps_recorded() const { return rows_; }
  // The measurement every sensor channel gave at step k (the channels no controller reads are
  // NaN), in step order; recorded in measurements.csv and record.h5 /measurement.
  void add_measurement(long long k, const Eigen::VectorXd& y);
  // The feedback command the active controllers gave at step k from the measurement of step k
  // (one value per actuator, before the command delay; 0 where no controller drives), in step
  // order; recorded in commands.csv and record.h5 /command. add() records it from the
  // actuator step that applied it (k + command delay).
  void add_command(long long k, const Eigen::VectorXd& feedback);
  // The record's quantities as record.h5 holds them (and, flattened, record.csv's columns).
  const std::vector<Quantity>& quantities() const { return quantities_; }
  // Every row kept in memory (keep_rows) for the Python bindings: rows x width, row major.
  void keep_rows(bool on) { keep_ = on; }
  const std::vector<double>& kept_rows() const { return kept_; }
  const std::vector<double>& kept_measurements() const { return kept_meas_; }
  const std::vector<Quantity>& measurement_quantities() const { return meas_quantities_; }

 private:
  void open_measurements();

  const RunSetup& s_;
  std::string dir_;
  bool dofs_;
  RecordFormat format_;
  std::unique_ptr<CsvWriter> csv_;
  std::vector<Quantity> quantities_, meas_quantities_;
  std::unique_ptr<Hdf5File> h5_;
  std::unique_ptr<Hdf5Table> h5_record_, h5_meas_;
  std::unique_ptr<CsvWriter> meas_csv_;
  std::vector<double> meas_row_;
  std::vector<Quantity> cmd_quantities_;
  std::unique_ptr<Hdf5Table> h5_cmd_;
  std::unique_ptr<CsvWriter> cmd_csv_;
  std::vector<double> cmd_row_;
  bool keep_ = false;
  std::vector<double> kept_, kept_meas_;
  Sha256 sha_;
  double effort_ = 0, effort_total_ = 0, peak_ = 0, final_ = 0, final_elastic_ = 0,
         peak_elastic_ = 0;
  // The same efforts split into forces (lbf s) and moments (ft lbf s).
  double effort_f_ = 0, effort_m_ = 0, effort_total_f_ = 0, effort_total_m_ = 0;
  double energy_integral_ = 0;  // int E dt, ft lbf s
  Eigen::Vector3d rot_peak_ = Eigen::Vector3d::Zero();
  Eigen::VectorXd last_cmd_, last_force_;
  Eigen::VectorXd vib_, all_;  // this step's vibration and total commands, absolute
  std::vector<double> row_;
  long long rows_ = 0;
};

}  // namespace scole
