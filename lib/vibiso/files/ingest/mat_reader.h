// MatReader: numeric variables of a MATLAB MAT-file (v5/v6/v7 and v7.3) through matio.
//
// A recording in MATLAB is usually saved as one variable per signal (N x 1 or 1 x N) or one
// N x k matrix with one channel per column; rows are samples. This reader lists the variables
// without loading them and reads one variable at a time, converted to double. v7.3 files are
// HDF5 inside, which matio reads through the HDF5 library. MAT v4 files (no text header) are
// not supported; re-save them with save -v7 or -v7.3.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace vibiso {

struct MatVariable {
  std::string name;
  int64_t rows = 0;  // MATLAB size(v, 1)
  int64_t cols = 0;  // MATLAB size(v, 2) (product of trailing dimensions if rank > 2)
  int rank = 2;
  std::string class_name;  // "double", "single", "int16", "logical", "struct", "char", ...
  bool complex = false;
  bool sparse = false;
  // Real, dense, 2-D, numeric or logical: the variables ingest can take a signal from.
  bool IsSignal() const;
  // Samples and channels of a signal: a 1 x N row vector counts as N x 1.
  int64_t samples() const { return rows == 1 ? cols : rows; }
  int64_t channels() const { return rows == 1 ? 1 : cols; }
  // "y (2048x2 double)".
  std::string Describe() const;
};

class MatReader {
 public:
  // Opens `path` read-only and lists its variables. InputError if the file is missing, has no
  // MATLAB header, is a v4 file, or matio cannot read its directory.
  explicit MatReader(const std::string& path);
  ~MatReader();
  MatReader(const MatReader&) = delete;
  MatReader& operator=(const MatReader&) = delete;

  const std::string& path() const { return path_; }
  // "5" for v5/v6/v7 files (MATLAB's -v6/-v7), "7.3" for HDF5-based files.
  const std::string& version() const { return version_; }
  const std::vector<MatVariable>& variables() const { return variables_; }
  // nullptr when there is no variable of that name.
  const MatVariable* Find(const std::string& name) const;
  // "a (1000x1 double), b (1x1 double)" for messages, in file order.
  std::string ListVariables() const;

  // Reads variable `name` as samples x channels doubles (a row vector becomes a column).
  // InputError naming the file and variable if it does not exist (listing the variables), is
  // not a real dense numeric 2-D array, or holds NaN/Inf (naming row and column, 1-based).
  Eigen::MatrixXd ReadSignal(const std::string& name) const;
  // Reads a numeric 1 x 1 variable (e.g. a sample rate saved beside the data).
  double ReadScalar(const std::string& name) const;

 private:
  const MatVariable& Require(const std::string& name) const;

  std::string path_;
  std::string version_;
  struct Handle;
  std::unique_ptr<Handle> mat_;
  std::vector<MatVariable> variables_;
};

// True when the file starts with a MATLAB v5/v7.3 text header ("MATLAB 5.0 MAT-file",
// "MATLAB 7.3 MAT-file").
bool LooksLikeMatFile(const std::string& path);

}  // namespace vibiso
