#include "vibiso/files/hdf5_util.h"

#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <cassert>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <limits>
#include <optional>

#include "vibiso/core/checks.h"
#include "vibiso/core/version.h"

namespace vibiso::h5 {
namespace {

// A dataset may claim at most this many bytes of data per byte stored, plus
// kPlausibleSlackBytes: deflate packs at most about 1032:1, so a dataset that claims more is
// damaged (or was never written), and its shape is refused before a reader allocates for it.
constexpr double kMaxStoredExpansion = 1100.0;
constexpr double kPlausibleSlackBytes = 1 << 20;

// The largest chunk of a fixed dataset that is chunked only to carry a checksum.
constexpr int64_t kChecksumChunkBytes = 1 << 20;

// Unwritten (or, in a damaged file, lost) chunks read as NaN rather than 0.
bool SetNanFill(hid_t dcpl) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  return H5Pset_fill_value(dcpl, H5T_NATIVE_DOUBLE, &nan) >= 0;
}

// A dataset-creation list for a fixed 1-D float64 dataset of n elements of `element_bytes`:
// chunked with Fletcher-32 when n > 0 (see WriteMatrix), HDF5's default (contiguous) when empty.
Handle ChecksummedList(hsize_t n, int64_t element_bytes) {
  Handle dcpl(H5Pcreate(H5P_DATASET_CREATE), H5Pclose);
  if (dcpl.valid() && n > 0) {
    const hsize_t chunk =
        std::clamp<hsize_t>(static_cast<hsize_t>(kChecksumChunkBytes / element_bytes), 1, n);
    if (H5Pset_chunk(dcpl.get(), 1, &chunk) < 0 || H5Pset_fletcher32(dcpl.get()) < 0 ||
        !SetNanFill(dcpl.get()))
      return Handle();
  }
  return dcpl;
}

// Shortest text that reads back as the same double ("250", "0.002").
std::string Num(double v) { return fmt::format("{}", v); }

using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

herr_t FirstMessage(unsigned /*n*/, const H5E_error2_t* err, void* data) {
  auto* out = static_cast<std::string*>(data);
  if (out->empty() && err->desc != nullptr) *out = err->desc;
  return 0;
}

// Chunks bigger than HDF5's default 1 MiB cache would be read-modified-written on every partial
// append, so give each dataset room for a couple of its chunks.
Handle AccessList(int64_t chunk_bytes) {
  Handle dapl(H5Pcreate(H5P_DATASET_ACCESS), H5Pclose);
  if (dapl.valid() && chunk_bytes > 0) {
    const size_t bytes = std::max<size_t>(size_t{1} << 20, 2 * static_cast<size_t>(chunk_bytes));
    H5Pset_chunk_cache(dapl.get(), 521, bytes, 1.0);
  }
  return dapl;
}

// The size in bytes of the file that holds `obj` (0 when HDF5 cannot tell).
double FileBytes(hid_t obj) {
  const hid_t f = H5Iget_file_id(obj);
  hsize_t size = 0;
  if (f < 0 || H5Fget_filesize(f, &size) < 0) size = 0;
  if (f >= 0) H5Fclose(f);
  return static_cast<double>(size);
}

// The size in bytes of one element of `dataset` as stored (at least 1).
double ElementBytes(hid_t dataset) {
  Handle t(H5Dget_type(dataset), H5Tclose);
  return t.valid() ? std::max<double>(1.0, static_cast<double>(H5Tget_size(t.get()))) : 1.0;
}

std::string JoinPath(const std::string& parent, const std::string& name) {
  if (!name.empty() && name[0] == '/') return name;
  if (parent == "/" || parent.empty()) return "/" + name;
  return parent + "/" + name;
}

}  // namespace

void SilenceErrors() {
  static const bool done = [] {
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
    return true;
  }();
  (void)done;
}

std::string LastErrorMessage() {
  std::string msg;
  H5Ewalk2(H5E_DEFAULT, H5E_WALK_UPWARD, &FirstMessage, &msg);
  H5Eclear2(H5E_DEFAULT);
  return msg;
}

bool Handle::Close() {
  if (id_ < 0 || closer_ == nullptr) {
    id_ = H5I_INVALID_HID;
    return true;
  }
  const herr_t r = closer_(id_);
  id_ = H5I_INVALID_HID;
  return r >= 0;
}

Handle Dataspace(const std::vector<hsize_t>& dims, const std::vector<hsize_t>& max_dims,
                 ErrorKind kind, const std::string& where) {
  Handle s(H5Screate_simple(static_cast<int>(dims.size()), dims.data(),
                            max_dims.empty() ? nullptr : max_dims.data()),
           H5Sclose);
  if (!s.valid())
    throw Error(kind, where + ": cannot create HDF5 dataspace: " + LastErrorMessage());
  return s;
}

Handle ScalarSpace(ErrorKind kind, const std::string& where) {
  Handle s(H5Screate(H5S_SCALAR), H5Sclose);
  if (!s.valid())
    throw Error(kind, where + ": cannot create HDF5 dataspace: " + LastErrorMessage());
  return s;
}

Handle StringType(ErrorKind kind, const std::string& where) {
  Handle t(H5Tcopy(H5T_C_S1), H5Tclose);
  if (!t.valid() || H5Tset_size(t.get(), H5T_VARIABLE) < 0 ||
      H5Tset_cset(t.get(), H5T_CSET_UTF8) < 0) {
    throw Error(kind, where + ": cannot create HDF5 string type: " + LastErrorMessage());
  }
  return t;
}

namespace {

// H5Aget_name_by_idx or H5Lget_name_by_idx: the name of an object's attribute or a group's link
// by its index.
using NameByIndexFunction = ssize_t (*)(hid_t, const char*, H5_index_t, H5_iter_order_t, hsize_t,
                                        char*, size_t, hid_t);

// The names of the `count` attributes or links of `o` in name order, read with `name_by_index`;
// o.Fail(failure) when HDF5 cannot give one of them.
std::vector<std::string> NamesByIndex(const Object& o, hsize_t count,
                                      NameByIndexFunction name_by_index,
                                      const std::string& failure) {
  std::vector<std::string> names;
  for (hsize_t i = 0; i < count; ++i) {
    const ssize_t len =
        name_by_index(o.id(), ".", H5_INDEX_NAME, H5_ITER_INC, i, nullptr, 0, H5P_DEFAULT);
    if (len < 0) o.Fail(failure);
    std::string n(static_cast<size_t>(len) + 1, '\0');
    name_by_index(o.id(), ".", H5_INDEX_NAME, H5_ITER_INC, i, n.data(), n.size(), H5P_DEFAULT);
    n.resize(static_cast<size_t>(len));
    names.push_back(n);
  }
  return names;
}

// A block of rows of a 2-D dataset: the dataset's file dataspace with the block selected and the
// memory dataspace of the block.
struct RowBlockSpaces {
  Handle file;
  Handle memory;
};

// The spaces of rows [first, first + rows) of all `cols` columns of `dataset`; nullopt when HDF5
// cannot select them (the memory space is made only after, throwing `kind` at `where`).
std::optional<RowBlockSpaces> SelectRows(hid_t dataset, int64_t first, int64_t rows, int64_t cols,
                                         ErrorKind kind, const std::string& where) {
  Handle file(H5Dget_space(dataset), H5Sclose);
  const hsize_t start[2] = {static_cast<hsize_t>(first), 0};
  const hsize_t cnt[2] = {static_cast<hsize_t>(rows), static_cast<hsize_t>(cols)};
  if (!file.valid() ||
      H5Sselect_hyperslab(file.get(), H5S_SELECT_SET, start, nullptr, cnt, nullptr) < 0) {
    return std::nullopt;
  }
  Handle memory = Dataspace({cnt[0], cnt[1]}, {}, kind, where);
  return RowBlockSpaces{std::move(file), std::move(memory)};
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Object

std::string Object::Where() const {
  if (path_.empty() || path_ == "/") return file_;
  return file_ + ":" + path_;
}

std::string Object::WhereAttr(const std::string& name) const {
  if (path_.empty() || path_ == "/") return file_ + ": root attribute '" + name + "'";
  return file_ + ":" + path_ + " attribute '" + name + "'";
}

void Object::Fail(const std::string& what, bool hdf5) const {
  std::string msg = Where() + ": " + what;
  if (hdf5) {
    const std::string detail = LastErrorMessage();
    if (!detail.empty()) msg += " (HDF5: " + detail + ")";
  }
  throw Error(kind_, msg);
}

void Object::Close() {
  if (!h_.Close()) Fail("cannot close; the file may be incomplete");
}

bool Object::HasAttribute(const std::string& name) const {
  const htri_t r = H5Aexists(id(), name.c_str());
  if (r < 0) Fail("cannot query attribute '" + name + "'");
  return r > 0;
}

AttrKind Object::AttributeKind(const std::string& name) const {
  if (!HasAttribute(name)) return AttrKind::kMissing;
  Handle a(H5Aopen(id(), name.c_str(), H5P_DEFAULT), H5Aclose);
  if (!a.valid()) Fail("cannot open attribute '" + name + "'");
  Handle t(H5Aget_type(a.get()), H5Tclose);
  switch (H5Tget_class(t.get())) {
    case H5T_STRING:
      return AttrKind::kString;
    case H5T_INTEGER:
      return AttrKind::kInteger;
    case H5T_FLOAT:
      return AttrKind::kFloat;
    default:
      return AttrKind::kOther;
  }
}

std::vector<std::string> Object::AttributeNames() const {
  H5O_info_t info;
  if (H5Oget_info(id(), &info) < 0) Fail("cannot list attributes");
  return NamesByIndex(*this, info.num_attrs, &H5Aget_name_by_idx, "cannot list attributes");
}

namespace {

// Creates (replacing) an attribute and writes `data` of `type`.
void WriteAttr(const Object& o, const std::string& name, hid_t file_type, hid_t mem_type,
               hid_t space, const void* data, bool write) {
  if (o.HasAttribute(name) && H5Adelete(o.id(), name.c_str()) < 0) {
    o.Fail("cannot replace attribute '" + name + "'");
  }
  Handle a(H5Acreate2(o.id(), name.c_str(), file_type, space, H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
  if (!a.valid()) o.Fail("cannot create attribute '" + name + "'");
  if (write && H5Awrite(a.get(), mem_type, data) < 0)
    o.Fail("cannot write attribute '" + name + "'");
  if (!a.Close()) o.Fail("cannot close attribute '" + name + "'");
}

struct OpenedAttr {
  Handle attr, type, space;
  hssize_t points = 0;
};

OpenedAttr OpenAttr(const Object& o, const std::string& name) {
  if (!o.HasAttribute(name)) throw Error(o.kind(), o.WhereAttr(name) + " is missing");
  OpenedAttr r;
  r.attr = Handle(H5Aopen(o.id(), name.c_str(), H5P_DEFAULT), H5Aclose);
  if (!r.attr.valid()) o.Fail("cannot open attribute '" + name + "'");
  r.type = Handle(H5Aget_type(r.attr.get()), H5Tclose);
  r.space = Handle(H5Aget_space(r.attr.get()), H5Sclose);
  if (!r.type.valid() || !r.space.valid()) o.Fail("cannot read attribute '" + name + "'");
  r.points = H5Sget_simple_extent_npoints(r.space.get());
  // A null dataspace (h5py.Empty) holds no elements.
  if (H5Sget_simple_extent_type(r.space.get()) == H5S_NULL) r.points = 0;
  // Every element takes at least a byte of the file: more is a damaged dataspace, refused
  // before anything is allocated for it.
  if (o.kind() == ErrorKind::kInput && static_cast<double>(r.points) > FileBytes(o.id())) {
    throw Error(o.kind(), o.WhereAttr(name) + " claims " + std::to_string(r.points) +
                              " values, more than the file holds (the file is damaged)");
  }
  return r;
}

// Reads `points` strings of the string type `ftype` through `read` (H5Aread or H5Dread).
template <typename ReadFn>
std::vector<std::string> ReadStringData(hid_t ftype, hid_t space, hssize_t points, ErrorKind kind,
                                        const std::string& where, ReadFn read) {
  std::vector<std::string> out;
  if (points <= 0) return out;
  out.reserve(static_cast<size_t>(points));
  const htri_t variable = H5Tis_variable_str(ftype);
  if (variable < 0) throw Error(kind, where + ": cannot inspect string type");
  if (variable > 0) {
    Handle mt = StringType(kind, where);
    H5Tset_cset(mt.get(), H5Tget_cset(ftype));
    std::vector<char*> buf(static_cast<size_t>(points), nullptr);
    if (read(mt.get(), buf.data()) < 0) {
      throw Error(kind, where + ": cannot read strings: " + LastErrorMessage());
    }
    for (char* s : buf) out.emplace_back(s != nullptr ? s : "");
    H5Dvlen_reclaim(mt.get(), space, H5P_DEFAULT, buf.data());
  } else {
    const size_t size = H5Tget_size(ftype);
    Handle mt(H5Tcopy(ftype), H5Tclose);
    std::vector<char> buf(size * static_cast<size_t>(points) + 1, '\0');
    if (read(mt.get(), buf.data()) < 0) {
      throw Error(kind, where + ": cannot read strings: " + LastErrorMessage());
    }
    const bool space_pad = H5Tget_strpad(ftype) == H5T_STR_SPACEPAD;
    for (hssize_t i = 0; i < points; ++i) {
      const char* p = buf.data() + static_cast<size_t>(i) * size;
      std::string s(p, strnlen(p, size));
      if (space_pad) s.erase(s.find_last_not_of(' ') + 1);
      out.push_back(std::move(s));
    }
  }
  return out;
}

}  // namespace

void Object::SetString(const std::string& name, const std::string& value) const {
  Handle t = StringType(kind_, WhereAttr(name));
  Handle s = ScalarSpace(kind_, WhereAttr(name));
  const char* p = value.c_str();
  WriteAttr(*this, name, t.get(), t.get(), s.get(), &p, true);
}

void Object::SetStrings(const std::string& name, const std::vector<std::string>& values) const {
  Handle t = StringType(kind_, WhereAttr(name));
  Handle s = Dataspace({values.size()}, {}, kind_, WhereAttr(name));
  std::vector<const char*> ptrs;
  ptrs.reserve(values.size());
  for (const auto& v : values) ptrs.push_back(v.c_str());
  WriteAttr(*this, name, t.get(), t.get(), s.get(), ptrs.data(), !values.empty());
}

void Object::SetDouble(const std::string& name, double value) const {
  Handle s = ScalarSpace(kind_, WhereAttr(name));
  WriteAttr(*this, name, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, s.get(), &value, true);
}

void Object::SetInt(const std::string& name, int64_t value) const {
  Handle s = ScalarSpace(kind_, WhereAttr(name));
  WriteAttr(*this, name, H5T_STD_I64LE, H5T_NATIVE_INT64, s.get(), &value, true);
}

std::string Object::GetString(const std::string& name) const {
  std::vector<std::string> v = GetStrings(name);
  if (v.size() != 1) {
    throw Error(kind_,
                WhereAttr(name) + ": expected one string, found " + std::to_string(v.size()));
  }
  return v[0];
}

std::vector<std::string> Object::GetStrings(const std::string& name) const {
  OpenedAttr a = OpenAttr(*this, name);
  if (H5Tget_class(a.type.get()) != H5T_STRING) {
    throw Error(kind_, WhereAttr(name) + ": expected text, found a number or other type");
  }
  hid_t attr = a.attr.get();
  return ReadStringData(a.type.get(), a.space.get(), a.points, kind_, WhereAttr(name),
                        [attr](hid_t mt, void* buf) { return H5Aread(attr, mt, buf); });
}

double Object::GetDouble(const std::string& name) const {
  OpenedAttr a = OpenAttr(*this, name);
  const H5T_class_t c = H5Tget_class(a.type.get());
  if (c != H5T_FLOAT && c != H5T_INTEGER) {
    throw Error(kind_, WhereAttr(name) + ": expected a number, found " +
                           (c == H5T_STRING ? "text" : "another type"));
  }
  if (a.points != 1) {
    throw Error(kind_,
                WhereAttr(name) + ": expected one number, found " + std::to_string(a.points));
  }
  double v = 0;
  if (H5Aread(a.attr.get(), H5T_NATIVE_DOUBLE, &v) < 0)
    Fail("cannot read attribute '" + name + "'");
  return v;
}

int64_t Object::GetInt(const std::string& name) const {
  OpenedAttr a = OpenAttr(*this, name);
  const H5T_class_t c = H5Tget_class(a.type.get());
  if (a.points != 1 || (c != H5T_FLOAT && c != H5T_INTEGER)) {
    throw Error(kind_, WhereAttr(name) + ": expected one integer");
  }
  if (c == H5T_INTEGER) {
    int64_t v = 0;
    if (H5Aread(a.attr.get(), H5T_NATIVE_INT64, &v) < 0) {
      Fail("cannot read attribute '" + name + "'");
    }
    return v;
  }
  // MATLAB's h5writeatt stores numbers as double; accept whole values.
  double v = 0;
  if (H5Aread(a.attr.get(), H5T_NATIVE_DOUBLE, &v) < 0)
    Fail("cannot read attribute '" + name + "'");
  if (!(std::abs(v) < 9.0e15) || v != std::floor(v)) {
    throw Error(kind_, WhereAttr(name) + ": expected an integer, got " + Num(v));
  }
  return static_cast<int64_t>(v);
}

std::string Object::GetString(const std::string& name, const std::string& fallback) const {
  return HasAttribute(name) ? GetString(name) : fallback;
}

double Object::GetDouble(const std::string& name, double fallback) const {
  return HasAttribute(name) ? GetDouble(name) : fallback;
}

// ---------------------------------------------------------------------------------------------
// Dataset

int Dataset::rank() const {
  Handle s(H5Dget_space(id()), H5Sclose);
  const int r = s.valid() ? H5Sget_simple_extent_ndims(s.get()) : -1;
  if (r < 0) Fail("cannot read the dataset's shape");
  return r;
}

std::vector<hsize_t> Dataset::dims() const {
  Handle s(H5Dget_space(id()), H5Sclose);
  const int r = s.valid() ? H5Sget_simple_extent_ndims(s.get()) : -1;
  if (r < 0) Fail("cannot read the dataset's shape");
  std::vector<hsize_t> d(static_cast<size_t>(r));
  if (r > 0) H5Sget_simple_extent_dims(s.get(), d.data(), nullptr);
  if (kind_ == ErrorKind::kInput && H5Sget_simple_extent_type(s.get()) != H5S_NULL) {
    // A shape no file of this size can hold is a damaged dataspace (or data never written):
    // refused here, before a reader sizes a matrix from it.
    double bytes = ElementBytes(id());
    for (hsize_t n : d) bytes *= static_cast<double>(n);
    const double file_bytes = FileBytes(id());
    if (bytes > kMaxStoredExpansion * file_bytes + kPlausibleSlackBytes) {
      std::string shape;
      for (hsize_t n : d) shape += (shape.empty() ? "" : " x ") + std::to_string(n);
      Fail("claims shape " + shape + " (" + fmt::format("{:.3g}", bytes) +
               " bytes), more than a file of " + fmt::format("{:.0f}", file_bytes) +
               " bytes can hold (the file is damaged)",
           false);
    }
  }
  return d;
}

int64_t Dataset::rows() const {
  const auto d = dims();
  return d.empty() ? 1 : static_cast<int64_t>(d[0]);
}

int64_t Dataset::cols() const {
  const auto d = dims();
  return d.size() < 2 ? 1 : static_cast<int64_t>(d[1]);
}

bool Dataset::IsNumeric() const {
  Handle t(H5Dget_type(id()), H5Tclose);
  const H5T_class_t c = H5Tget_class(t.get());
  return c == H5T_FLOAT || c == H5T_INTEGER;
}

bool Dataset::IsString() const {
  Handle t(H5Dget_type(id()), H5Tclose);
  return H5Tget_class(t.get()) == H5T_STRING;
}

std::string Dataset::TypeName() const {
  Handle t(H5Dget_type(id()), H5Tclose);
  const size_t bits = 8 * H5Tget_size(t.get());
  switch (H5Tget_class(t.get())) {
    case H5T_FLOAT:
      return "float" + std::to_string(bits);
    case H5T_INTEGER:
      return (H5Tget_sign(t.get()) == H5T_SGN_NONE ? "uint" : "int") + std::to_string(bits);
    case H5T_STRING:
      return "string";
    case H5T_COMPOUND:
      return "compound";
    case H5T_ENUM:
      return "enum";
    case H5T_ARRAY:
      return "array";
    case H5T_VLEN:
      return "vlen";
    case H5T_OPAQUE:
      return "opaque";
    case H5T_REFERENCE:
      return "reference";
    default:
      return "other";
  }
}

int64_t Dataset::ChunkRows() const {
  Handle p(H5Dget_create_plist(id()), H5Pclose);
  if (!p.valid() || H5Pget_layout(p.get()) != H5D_CHUNKED) return 0;
  hsize_t chunk[H5S_MAX_RANK] = {0};
  const int r = H5Pget_chunk(p.get(), H5S_MAX_RANK, chunk);
  return r > 0 ? static_cast<int64_t>(chunk[0]) : 0;
}

std::vector<std::string> Dataset::Filters() const {
  std::vector<std::string> out;
  Handle p(H5Dget_create_plist(id()), H5Pclose);
  if (!p.valid()) return out;
  const int n = H5Pget_nfilters(p.get());
  for (int i = 0; i < n; ++i) {
    unsigned flags = 0;
    size_t nelmts = 0;
    unsigned filter_config = 0;
    char name[64] = {0};
    const H5Z_filter_t f = H5Pget_filter2(p.get(), static_cast<unsigned>(i), &flags, &nelmts,
                                          nullptr, sizeof(name), name, &filter_config);
    if (f == H5Z_FILTER_DEFLATE) {
      out.emplace_back("deflate");
    } else if (f == H5Z_FILTER_SHUFFLE) {
      out.emplace_back("shuffle");
    } else if (f == H5Z_FILTER_FLETCHER32) {
      out.emplace_back("fletcher32");
    } else {
      out.emplace_back(name[0] != '\0' ? name : "filter " + std::to_string(f));
    }
  }
  return out;
}

Eigen::MatrixXd Dataset::ReadMatrix() const {
  const auto d = dims();
  if (d.size() > 2)
    Fail("expected a 1-D or 2-D dataset, found " + std::to_string(d.size()) + "-D", false);
  if (!IsNumeric()) Fail("expected numbers, found " + TypeName(), false);
  const double rows = d.empty() ? 1.0 : static_cast<double>(d[0]);
  const double cols = d.size() < 2 ? 1.0 : static_cast<double>(d[1]);
  // dims() bounds the shape by the file's size; the values must also come from what this
  // dataset stores, so a shape beyond that is refused before anything is allocated (found by
  // fuzz/hdf5_fuzz.cc: 51 GB).
  const double stored = static_cast<double>(H5Dget_storage_size(id()));
  if (rows * cols * ElementBytes(id()) > kMaxStoredExpansion * stored + kPlausibleSlackBytes) {
    Fail(fmt::format("declares {:.0f} x {:.0f} values but stores {:.0f} bytes (a damaged file)",
                     rows, cols, stored),
         false);
  }
  const auto r = static_cast<int64_t>(rows);
  const auto c = static_cast<int64_t>(cols);
  Eigen::MatrixXd out(r, c);
  if (r * c == 0) return out;
  RowMajor buf(r, c);
  if (H5Dread(id(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, buf.data()) < 0) {
    Fail("cannot read the dataset");
  }
  out = buf;
  return out;
}

void Dataset::ReadRows(int64_t first, int64_t count, Eigen::MatrixXd* out,
                       std::vector<double>* buffer) const {
  const auto d = dims();
  if (d.size() != 2) Fail("expected a 2-D dataset (time x channel)", false);
  const int64_t nr = static_cast<int64_t>(d[0]);
  const int64_t nc = static_cast<int64_t>(d[1]);
  if (first < 0 || count < 0 || first + count > nr) {
    Fail("rows " + std::to_string(first) + ".." + std::to_string(first + count) +
             " are outside the dataset's " + std::to_string(nr) + " rows",
         false);
  }
  if (out->rows() != count || out->cols() != nc) out->resize(count, nc);
  if (count * nc == 0) return;
  buffer->resize(static_cast<size_t>(count * nc));
  const std::optional<RowBlockSpaces> spaces = SelectRows(id(), first, count, nc, kind_, Where());
  if (!spaces) Fail("cannot select rows");
  if (H5Dread(id(), H5T_NATIVE_DOUBLE, spaces->memory.get(), spaces->file.get(), H5P_DEFAULT,
              buffer->data()) < 0) {
    Fail("cannot read rows " + std::to_string(first) + ".." + std::to_string(first + count));
  }
  *out = Eigen::Map<const RowMajor>(buffer->data(), count, nc);
}

void Dataset::WriteRows(int64_t first, const Eigen::Ref<const Eigen::MatrixXd>& block,
                        std::vector<double>* buffer) const {
  const int64_t n = block.rows();
  const int64_t nc = block.cols();
  if (n * nc == 0) return;
  buffer->resize(static_cast<size_t>(n * nc));
  Eigen::Map<RowMajor>(buffer->data(), n, nc) = block;
  const std::optional<RowBlockSpaces> spaces = SelectRows(id(), first, n, nc, kind_, Where());
  if (!spaces) Fail("cannot select rows for writing");
  if (H5Dwrite(id(), H5T_NATIVE_DOUBLE, spaces->memory.get(), spaces->file.get(), H5P_DEFAULT,
               buffer->data()) < 0) {
    Fail("cannot write rows " + std::to_string(first) + ".." + std::to_string(first + n));
  }
}

void Dataset::Resize(int64_t rows) const {
  auto d = dims();
  if (d.size() != 2) Fail("expected a 2-D dataset", false);
  d[0] = static_cast<hsize_t>(rows);
  if (H5Dset_extent(id(), d.data()) < 0) Fail("cannot extend to " + std::to_string(rows) + " rows");
}

void Dataset::AppendRows(const Eigen::Ref<const Eigen::MatrixXd>& block,
                         std::vector<double>* buffer) const {
  const auto d = dims();
  if (d.size() != 2 || static_cast<int64_t>(d[1]) != block.cols()) {
    Fail("appended block has " + std::to_string(block.cols()) + " columns, expected " +
             std::to_string(d.size() == 2 ? static_cast<int64_t>(d[1]) : -1),
         false);
  }
  const int64_t first = static_cast<int64_t>(d[0]);
  Resize(first + block.rows());
  WriteRows(first, block, buffer);
}

std::vector<std::string> Dataset::ReadStrings() const {
  (void)dims();  // refuses a shape the file cannot hold
  Handle t(H5Dget_type(id()), H5Tclose);
  Handle s(H5Dget_space(id()), H5Sclose);
  if (!t.valid() || !s.valid()) Fail("cannot read the dataset's type");
  if (H5Tget_class(t.get()) != H5T_STRING) Fail("expected strings, found " + TypeName(), false);
  hssize_t points = H5Sget_simple_extent_npoints(s.get());
  if (H5Sget_simple_extent_type(s.get()) == H5S_NULL) points = 0;
  hid_t ds = id();
  return ReadStringData(t.get(), s.get(), points, kind_, Where(), [ds](hid_t mt, void* buf) {
    return H5Dread(ds, mt, H5S_ALL, H5S_ALL, H5P_DEFAULT, buf);
  });
}

// ---------------------------------------------------------------------------------------------
// Location

std::string Location::Child(const std::string& name) const { return JoinPath(path_, name); }

bool Location::Has(const std::string& name) const {
  // H5Lexists fails (rather than answering false) when an intermediate group is missing, so
  // walk the path one component at a time.
  std::string prefix;
  size_t pos = 0;
  if (!name.empty() && name[0] == '/') {
    prefix = "/";
    pos = 1;
  }
  while (pos <= name.size()) {
    size_t next = name.find('/', pos);
    if (next == std::string::npos) next = name.size();
    if (next > pos) {
      if (!prefix.empty() && prefix.back() != '/') prefix += '/';
      prefix += name.substr(pos, next - pos);
      // 0 is "no such link" (or a dangling soft link); a negative answer is HDF5 failing to
      // read the group's links or the object's header (a checksum that does not match): in a
      // file being read that is damage, reported, not taken for absence.
      const htri_t r = H5Lexists(id(), prefix.c_str(), H5P_DEFAULT);
      if (r < 0 && kind_ == ErrorKind::kInput) Fail("cannot look up '" + prefix + "'");
      if (r <= 0) {
        H5Eclear2(H5E_DEFAULT);
        return false;
      }
      const htri_t obj = H5Oexists_by_name(id(), prefix.c_str(), H5P_DEFAULT);
      if (obj < 0 && kind_ == ErrorKind::kInput) Fail("cannot open '" + prefix + "'");
      if (obj <= 0) {
        H5Eclear2(H5E_DEFAULT);
        return false;
      }
    }
    pos = next + 1;
  }
  return !prefix.empty();
}

namespace {

// The kind of the existing object `name` of `at`; in a file being read, an object that exists
// but cannot be opened is damage (at.Fail), elsewhere H5I_BADID.
H5I_type_t ObjectType(const Location& at, const std::string& name) {
  Handle o(H5Oopen(at.id(), name.c_str(), H5P_DEFAULT), H5Oclose);
  if (!o.valid()) {
    if (at.kind() == ErrorKind::kInput) at.Fail("cannot open '" + name + "'");
    H5Eclear2(H5E_DEFAULT);
    return H5I_BADID;
  }
  return H5Iget_type(o.get());
}

}  // namespace

bool Location::HasGroup(const std::string& name) const {
  return Has(name) && ObjectType(*this, name) == H5I_GROUP;
}

bool Location::HasDataset(const std::string& name) const {
  return Has(name) && ObjectType(*this, name) == H5I_DATASET;
}

std::vector<std::string> Location::Children() const {
  H5G_info_t info;
  if (H5Gget_info(id(), &info) < 0) Fail("cannot list the group");
  return NamesByIndex(*this, info.nlinks, &H5Lget_name_by_idx, "cannot list the group");
}

void Location::Remove(const std::string& name) const {
  if (H5Ldelete(id(), name.c_str(), H5P_DEFAULT) < 0) Fail("cannot remove '" + name + "'");
}

Group Location::CreateGroup(const std::string& name) const {
  Handle g(H5Gcreate2(id(), name.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Gclose);
  if (!g.valid()) Fail("cannot create group '" + name + "'");
  return Group(std::move(g), file_, Child(name), kind_);
}

namespace {

// H5Gopen2 or H5Dopen2: opens a group or a dataset by name.
using OpenFunction = hid_t (*)(hid_t, const char*, hid_t);

// The existing group or dataset `name` of `at` as a Child (Group or Dataset): `what` ("group",
// "dataset") names it in the messages, `exists` says whether it is there, `open` and `close`
// are HDF5's opener and closer of that kind of object.
template <typename Child>
Child OpenChild(const Location& at, const std::string& name, bool exists, const char* what,
                OpenFunction open, Handle::Closer close) {
  if (!exists) {
    throw Error(at.kind(), at.file() + ": missing " + what + " " + at.Child(name));
  }
  Handle h(open(at.id(), name.c_str(), H5P_DEFAULT), close);
  if (!h.valid()) at.Fail("cannot open " + std::string(what) + " '" + name + "'");
  return Child(std::move(h), at.file(), at.Child(name), at.kind());
}

}  // namespace

Group Location::OpenGroup(const std::string& name) const {
  return OpenChild<Group>(*this, name, HasGroup(name), "group", &H5Gopen2, H5Gclose);
}

Dataset Location::OpenDataset(const std::string& name) const {
  return OpenChild<Dataset>(*this, name, HasDataset(name), "dataset", &H5Dopen2, H5Dclose);
}

Dataset Location::CreateMatrix(const std::string& name, int64_t rows, int64_t cols,
                               const MatrixLayout& layout) const {
  const std::string where = file_ + ":" + Child(name);
  assert(rows >= 0 && cols >= 0 && layout.chunk_rows >= 1);
  assert(!layout.extensible || layout.chunked);
  const bool chunked = layout.chunked || layout.extensible || layout.compression > 0;
  std::vector<hsize_t> dims = {static_cast<hsize_t>(rows), static_cast<hsize_t>(cols)};
  std::vector<hsize_t> max_dims = dims;
  if (layout.extensible) max_dims[0] = H5S_UNLIMITED;
  // A chunk needs at least one element along every axis, so a zero-column dataset gets a
  // column axis that may grow to 1; its shape is still (N, 0).
  if (chunked && cols == 0) max_dims[1] = 1;
  Handle space = Dataspace(dims, max_dims, kind_, where);
  Handle dcpl(H5Pcreate(H5P_DATASET_CREATE), H5Pclose);
  if (!dcpl.valid()) Fail("cannot create dataset properties for '" + name + "'");
  int64_t chunk_bytes = 0;
  if (chunked) {
    const int64_t chunk_rows = layout.extensible
                                   ? layout.chunk_rows
                                   : std::max<int64_t>(1, std::min(layout.chunk_rows, rows));
    const hsize_t chunk[2] = {static_cast<hsize_t>(chunk_rows),
                              static_cast<hsize_t>(std::max<int64_t>(cols, 1))};
    chunk_bytes = chunk_rows * std::max<int64_t>(cols, 1) * 8;
    if (H5Pset_chunk(dcpl.get(), 2, chunk) < 0) Fail("cannot set chunking for '" + name + "'");
    if (layout.compression > 0) {
      if (H5Zfilter_avail(H5Z_FILTER_DEFLATE) <= 0) {
        throw Error(kind_, where + ": this HDF5 library has no deflate filter; use compression 0");
      }
      if (H5Pset_shuffle(dcpl.get()) < 0 ||
          H5Pset_deflate(dcpl.get(), static_cast<unsigned>(layout.compression)) < 0) {
        Fail("cannot set compression for '" + name + "'");
      }
    }
    // Last in the pipeline, so it checks the bytes as stored: a damaged chunk is an error on
    // reading, not a wrong number. The chunk index (a v1 B-tree) has no checksum; a damaged key
    // hides a chunk, which then reads as the fill value: NaN, which every reader refuses.
    if (H5Pset_fletcher32(dcpl.get()) < 0 || !SetNanFill(dcpl.get()))
      Fail("cannot set the checksum for '" + name + "'");
  }
  Handle dapl = AccessList(chunk_bytes);
  Handle d(H5Dcreate2(id(), name.c_str(), H5T_IEEE_F64LE, space.get(), H5P_DEFAULT, dcpl.get(),
                      dapl.get()),
           H5Dclose);
  if (!d.valid()) Fail("cannot create dataset '" + name + "'");
  return Dataset(std::move(d), file_, Child(name), kind_);
}

Dataset Location::WriteMatrix(const std::string& name, const Eigen::Ref<const Eigen::MatrixXd>& m,
                              const MatrixLayout& layout) const {
  MatrixLayout fixed = layout;
  fixed.extensible = false;
  // Even a small fixed matrix is stored in chunks (of at most kChecksumChunkBytes), because only
  // chunked data carries the Fletcher-32 checksum; an empty one has nothing to check.
  if (!fixed.chunked && m.size() > 0) {
    fixed.chunked = true;
    fixed.chunk_rows = std::clamp<int64_t>(kChecksumChunkBytes / (8 * m.cols()), 1, m.rows());
  }
  Dataset d = CreateMatrix(name, m.rows(), m.cols(), fixed);
  std::vector<double> buffer;
  d.WriteRows(0, m, &buffer);
  return d;
}

Eigen::MatrixXd Location::ReadMatrix(const std::string& name) const {
  return OpenDataset(name).ReadMatrix();
}

Dataset Location::WriteVector(const std::string& name,
                              const Eigen::Ref<const Eigen::VectorXd>& v) const {
  const std::string where = file_ + ":" + Child(name);
  Handle s = Dataspace({static_cast<hsize_t>(v.size())}, {}, kind_, where);
  Handle dcpl = ChecksummedList(static_cast<hsize_t>(v.size()), 8);
  if (!dcpl.valid()) Fail("cannot create dataset properties for '" + name + "'");
  Handle d(
      H5Dcreate2(id(), name.c_str(), H5T_IEEE_F64LE, s.get(), H5P_DEFAULT, dcpl.get(), H5P_DEFAULT),
      H5Dclose);
  if (!d.valid()) Fail("cannot create dataset '" + name + "'");
  if (v.size() > 0) {
    const Eigen::VectorXd copy = v;  // contiguous
    if (H5Dwrite(d.get(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, copy.data()) < 0) {
      Fail("cannot write dataset '" + name + "'");
    }
  }
  return Dataset(std::move(d), file_, Child(name), kind_);
}

Eigen::VectorXd Location::ReadVector(const std::string& name) const {
  const Dataset d = OpenDataset(name);
  if (d.rank() > 2 ||
      (d.rank() == 2 && d.rows() != 1 && d.cols() != 1 && d.rows() * d.cols() != 0)) {
    d.Fail("expected a 1-D dataset, got shape " + ShapeText(d.rows(), d.cols()), false);
  }
  const Eigen::MatrixXd m = d.ReadMatrix();
  return Eigen::Map<const Eigen::VectorXd>(m.data(), m.size());
}

Dataset Location::WriteStrings(const std::string& name,
                               const std::vector<std::string>& values) const {
  const std::string where = file_ + ":" + Child(name);
  Handle t = StringType(kind_, where);
  Handle s = Dataspace({values.size()}, {}, kind_, where);
  // Contiguous: HDF5 applies no filter (so no checksum) to variable-length data.
  Handle d(H5Dcreate2(id(), name.c_str(), t.get(), s.get(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
           H5Dclose);
  if (!d.valid()) Fail("cannot create dataset '" + name + "'");
  if (!values.empty()) {
    std::vector<const char*> ptrs;
    ptrs.reserve(values.size());
    for (const auto& v : values) ptrs.push_back(v.c_str());
    if (H5Dwrite(d.get(), t.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, ptrs.data()) < 0) {
      Fail("cannot write dataset '" + name + "'");
    }
  }
  return Dataset(std::move(d), file_, Child(name), kind_);
}

std::vector<std::string> Location::ReadStrings(const std::string& name) const {
  return OpenDataset(name).ReadStrings();
}

// ---------------------------------------------------------------------------------------------
// File

bool File::IsHdf5(const std::string& path) {
  SilenceErrors();
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) return false;
  const htri_t r = H5Fis_hdf5(path.c_str());
  H5Eclear2(H5E_DEFAULT);
  return r > 0;
}

File::File(const std::string& path, Mode mode, const std::string& display) {
  SilenceErrors();
  file_ = display.empty() ? path : display;
  path_ = "/";
  if (mode == Mode::kRead || mode == Mode::kModify) {
    kind_ = mode == Mode::kRead ? ErrorKind::kInput : ErrorKind::kOutput;
    std::error_code ec;
    if (!std::filesystem::exists(path, ec)) throw InputError(file_ + ": no such file");
    if (std::filesystem::is_directory(path, ec)) {
      throw InputError(file_ + ": is a directory, expected an HDF5 file");
    }
    if (access(path.c_str(), R_OK) != 0) {
      throw InputError(file_ + ": cannot be read: " + std::strerror(errno));
    }
    const htri_t is = H5Fis_hdf5(path.c_str());
    if (is <= 0) {
      H5Eclear2(H5E_DEFAULT);
      throw InputError(file_ + ": not an HDF5 file (no HDF5 signature)");
    }
    Handle f(
        H5Fopen(path.c_str(), mode == Mode::kRead ? H5F_ACC_RDONLY : H5F_ACC_RDWR, H5P_DEFAULT),
        H5Fclose);
    if (!f.valid()) {
      throw InputError(file_ + ": cannot open HDF5 file: " + LastErrorMessage());
    }
    h_ = std::move(f);
  } else {
    kind_ = ErrorKind::kOutput;
    // SEMI: closing the file fails while objects in it are still open, instead of silently
    // deferring the final write past the point where the writer renames the file into place.
    // The 1.8 file format (superblock 2, object headers 2): HDF5 checks a checksum on every
    // piece of metadata it reads back, so a damaged file is refused rather than misread; HDF5
    // 1.8 and later (h5py, MATLAB R2011a and later) read it.
    Handle fapl(H5Pcreate(H5P_FILE_ACCESS), H5Pclose);
    if (!fapl.valid() || H5Pset_fclose_degree(fapl.get(), H5F_CLOSE_SEMI) < 0 ||
        H5Pset_libver_bounds(fapl.get(), H5F_LIBVER_V18, H5F_LIBVER_V18) < 0) {
      throw OutputError(file_ + ": cannot set up HDF5 file access: " + LastErrorMessage());
    }
    Handle f(H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, fapl.get()), H5Fclose);
    if (!f.valid()) {
      throw OutputError(file_ + ": cannot create HDF5 file: " + LastErrorMessage());
    }
    h_ = std::move(f);
  }
}

namespace {

// Runs `read`, ignoring vibiso's errors: the walk below goes on past what it cannot read.
template <typename Read>
void Try(Read read) {
  try {
    read();
  } catch (const Error&) {
  }
}

void ReadAttributesOf(const Object& o) {
  std::vector<std::string> names;
  Try([&] { names = o.AttributeNames(); });
  for (const std::string& a : names) {
    Try([&] {
      const AttrKind k = o.AttributeKind(a);
      if (k == AttrKind::kString) {
        (void)o.GetStrings(a);
      } else if ((k == AttrKind::kInteger || k == AttrKind::kFloat) && OpenAttr(o, a).points == 1) {
        (void)o.GetDouble(a);
      }
    });
  }
}

}  // namespace

void ReadEveryAttribute(const Location& at) {
  ReadAttributesOf(at);
  std::vector<std::string> children;
  Try([&] { children = at.Children(); });
  for (const std::string& name : children) {
    Try([&] {
      if (at.HasGroup(name)) {
        ReadEveryAttribute(at.OpenGroup(name));
      } else if (at.HasDataset(name)) {
        ReadAttributesOf(at.OpenDataset(name));
      }
    });
  }
}

// ---------------------------------------------------------------------------------------------
// Shared vibiso conventions

std::string NowUtc() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof(buf), "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

Provenance CompleteProvenance(Provenance p) {
  if (p.vibiso_version.empty()) p.vibiso_version = kVersion;
  if (p.created_utc.empty()) p.created_utc = NowUtc();
  return p;
}

void SetSeriesAttributes(const Dataset& d, const std::vector<std::string>& names,
                         const std::vector<std::string>& units, double fs,
                         const std::string& description) {
  d.SetStrings("channel_names", names);
  d.SetStrings("units", units);
  if (fs > 0) d.SetDouble("sample_rate_hz", fs);
  d.SetString("description", description);
}

void WriteHeader(const File& f, const std::string& schema, int version, const Provenance& given) {
  // Every writer gets the version and the time, whether or not its caller filled them in.
  const Provenance p = CompleteProvenance(given);
  f.SetString("schema", schema);
  f.SetInt("schema_version", version);
  f.SetString("vibiso_version", p.vibiso_version);
  f.SetString("created_utc", p.created_utc);
  f.SetString("command_line", p.command_line);
  f.SetString("options", p.options);
  Group g = f.CreateGroup("provenance");
  std::vector<std::string> paths, sums;
  for (const auto& in : p.inputs) {
    paths.push_back(in.path);
    sums.push_back(in.sha256);
  }
  g.WriteStrings("input_paths", paths);
  g.WriteStrings("input_sha256", sums);
  unsigned maj = 0, min = 0, rel = 0;
  H5get_libversion(&maj, &min, &rel);
  g.SetString("hdf5_version",
              std::to_string(maj) + "." + std::to_string(min) + "." + std::to_string(rel));
}

double ReadSampleRate(const File& f) {
  const double fs = f.GetDouble("sample_rate_hz");
  if (!(fs > 0) || !std::isfinite(fs)) {
    throw InputError(f.WhereAttr("sample_rate_hz") + " must be a positive number of Hz");
  }
  return fs;
}

int CheckSchema(const File& f, const std::string& expected, int supported) {
  const std::string& path = f.file();
  switch (f.AttributeKind("schema")) {
    case AttrKind::kMissing:
      throw InputError(path +
                       ": HDF5 file but not a vibiso file: the root has no 'schema' "
                       "attribute (expected '" +
                       expected + "')");
    case AttrKind::kString:
      break;
    default:
      throw InputError(path +
                       ": HDF5 file but not a vibiso file: the root 'schema' attribute "
                       "is not text (expected '" +
                       expected + "')");
  }
  const std::string schema = f.GetString("schema");
  if (schema != expected) {
    if (schema.rfind("vibiso.", 0) == 0) {
      throw InputError(path + ": schema is '" + schema + "', expected '" + expected +
                       "' (this is another kind of vibiso file)");
    }
    throw InputError(path + ": HDF5 file but not a vibiso file: schema is '" + schema +
                     "', expected '" + expected + "'");
  }
  if (!f.HasAttribute("schema_version")) {
    throw InputError(path +
                     ": root attribute 'schema_version' is missing (expected an integer "
                     "from 1 to " +
                     std::to_string(supported) + ")");
  }
  const int64_t v = f.GetInt("schema_version");
  if (v > supported) {
    throw InputError(path + ": schema_version " + std::to_string(v) + " of '" + expected +
                     "' was written by a newer vibiso; this vibiso " + std::string(kVersion) +
                     " reads up to version " + std::to_string(supported) + ", please upgrade");
  }
  if (v < 1) {
    throw InputError(path + ": unknown schema_version " + std::to_string(v) + " of '" + expected +
                     "' (versions start at 1)");
  }
  return static_cast<int>(v);
}

Provenance ReadProvenance(const File& f) {
  Provenance p;
  p.vibiso_version = f.GetString("vibiso_version", "");
  p.created_utc = f.GetString("created_utc", "");
  p.command_line = f.GetString("command_line", "");
  p.options = f.GetString("options", "");
  if (!f.HasGroup("provenance")) return p;
  Group g = f.OpenGroup("provenance");
  std::vector<std::string> paths, sums;
  if (g.HasDataset("input_paths")) paths = g.ReadStrings("input_paths");
  if (g.HasDataset("input_sha256")) sums = g.ReadStrings("input_sha256");
  if (paths.size() != sums.size()) {
    throw InputError(f.file() + ":/provenance: input_paths has " + std::to_string(paths.size()) +
                     " entries but input_sha256 has " + std::to_string(sums.size()));
  }
  for (size_t i = 0; i < paths.size(); ++i) p.inputs.push_back({paths[i], sums[i]});
  return p;
}

// ---------------------------------------------------------------------------------------------
// State-space groups

void WriteStateSpace(const Location& where, const std::string& name, const StateSpace& model,
                     const std::string& description) {
  Group g = where.CreateGroup(name);
  g.WriteMatrix("A", model.A);
  g.WriteMatrix("B", model.B);
  g.WriteMatrix("C", model.C);
  g.WriteMatrix("D", model.D);
  g.SetDouble("dt", model.dt);
  g.SetStrings("input_names", model.input_names);
  g.SetStrings("input_units", model.input_units);
  g.SetStrings("output_names", model.output_names);
  g.SetStrings("output_units", model.output_units);
  g.SetStrings("state_names", model.state_names);
  g.SetString("description", description);
}

StateSpace ReadStateSpace(const Location& where, const std::string& name) {
  Group g = where.OpenGroup(name);
  StateSpace p;
  Eigen::MatrixXd* targets[] = {&p.A, &p.B, &p.C, &p.D};
  const char* names[] = {"A", "B", "C", "D"};
  for (int i = 0; i < 4; ++i) {
    if (!g.HasDataset(names[i])) {
      throw InputError(g.file() + ": missing dataset " + g.Child(names[i]) +
                       " (state-space matrix)");
    }
    Dataset d = g.OpenDataset(names[i]);
    if (d.rank() != 2) {
      throw InputError(d.Where() + ": expected a 2-D matrix, found " + std::to_string(d.rank()) +
                       "-D");
    }
    *targets[i] = d.ReadMatrix();
  }
  if (!g.HasAttribute("dt")) throw InputError(g.WhereAttr("dt") + " is missing");
  p.dt = g.GetDouble("dt");
  auto optional_strings = [&g](const std::string& n) {
    return g.HasAttribute(n) ? g.GetStrings(n) : std::vector<std::string>{};
  };
  p.input_names = optional_strings("input_names");
  p.input_units = optional_strings("input_units");
  p.output_names = optional_strings("output_names");
  p.output_units = optional_strings("output_units");
  p.state_names = optional_strings("state_names");
  p.Validate(g.Where());
  return p;
}

}  // namespace vibiso::h5
