#include "record/hdf5_record.hpp"

#include <algorithm>
#include <stdexcept>

#ifdef SCOLE_HAVE_HDF5
#include <hdf5.h>
#endif

namespace scole {

#ifdef SCOLE_HAVE_HDF5

bool hdf5_available() { return true; }

namespace {

// Owns one HDF5 identifier; closed with the function that fits its kind.
class Id {
 public:
  Id(hid_t id, herr_t (*close)(hid_t)) : id_(id), close_(close) {}
  ~Id() {
    if (id_ >= 0) close_(id_);
  }
  Id(const Id&) = delete;
  Id& operator=(const Id&) = delete;
  operator hid_t() const { return id_; }
  bool ok() const { return id_ >= 0; }

 private:
  hid_t id_;
  herr_t (*close_)(hid_t);
};

void check(herr_t r, const std::string& what) {
  if (r < 0) throw std::runtime_error(what);
}

// A string attribute (variable length, UTF-8).
void attr_string(hid_t obj, const std::string& name, const std::string& value,
                 const std::string& where) {
  Id type(H5Tcopy(H5T_C_S1), H5Tclose);
  check(H5Tset_size(type, H5T_VARIABLE), where);
  check(H5Tset_cset(type, H5T_CSET_UTF8), where);
  Id space(H5Screate(H5S_SCALAR), H5Sclose);
  Id a(H5Acreate2(obj, name.c_str(), type, space, H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
  if (!a.ok()) throw std::runtime_error(where + ": cannot create attribute " + name);
  const char* p = value.c_str();
  check(H5Awrite(a, type, &p), where + ": cannot write attribute " + name);
}

void attr_strings(hid_t obj, const std::string& name, const std::vector<std::string>& values,
                  const std::string& where) {
  Id type(H5Tcopy(H5T_C_S1), H5Tclose);
  check(H5Tset_size(type, H5T_VARIABLE), where);
  check(H5Tset_cset(type, H5T_CSET_UTF8), where);
  const hsize_t n = values.size();
  Id space(H5Screate_simple(1, &n, nullptr), H5Sclose);
  Id a(H5Acreate2(obj, name.c_str(), type, space, H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
  if (!a.ok()) throw std::runtime_error(where + ": cannot create attribute " + name);
  std::vector<const char*> p;
  for (const auto& v : values) p.push_back(v.c_str());
  check(H5Awrite(a, type, p.data()), where + ": cannot write attribute " + name);
}

bool all_same(const std::vector<std::string>& v) {
  for (const auto& x : v)
    if (x != v.front()) return false;
  return true;
}

}  // namespace

Hdf5File::Hdf5File(const std::string& path, const std::map<std::string, std::string>& attributes)
    : path_(path) {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);  // errors are thrown, not printed
  id_ = H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  if (id_ < 0) throw std::runtime_error("cannot write " + path + " (HDF5 file not created)");
  try {
    for (const auto& [k, v] : attributes) attr_string(id_, k, v, path);
    flush();
  } catch (...) {
    H5Fclose(id_);
    throw;
  }
}

Hdf5File::~Hdf5File() {
  if (id_ >= 0) H5Fclose(id_);
}

void Hdf5File::flush() {
  if (H5Fflush(id_, H5F_SCOPE_GLOBAL) < 0) throw std::runtime_error("write failed: " + path_);
}

void hdf5_strings(Hdf5File& file, const std::string& name, const std::vector<std::string>& values) {
  const std::string where = file.path() + ":" + name;
  Id type(H5Tcopy(H5T_C_S1), H5Tclose);
  check(H5Tset_size(type, H5T_VARIABLE), where);
  check(H5Tset_cset(type, H5T_CSET_UTF8), where);
  const hsize_t n = values.size();
  Id space(H5Screate_simple(1, &n, nullptr), H5Sclose);
  Id d(H5Dcreate2(file.id(), name.c_str(), type, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
       H5Dclose);
  if (!d.ok()) throw std::runtime_error("cannot create dataset " + where);
  std::vector<const char*> p;
  for (const auto& v : values) p.push_back(v.c_str());
  if (n > 0)
    check(H5Dwrite(d, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, p.data()), "write failed: " + where);
  file.flush();
}

Hdf5Table::Hdf5Table(Hdf5File& file, const std::string& group, std::vector<Quantity> quantities,
                     long long block_rows)
    : file_(file), q_(std::move(quantities)), block_(block_rows) {
  if (block_ < 1) throw std::logic_error("HDF5 block of rows must be >= 1");
  const std::string where = file.path() + ":" + group;
  hid_t parent = file.id();
  std::unique_ptr<Id> g;
  if (group != "/") {
    g = std::make_unique<Id>(
        H5Gcreate2(file.id(), group.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Gclose);
    if (!g->ok()) throw std::runtime_error("cannot create group " + where);
    parent = *g;
  }
  const bool deflate = H5Zfilter_avail(H5Z_FILTER_DEFLATE) > 0;
  try {
    for (const auto& q : q_) {
      const hsize_t w = q.columns.size();
      if (w == 0 || q.units.size() != w)
        throw std::logic_error("quantity " + q.name + ": no columns");
      const int rank = w == 1 ? 1 : 2;
      const hsize_t dims[2] = {0, w}, maxdims[2] = {H5S_UNLIMITED, w};
      const hsize_t chunk[2] = {static_cast<hsize_t>(block_), w};
      Id space(H5Screate_simple(rank, dims, maxdims), H5Sclose);
      Id dcpl(H5Pcreate(H5P_DATASET_CREATE), H5Pclose);
      check(H5Pset_chunk(dcpl, rank, chunk), where);
      if (deflate) {
        check(H5Pset_shuffle(dcpl), where);
        check(H5Pset_deflate(dcpl, 4), where);
      }
      const hid_t d =
          H5Dcreate2(parent, q.name.c_str(), H5T_IEEE_F64LE, space, H5P_DEFAULT, dcpl, H5P_DEFAULT);
      if (d < 0) throw std::runtime_error("cannot create dataset " + where + "/" + q.name);
      datasets_.push_back(d);
      if (all_same(q.units))
        attr_string(d, "units", q.units.front(), where);
      else
        attr_strings(d, "units", q.units, where);
      if (w > 1) attr_strings(d, "columns", q.columns, where);
      if (!q.description.empty()) attr_string(d, "description", q.description, where);
      width_ += w;
    }
  } catch (...) {
    for (long long d : datasets_) H5Dclose(d);
    throw;
  }
  buf_.reserve(static_cast<size_t>(block_) * width_);
  file_.flush();
}

Hdf5Table::~Hdf5Table() {
  try {
    flush();
  } catch (const std::exception&) {
    // The destructor of a table whose file cannot be written keeps what was flushed before.
  }
  for (long long d : datasets_) H5Dclose(d);
}

void Hdf5Table::row(const double* values) {
  buf_.insert(buf_.end(), values, values + width_);
  if (++pending_ >= static_cast<size_t>(block_)) flush();
}

void Hdf5Table::flush() {
  if (pending_ == 0) return;
  const std::string where = file_.path();
  const hsize_t n = pending_;
  size_t offset = 0;
  for (size_t i = 0; i < q_.size(); ++i) {
    const hsize_t w = q_[i].columns.size();
    col_.resize(n * w);
    for (hsize_t r = 0; r < n; ++r)
      for (hsize_t c = 0; c < w; ++c) col_[r * w + c] = buf_[r * width_ + offset + c];
    const int rank = w == 1 ? 1 : 2;
    const hsize_t size[2] = {static_cast<hsize_t>(written_) + n, w};
    const hid_t d = datasets_[i];
    check(H5Dset_extent(d, size), "write failed: " + where + " (" + q_[i].name + ")");
    Id fs(H5Dget_space(d), H5Sclose);
    const hsize_t start[2] = {static_cast<hsize_t>(written_), 0}, count[2] = {n, w};
    check(H5Sselect_hyperslab(fs, H5S_SELECT_SET, start, nullptr, count, nullptr),
          "write failed: " + where);
    Id ms(H5Screate_simple(rank, count, nullptr), H5Sclose);
    check(H5Dwrite(d, H5T_NATIVE_DOUBLE, ms, fs, H5P_DEFAULT, col_.data()),
          "write failed: " + where + " (" + q_[i].name + ")");
    offset += w;
  }
  written_ += static_cast<long long>(n);
  pending_ = 0;
  buf_.clear();
  file_.flush();
}

Hdf5Reader::Hdf5Reader(const std::string& path) : path_(path) {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  if (H5Fis_hdf5(path.c_str()) <= 0)
    throw std::invalid_argument(path +
                                ": not a readable HDF5 file (missing, truncated or another "
                                "format)");
  id_ = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (id_ < 0) throw std::invalid_argument(path + ": cannot open the HDF5 file");
}

Hdf5Reader::~Hdf5Reader() {
  if (id_ >= 0) H5Fclose(id_);
}

bool Hdf5Reader::has(const std::string& name) const {
  // Every link on the way must exist before the next is asked for.
  std::string sofar;
  for (size_t i = 0; i <= name.size(); ++i) {
    if ((i == name.size() || name[i] == '/') && !sofar.empty() && sofar != "/") {
      if (H5Lexists(id_, sofar.c_str(), H5P_DEFAULT) <= 0) return false;
    }
    if (i < name.size()) sofar += name[i];
  }
  return true;
}

Hdf5Reader::Data Hdf5Reader::read(const std::string& name) const {
  const std::string where = path_ + ": dataset " + name;
  if (!has(name)) throw std::invalid_argument(where + " is missing");
  Id d(H5Dopen2(id_, name.c_str(), H5P_DEFAULT), H5Dclose);
  if (!d.ok()) throw std::invalid_argument(where + " cannot be opened (not a dataset?)");
  Id space(H5Dget_space(d), H5Sclose);
  const int rank = H5Sget_simple_extent_ndims(space);
  if (rank != 1 && rank != 2) throw std::invalid_argument(where + ": expected 1 or 2 dimensions");
  hsize_t dims[2] = {0, 1};
  H5Sget_simple_extent_dims(space, dims, nullptr);
  Data out;
  out.rows = static_cast<long long>(dims[0]);
  out.columns = static_cast<long long>(rank == 2 ? dims[1] : 1);
  out.values.resize(static_cast<size_t>(out.rows * out.columns));
  if (!out.values.empty() &&
      H5Dread(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, out.values.data()) < 0)
    throw std::invalid_argument(where + " cannot be read (corrupt, or not numbers)");
  return out;
}

std::vector<std::string> Hdf5Reader::attributes(const std::string& object,
                                                const std::string& name) const {
  if (!has(object) || H5Aexists_by_name(id_, object.c_str(), name.c_str(), H5P_DEFAULT) <= 0)
    return {};
  Id a(H5Aopen_by_name(id_, object.c_str(), name.c_str(), H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
  Id ftype(H5Aget_type(a), H5Tclose);
  if (!a.ok() || H5Tget_class(ftype) != H5T_STRING || H5Tis_variable_str(ftype) <= 0)
    throw std::invalid_argument(path_ + ": attribute " + name + " of " + object +
                                ": expected variable-length strings");
  Id space(H5Aget_space(a), H5Sclose);
  const hssize_t n = H5Sget_simple_extent_npoints(space);
  Id type(H5Tcopy(H5T_C_S1), H5Tclose);
  H5Tset_size(type, H5T_VARIABLE);
  H5Tset_cset(type, H5Tget_cset(ftype));
  std::vector<char*> p(static_cast<size_t>(std::max<hssize_t>(n, 0)), nullptr);
  if (n > 0 && H5Aread(a, type, p.data()) < 0)
    throw std::invalid_argument(path_ + ": attribute " + name + " of " + object +
                                " cannot be read");
  std::vector<std::string> out;
  for (char* c : p) {
    out.emplace_back(c ? c : "");
    if (c) H5free_memory(c);
  }
  return out;
}

std::optional<std::string> Hdf5Reader::attribute(const std::string& object,
                                                 const std::string& name) const {
  const std::vector<std::string> v = attributes(object, name);
  if (v.size() != 1) return std::nullopt;
  return v.front();
}

#else  // no HDF5 in this build

bool hdf5_available() { return false; }
namespace {
[[noreturn]] void none() {
  throw std::invalid_argument("this build of scole has no HDF5 (install libhdf5-dev and rebuild)");
}
}  // namespace
Hdf5File::Hdf5File(const std::string&, const std::map<std::string, std::string>&) { none(); }
Hdf5File::~Hdf5File() = default;
void Hdf5File::flush() {}
void hdf5_strings(Hdf5File&, const std::string&, const std::vector<std::string>&) { none(); }
Hdf5Table::Hdf5Table(Hdf5File& file, const std::string&, std::vector<Quantity>, long long)
    : file_(file) {
  none();
}
Hdf5Table::~Hdf5Table() = default;
void Hdf5Table::row(const double*) {}
void Hdf5Table::flush() {}
Hdf5Reader::Hdf5Reader(const std::string&) { none(); }
Hdf5Reader::~Hdf5Reader() = default;
bool Hdf5Reader::has(const std::string&) const { return false; }
Hdf5Reader::Data Hdf5Reader::read(const std::string&) const { none(); }
std::vector<std::string> Hdf5Reader::attributes(const std::string&, const std::string&) const {
  none();
}
std::optional<std::string> Hdf5Reader::attribute(const std::string&, const std::string&) const {
  none();
}

#endif

}  // namespace scole
