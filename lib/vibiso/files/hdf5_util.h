// Thin RAII layer over the HDF5 1.10 C API, shared by every vibiso file kind (log, model, ff,
// replay; docs/hdf5-schema.md).
//
// Why hdf5_util.cc is long (about 950 lines): it is the one place that calls the HDF5 C API, so
// every handle kind, attribute type, dataset shape, chunking and error translation lives there;
// split, the pieces would share the same private helpers and error paths.
//
// What it gives:
//   - Handle: owns one hid_t and closes it with the right H5?close.
//   - File / Group (both a Location: something that holds links) and Dataset, each an Object that
//     carries attributes and knows its file path and object path for error messages
//     ("run.h5:/y: ...").
//   - Float64 matrices stored time x channel, row-major on disk (h5py shape (N, channels);
//     MATLAB h5read returns the transpose, channels x N). Chunked along time, optional
//     shuffle + deflate, optionally extensible (unlimited rows) for streaming appends by
//     hyperslab, and block reads of any row range.
//   - Damage shows as an error, not as other numbers (docs/hdf5-schema.md, "Damaged files"):
//     files are written in the 1.8 format (superblock 2, object headers 2, all metadata
//     checksummed), every non-empty float64 dataset is chunked with a Fletcher-32 checksum, a
//     link or object HDF5 cannot read in a file being read is an error rather than absent, and
//     a dataset shape or attribute size the file cannot hold is refused before anything is
//     allocated for it. Readers of whole files run first in a child process
//     (isolated_read.h), which turns a crash or hang inside libhdf5 into an error.
//   - Attributes: scalar UTF-8 variable-length strings, 1-D arrays of them (h5py reads str /
//     numpy object arrays of str; MATLAB h5readatt returns char / cellstr), float64 and int64.
//   - Existence checks and child listing.
//
// Every failure throws vibiso::Error naming "<file>:<object>" and what failed; the kind is
// kInput for files opened for reading and kOutput for files being written. HDF5's own error-stack
// printing is switched off (SilenceErrors(), called by every File constructor); the innermost
// HDF5 message is appended to ours instead.
#pragma once

#include <hdf5.h>

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "vibiso/core/error.h"
#include "vibiso/core/log.h"
#include "vibiso/core/state_space.h"

namespace vibiso::h5 {

// Turns off HDF5's automatic printing of its error stack to stderr (idempotent).
void SilenceErrors();

// The innermost message on HDF5's current error stack ("" if none), e.g. "unable to open file".
std::string LastErrorMessage();

// Owns one HDF5 identifier. Move-only. The closer is H5Fclose, H5Gclose, H5Dclose, H5Sclose,
// H5Tclose, H5Pclose or H5Aclose as appropriate.
class Handle {
 public:
  using Closer = herr_t (*)(hid_t);
  Handle() = default;
  Handle(hid_t id, Closer closer) : id_(id), closer_(closer) {}
  ~Handle() { Reset(); }
  Handle(Handle&& o) noexcept : id_(std::exchange(o.id_, H5I_INVALID_HID)), closer_(o.closer_) {}
  Handle& operator=(Handle&& o) noexcept {
    if (this != &o) {
      Reset();
      id_ = std::exchange(o.id_, H5I_INVALID_HID);
      closer_ = o.closer_;
    }
    return *this;
  }
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;

  hid_t get() const { return id_; }
  bool valid() const { return id_ >= 0; }
  // Closes now and reports whether HDF5 succeeded (a file close is where buffered data is
  // written, so a writer must check it).
  bool Close();
  void Reset() { (void)Close(); }

 private:
  hid_t id_ = H5I_INVALID_HID;
  Closer closer_ = nullptr;
};

// Convenience constructors that throw `kind` with `where` when HDF5 returns a negative id.
Handle Dataspace(const std::vector<hsize_t>& dims, const std::vector<hsize_t>& max_dims,
                 ErrorKind kind, const std::string& where);
Handle ScalarSpace(ErrorKind kind, const std::string& where);
// Variable-length UTF-8 string type.
Handle StringType(ErrorKind kind, const std::string& where);

// Storage of a matrix dataset.
struct MatrixLayout {
  bool chunked = true;        // false: small fixed matrices such as plant A, B, C, D (stored
                              // in chunks of at most 1 MiB anyway, for the checksum)
  bool extensible = false;    // unlimited rows, grown by AppendRows (requires chunked)
  int64_t chunk_rows = 8192;  // rows per chunk (>= 1), clipped to the row count when fixed
  int compression = 0;        // deflate level 0 (off) .. 9, with byte shuffle; requires chunked
};

// The HDF5 type class of an attribute, simplified.
enum class AttrKind { kMissing, kString, kInteger, kFloat, kOther };

// Anything attributes can hang on: the file root, a group or a dataset.
class Object {
 public:
  Object() = default;
  Object(Handle h, std::string file, std::string path, ErrorKind kind)
      : h_(std::move(h)), file_(std::move(file)), path_(std::move(path)), kind_(kind) {}
  Object(Object&&) noexcept = default;
  Object& operator=(Object&&) noexcept = default;
  ~Object() = default;

  hid_t id() const { return h_.get(); }
  bool valid() const { return h_.valid(); }
  const std::string& file() const { return file_; }
  const std::string& path() const { return path_; }  // "/" for the root, "/truth/plant", ...
  ErrorKind kind() const { return kind_; }
  // "<file>:<path>" for messages (just "<file>" for the root).
  std::string Where() const;
  // An attribute for messages: "run.h5:/y attribute 'units'", "run.h5: root attribute 'schema'".
  std::string WhereAttr(const std::string& name) const;
  // Throws Error(kind(), Where() + ": " + what [+ ": " + HDF5's message if `hdf5` is true]).
  [[noreturn]] void Fail(const std::string& what, bool hdf5 = true) const;
  // Closes the handle and checks the result (used by writers before committing a file).
  void Close();

  bool HasAttribute(const std::string& name) const;
  AttrKind AttributeKind(const std::string& name) const;
  std::vector<std::string> AttributeNames() const;

  // Setters replace an existing attribute of the same name.
  void SetString(const std::string& name, const std::string& value) const;
  void SetStrings(const std::string& name, const std::vector<std::string>& values) const;
  void SetDouble(const std::string& name, double value) const;
  void SetInt(const std::string& name, int64_t value) const;

  // Getters throw (naming the attribute) when it is missing or of the wrong type. Strings may be
  // variable- or fixed-length (files made by other tools); numbers are converted by HDF5.
  std::string GetString(const std::string& name) const;
  std::vector<std::string> GetStrings(const std::string& name) const;  // a scalar gives 1 entry
  double GetDouble(const std::string& name) const;
  int64_t GetInt(const std::string& name) const;

  // Defaults when the attribute is absent (still throw on the wrong type).
  std::string GetString(const std::string& name, const std::string& fallback) const;
  double GetDouble(const std::string& name, double fallback) const;

 protected:
  Handle h_;
  std::string file_;
  std::string path_;
  ErrorKind kind_ = ErrorKind::kInput;
};

class Group;

class Dataset : public Object {
 public:
  using Object::Object;

  int rank() const;
  std::vector<hsize_t> dims() const;
  // Rows and columns of a 2-D dataset (a 1-D dataset is n x 1; a scalar 1 x 1).
  int64_t rows() const;
  int64_t cols() const;
  // True when the stored element type is an integer or float (readable as float64).
  bool IsNumeric() const;
  bool IsString() const;
  // "float64", "float32", "int32", "string", "compound", ... for descriptions.
  std::string TypeName() const;
  // Rows per chunk (0 when not chunked).
  int64_t ChunkRows() const;
  // Filters in the pipeline, e.g. {"shuffle", "deflate"}.
  std::vector<std::string> Filters() const;

  // Whole 2-D dataset as a matrix (rows x cols), converting from any numeric type.
  Eigen::MatrixXd ReadMatrix() const;
  // Rows [first, first + count) of a 2-D dataset into `out` (resized to count x cols; no
  // reallocation when already that size). `buffer` is scratch for the row-major transfer.
  void ReadRows(int64_t first, int64_t count, Eigen::MatrixXd* out,
                std::vector<double>* buffer) const;
  // Appends rows to an extensible 2-D dataset; block.cols() must equal cols().
  void AppendRows(const Eigen::Ref<const Eigen::MatrixXd>& block,
                  std::vector<double>* buffer) const;
  // Writes rows [first, first + block.rows()) of an existing dataset (no resize).
  void WriteRows(int64_t first, const Eigen::Ref<const Eigen::MatrixXd>& block,
                 std::vector<double>* buffer) const;
  // Sets the row count of an extensible dataset.
  void Resize(int64_t rows) const;

  // 1-D string dataset contents.
  std::vector<std::string> ReadStrings() const;
};

// Something that holds links: a file root or a group. Names may be relative paths ("plant/A").
class Location : public Object {
 public:
  using Object::Object;

  // A link of that name exists (every intermediate group too).
  bool Has(const std::string& name) const;
  bool HasGroup(const std::string& name) const;
  bool HasDataset(const std::string& name) const;
  // Names of the direct children, in creation/alphabetical order as HDF5 lists them.
  std::vector<std::string> Children() const;

  // Unlinks a child (dataset or group).
  void Remove(const std::string& name) const;

  Group CreateGroup(const std::string& name) const;
  Group OpenGroup(const std::string& name) const;
  Dataset OpenDataset(const std::string& name) const;

  // New float64 dataset of rows x cols (rows = 0 for an extensible dataset that starts empty).
  // A dataset with cols = 0 is valid (shape (N, 0)): it holds no values, only its length.
  Dataset CreateMatrix(const std::string& name, int64_t rows, int64_t cols,
                       const MatrixLayout& layout) const;
  // Creates and writes a whole matrix (contiguous unless layout says otherwise).
  Dataset WriteMatrix(const std::string& name, const Eigen::Ref<const Eigen::MatrixXd>& m,
                      const MatrixLayout& layout = {false, false, 8192, 0}) const;
  Eigen::MatrixXd ReadMatrix(const std::string& name) const;
  // 1-D float64 dataset of shape (n,) (h5py: a 1-D array; MATLAB: an n x 1 column), n may be 0.
  // For per-mode or per-channel lists rather than time series.
  Dataset WriteVector(const std::string& name, const Eigen::Ref<const Eigen::VectorXd>& v) const;
  // A 1-D dataset (or a 2-D one with one column or row) as a vector.
  Eigen::VectorXd ReadVector(const std::string& name) const;

  // 1-D dataset of variable-length UTF-8 strings (shape (n,), n may be 0).
  Dataset WriteStrings(const std::string& name, const std::vector<std::string>& values) const;
  std::vector<std::string> ReadStrings(const std::string& name) const;

  std::string Child(const std::string& name) const;  // object path of a child
};

class Group : public Location {
 public:
  using Location::Location;
};

class File : public Location {
 public:
  // kModify opens an existing file read-write (tests and repair tools; stages never modify
  // their inputs).
  enum class Mode { kRead, kCreate, kModify };
  File() = default;
  // kRead: opens read-only; throws InputError "<path>: no such file", "<path>: not an HDF5
  // file", ... kCreate: creates or truncates; throws OutputError. `display` (default: path) is
  // the name messages use, e.g. the target of an AtomicOutput rather than its temporary.
  File(const std::string& path, Mode mode, const std::string& display = "");
  File(File&&) noexcept = default;
  File& operator=(File&&) noexcept = default;

  // Flushes and closes; throws when HDF5 cannot finish writing the file.
  void Close() { Object::Close(); }

  // True when the file exists and is HDF5 (no exception).
  static bool IsHdf5(const std::string& path);
};

// Reads every attribute of `at` and of every group and dataset below it (strings decoded,
// numbers as float64), going on past those that cannot be read (vibiso errors are ignored). For
// the checking child of a reader that streams (isolated_read.h): it meets a damaged attribute
// the reader would meet.
void ReadEveryAttribute(const Location& at);

// ---------------------------------------------------------------------------------------------
// Conventions shared by every vibiso file kind (docs/hdf5-schema.md, "Common to all files").

// Fills provenance.vibiso_version (core/version.h) and created_utc (now, ISO 8601 UTC,
// "2024-05-01T12:34:56Z") when they are empty.
Provenance CompleteProvenance(Provenance p);
// Current time as ISO 8601 UTC with a trailing Z.
std::string NowUtc();

// The attributes of a time series or a per-channel dataset (section 1, "Time-series datasets"):
// channel_names, units, sample_rate_hz (only when fs > 0) and description.
void SetSeriesAttributes(const Dataset& d, const std::vector<std::string>& names,
                         const std::vector<std::string>& units, double fs,
                         const std::string& description);

// Writes the root attributes schema, schema_version, vibiso_version, created_utc, command_line,
// options and the /provenance group (input_paths, input_sha256, hdf5_version). An empty
// vibiso_version or created_utc is filled in (CompleteProvenance).
void WriteHeader(const File& f, const std::string& schema, int version, const Provenance& p);

// Checks the root `schema` attribute is `expected` and `schema_version` is 1 .. `supported`;
// returns the version. Throws InputError: "<file>: not a vibiso file: ...", "<file>: schema is
// 'vibiso.model', expected 'vibiso.log'", "<file>: schema_version 2 ... written by a newer
// vibiso ...".
int CheckSchema(const File& f, const std::string& expected, int supported);

// The root `sample_rate_hz` attribute of a model or feedforward file, which must be a positive,
// finite number of Hz: InputError "<file>: root attribute 'sample_rate_hz' must be a positive
// number of Hz" otherwise (or GetDouble's when it is missing).
double ReadSampleRate(const File& f);

// A state-space model as a group `name` under `where`: datasets A, B, C, D (2-D, contiguous),
// attributes dt (s, 0 = continuous), input_names/units, output_names/units, state_names and
// description (docs/hdf5-schema.md, "State-space groups").
void WriteStateSpace(const Location& where, const std::string& name, const StateSpace& model,
                     const std::string& description);
// Reads and validates (StateSpace::Validate) such a group; InputError naming the dataset or
// attribute at fault. Name lists are optional (empty when absent).
StateSpace ReadStateSpace(const Location& where, const std::string& name);

// Reads the root provenance attributes and /provenance (missing pieces are left empty, except
// that input_paths and input_sha256 must have the same length).
Provenance ReadProvenance(const File& f);

}  // namespace vibiso::h5
