#include "vibiso/files/ingest/mat_reader.h"

#include <matio.h>
#include <sys/stat.h>

#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <mutex>

#include "vibiso/core/error.h"
#include "vibiso/files/ingest/mat5_structure.h"
#include "vibiso/files/isolated_read.h"

namespace vibiso {
namespace {

// matio reports problems through a log callback that prints to stderr by default. vibiso
// prints exactly one line per error, so the text is kept (for the message we throw) instead.
std::mutex g_log_mutex;
std::string g_last_matio_message;

void QuietMatioLog(int level, char* message) {
  if (level & (MATIO_LOG_LEVEL_ERROR | MATIO_LOG_LEVEL_CRITICAL)) {
    std::lock_guard<std::mutex> lock(g_log_mutex);
    g_last_matio_message = message ? message : "";
  }
}

void InstallQuietLog() {
  static std::once_flag once;
  std::call_once(once, [] { Mat_LogInitFunc("vibiso", QuietMatioLog); });
}

std::string TakeMatioMessage() {
  std::lock_guard<std::mutex> lock(g_log_mutex);
  std::string m = g_last_matio_message;
  g_last_matio_message.clear();
  return m.empty() ? "" : " (matio: " + m + ")";
}

std::string ClassName(const matvar_t* v) {
  if (v->isLogical) return "logical";
  switch (v->class_type) {
    case MAT_C_EMPTY:
      return "empty";
    case MAT_C_CELL:
      return "cell";
    case MAT_C_STRUCT:
      return "struct";
    case MAT_C_OBJECT:
      return "object";
    case MAT_C_CHAR:
      return "char";
    case MAT_C_SPARSE:
      return "sparse";
    case MAT_C_DOUBLE:
      return "double";
    case MAT_C_SINGLE:
      return "single";
    case MAT_C_INT8:
      return "int8";
    case MAT_C_UINT8:
      return "uint8";
    case MAT_C_INT16:
      return "int16";
    case MAT_C_UINT16:
      return "uint16";
    case MAT_C_INT32:
      return "int32";
    case MAT_C_UINT32:
      return "uint32";
    case MAT_C_INT64:
      return "int64";
    case MAT_C_UINT64:
      return "uint64";
    case MAT_C_FUNCTION:
      return "function";
    case MAT_C_OPAQUE:
      return "opaque";
  }
  return "unknown";
}

template <typename T>
void Convert(const void* data, Eigen::MatrixXd* out) {
  const T* p = static_cast<const T*>(data);
  double* q = out->data();
  const Eigen::Index n = out->size();
  for (Eigen::Index i = 0; i < n; ++i) q[i] = static_cast<double>(p[i]);
}

struct VarDeleter {
  void operator()(matvar_t* v) const { Mat_VarFree(v); }
};
using VarPtr = std::unique_ptr<matvar_t, VarDeleter>;

}  // namespace

struct MatReader::Handle {
  mat_t* mat = nullptr;
  ~Handle() {
    if (mat) Mat_Close(mat);
  }
};

bool MatVariable::IsSignal() const {
  static const char* kNumeric[] = {"double", "single", "int8",  "uint8",  "int16",  "uint16",
                                   "int32",  "uint32", "int64", "uint64", "logical"};
  if (complex || sparse || rank != 2) return false;
  for (const char* c : kNumeric) {
    if (class_name == c) return true;
  }
  return false;
}

std::string MatVariable::Describe() const {
  return name + " (" + std::to_string(rows) + "x" + std::to_string(cols) +
         (complex ? " complex " : " ") + class_name + ")";
}

bool LooksLikeMatFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  char head[116] = {};
  in.read(head, sizeof(head));
  const std::string h(head, static_cast<size_t>(in.gcount()));
  return h.rfind("MATLAB ", 0) == 0 && h.find("MAT-file") != std::string::npos;
}

MatReader::MatReader(const std::string& path) : path_(path), mat_(std::make_unique<Handle>()) {
  InstallQuietLog();
  struct stat st {};
  if (stat(path.c_str(), &st) != 0) {
    throw InputError(path + ": cannot open: " + std::strerror(errno));
  }
  if (S_ISDIR(st.st_mode)) throw InputError(path + ": is a directory, expected a MAT-file");
  if (!LooksLikeMatFile(path)) {
    throw InputError(path +
                     ": not a MATLAB v5/v7.3 MAT-file (no 'MATLAB ... MAT-file' header; v4 "
                     "files are not supported, re-save with save -v7 or -v7.3)");
  }
  // matio (and libhdf5 under it, for v7.3 files) trusts much of what a damaged file declares:
  // everything ingest could read of the file is read first in a checking child
  // (files/isolated_read.h), so a crash or hang there is one line and exit 3.
  if (!InCheckedRead()) {
    CheckedReadScope scope;
    CheckReadInChild(path, path, "matio", [&path] {
      const MatReader probe(path);
      // Every variable a caller may read, each on its own: a caller goes on past one it cannot
      // read, so the check must too.
      for (const MatVariable& v : probe.variables()) {
        if (!v.IsSignal()) continue;
        try {
          (void)probe.ReadSignal(v.name);
          if (v.rows == 1 && v.cols == 1) (void)probe.ReadScalar(v.name);
        } catch (const Error&) {
        }
      }
    });
  }
  mat_->mat = Mat_Open(path.c_str(), MAT_ACC_RDONLY);
  if (mat_->mat == nullptr) {
    throw InputError(path + ": matio cannot open this MAT-file" + TakeMatioMessage());
  }
  const mat_ft ver = Mat_GetVersion(mat_->mat);
  if (ver == MAT_FT_MAT73) {
    version_ = "7.3";
  } else if (ver == MAT_FT_MAT5) {
    version_ = "5";
    // matio trusts the sizes a v5 file declares (mat5_structure.h): check them first.
    CheckMat5Structure(path);
  } else {
    throw InputError(path + ": MAT v4 files are not supported; re-save with save -v7 or -v7.3");
  }
  while (true) {
    VarPtr v(Mat_VarReadNextInfo(mat_->mat));
    if (!v) break;
    MatVariable info;
    info.name = v->name ? v->name : "";
    info.rank = v->rank;
    info.rows = v->rank >= 1 ? static_cast<int64_t>(v->dims[0]) : 0;
    info.cols = v->rank >= 2 ? 1 : 0;
    for (int d = 1; d < v->rank; ++d) info.cols *= static_cast<int64_t>(v->dims[d]);
    info.class_name = ClassName(v.get());
    info.complex = v->isComplex != 0;
    info.sparse = v->class_type == MAT_C_SPARSE;
    variables_.push_back(std::move(info));
  }
  TakeMatioMessage();
  if (variables_.empty()) throw InputError(path + ": the MAT-file holds no variables");
}

MatReader::~MatReader() = default;

const MatVariable* MatReader::Find(const std::string& name) const {
  for (const auto& v : variables_) {
    if (v.name == name) return &v;
  }
  return nullptr;
}

std::string MatReader::ListVariables() const {
  std::string s;
  for (const auto& v : variables_) {
    if (!s.empty()) s += ", ";
    s += v.Describe();
  }
  return s;
}

const MatVariable& MatReader::Require(const std::string& name) const {
  const MatVariable* v = Find(name);
  if (v == nullptr) {
    throw InputError(path_ + ": no variable '" + name + "'; the file has: " + ListVariables());
  }
  if (!v->IsSignal()) {
    throw InputError(path_ + ": variable " + v->Describe() +
                     " is not a real, dense, 2-D numeric array");
  }
  if (v->rows * v->cols == 0) throw InputError(path_ + ": variable " + v->Describe() + " is empty");
  return *v;
}

Eigen::MatrixXd MatReader::ReadSignal(const std::string& name) const {
  const MatVariable& info = Require(name);
  VarPtr v(Mat_VarRead(mat_->mat, name.c_str()));
  if (!v || v->data == nullptr) {
    throw InputError(path_ + ": cannot read variable '" + name + "'" + TakeMatioMessage());
  }
  Eigen::MatrixXd out(info.samples(), info.channels());
  const size_t n = static_cast<size_t>(out.size());
  if (v->nbytes < n * static_cast<size_t>(v->data_size) || v->data_size <= 0) {
    throw InputError(path_ + ": variable '" + name + "' holds fewer bytes than its size says");
  }
  switch (v->class_type) {
    case MAT_C_DOUBLE:
      Convert<double>(v->data, &out);
      break;
    case MAT_C_SINGLE:
      Convert<float>(v->data, &out);
      break;
    case MAT_C_INT8:
      Convert<int8_t>(v->data, &out);
      break;
    case MAT_C_UINT8:
      Convert<uint8_t>(v->data, &out);
      break;
    case MAT_C_INT16:
      Convert<int16_t>(v->data, &out);
      break;
    case MAT_C_UINT16:
      Convert<uint16_t>(v->data, &out);
      break;
    case MAT_C_INT32:
      Convert<int32_t>(v->data, &out);
      break;
    case MAT_C_UINT32:
      Convert<uint32_t>(v->data, &out);
      break;
    case MAT_C_INT64:
      Convert<int64_t>(v->data, &out);
      break;
    case MAT_C_UINT64:
      Convert<uint64_t>(v->data, &out);
      break;
    default:
      throw InputError(path_ + ": variable " + info.Describe() + " has an unsupported class");
  }
  for (Eigen::Index c = 0; c < out.cols(); ++c) {
    for (Eigen::Index r = 0; r < out.rows(); ++r) {
      if (!std::isfinite(out(r, c))) {
        // Report in MATLAB's indexing of the variable as stored.
        const bool row_vector = info.rows == 1;
        throw InputError(path_ + ": variable '" + name + "' (" +
                         std::to_string(row_vector ? 1 : r + 1) + "," +
                         std::to_string(row_vector ? r + 1 : c + 1) +
                         "): " + (std::isnan(out(r, c)) ? "NaN" : "Inf") + " is not allowed");
      }
    }
  }
  return out;
}

double MatReader::ReadScalar(const std::string& name) const {
  const MatVariable& info = Require(name);
  if (info.rows != 1 || info.cols != 1) {
    throw InputError(path_ + ": variable " + info.Describe() + " is not a scalar");
  }
  return ReadSignal(name)(0, 0);
}

}  // namespace vibiso
