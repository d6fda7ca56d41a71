// A record in HDF5 (the C API of Debian's libhdf5): a file of tables, a table a group of
// datasets, one dataset per quantity (1-D for a scalar, rows x columns for a vector), each with
// its units (and its column names) as attributes. Rows are kept in memory and appended in
// blocks; every block is written into chunked, extendible datasets and the file flushed, so a
// run that is killed leaves a file that reads back up to its last flushed block.
#pragma once

#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace scole {

// Whether this build can write HDF5 (found libhdf5 at configure time).
bool hdf5_available();

// One quantity of a table: a dataset of `columns.size()` values per row.
struct Quantity {
  std::string name;  // dataset name
  std::string description;
  std::vector<std::string> columns;  // one name per column (a scalar: one, the quantity's)
  std::vector<std::string> units;    // one per column
};

class Hdf5File {
 public:
  // Creates (truncates) path; string attributes on the root group. Throws
  // std::runtime_error naming the path when the file cannot be created.
  Hdf5File(const std::string& path, const std::map<std::string, std::string>& attributes);
  ~Hdf5File();
  Hdf5File(const Hdf5File&) = delete;
  Hdf5File& operator=(const Hdf5File&) = delete;
  void flush();
  const std::string& path() const { return path_; }
  long long id() const { return id_; }

 private:
  long long id_ = -1;
  std::string path_;
};

// A 1-D dataset of variable-length strings (the digests of a sweep's table).
void hdf5_strings(Hdf5File& file, const std::string& name, const std::vector<std::string>& values);

class Hdf5Table {
 public:
  // A group `group` ("/" for the root) of one dataset per quantity; rows appended in blocks
  // of `block_rows` (the chunk size along the rows).
  Hdf5Table(Hdf5File& file, const std::string& group, std::vector<Quantity> quantities,
            long long block_rows);
  ~Hdf5Table();
  Hdf5Table(const Hdf5Table&) = delete;
  Hdf5Table& operator=(const Hdf5Table&) = delete;
  // One row: every quantity's columns in order (width() values). Writes and flushes the file
  // once a block is full.
  void row(const double* values);
  void flush();  // writes the rows kept and flushes the file
  size_t width() const { return width_; }
  long long rows() const { return written_ + static_cast<long long>(pending_); }

 private:
  Hdf5File& file_;
  std::vector<Quantity> q_;
  std::vector<long long> datasets_;
  size_t width_ = 0;
  long long block_ = 0, written_ = 0;
  size_t pending_ = 0;
  std::vector<double> buf_;  // pending_ rows of width_
  std::vector<double> col_;  // one quantity's block, transposed out of buf_
};

// A record read back (scole replay): datasets of doubles and string attributes.
class Hdf5Reader {
 public:
  // Throws std::invalid_argument naming the path when it is not a readable HDF5 file.
  explicit Hdf5Reader(const std::string& path);
  ~Hdf5Reader();
  Hdf5Reader(const Hdf5Reader&) = delete;
  Hdf5Reader& operator=(const Hdf5Reader&) = delete;
  // Whether the object (a group or dataset, "/measurement/y") exists.
  bool has(const std::string& name) const;
  struct Data {
    std::vector<double> values;       // rows x columns, row major
    long long rows = 0, columns = 0;  // a 1-D dataset: one column
  };
  // Throws std::invalid_argument naming the file and the dataset when it is absent, not 1-D or
  // 2-D, or unreadable.
  Data read(const std::string& name) const;
  // A string attribute of an object ("/" the root); nullopt when absent. attributes(): an
  // attribute of strings (one string: a list of one).
  std::optional<std::string> attribute(const std::string& object, const std::string& name) const;
  std::vector<std::string> attributes(const std::string& object, const std::string& name) const;
  const std::string& path() const { return path_; }

 private:
  long long id_ = -1;
  std::string path_;
};

}  // namespace scole
