#include "vibiso/files/model_groups.h"

#include "vibiso/core/checks.h"
#include "vibiso/core/error.h"

namespace vibiso {
namespace {

std::vector<Eigen::MatrixXd> Split(const Eigen::MatrixXd& m, Eigen::Index cols, int count) {
  std::vector<Eigen::MatrixXd> out;
  for (int i = 0; i < count; ++i) out.push_back(m.middleCols(i * cols, cols));
  return out;
}

}  // namespace

Eigen::MatrixXd SideBySide(const std::vector<Eigen::MatrixXd>& blocks, Eigen::Index rows,
                           Eigen::Index cols) {
  Eigen::MatrixXd out(rows, cols * static_cast<Eigen::Index>(blocks.size()));
  for (size_t i = 0; i < blocks.size(); ++i) {
    out.middleCols(static_cast<Eigen::Index>(i) * cols, cols) = blocks[i];
  }
  return out;
}

std::vector<std::string> PairNames(const std::vector<std::string>& outputs,
                                   const std::vector<std::string>& inputs) {
  std::vector<std::string> names;
  for (const auto& o : outputs) {
    for (const auto& i : inputs) names.push_back(o + "<-" + i);
  }
  return names;
}

void WriteArxGroup(const h5::Location& where, const std::string& name, const ArxModel& m,
                   const std::string& description) {
  h5::Group g = where.CreateGroup(name);
  const Eigen::Index q = m.outputs(), mi = m.inputs();
  g.WriteMatrix("alpha", SideBySide(m.alpha, q, q));
  g.WriteMatrix("beta", SideBySide(m.beta, q, mi));
  g.SetInt("order", m.order());
  g.SetDouble("dt", m.dt);
  g.SetString("description", description);
}

ArxModel ReadArxGroup(const h5::Location& where, const std::string& name, Eigen::Index q,
                      Eigen::Index m) {
  h5::Group g = where.OpenGroup(name);
  const int p = static_cast<int>(g.GetInt("order"));
  const Eigen::MatrixXd alpha = g.ReadMatrix("alpha");
  const Eigen::MatrixXd beta = g.ReadMatrix("beta");
  if (p < 1 || alpha.rows() != q || alpha.cols() != p * q ||
      (m > 0 && (beta.rows() != q || beta.cols() != p * m))) {
    throw InputError(g.Where() + ": alpha/beta shapes do not match order " + std::to_string(p) +
                     " with " + std::to_string(q) + " outputs and " + std::to_string(m) +
                     " inputs (expected alpha " + std::to_string(q) + " x " +
                     std::to_string(p * q) + ", beta " + std::to_string(q) + " x " +
                     std::to_string(p * m) + ")");
  }
  ArxModel a;
  a.dt = g.GetDouble("dt");
  a.alpha = Split(alpha, q, p);
  a.beta = m > 0 ? Split(beta, m, p) : std::vector<Eigen::MatrixXd>(p, Eigen::MatrixXd(q, 0));
  return a;
}

void WriteFirGroup(const h5::Location& where, const std::string& name, const FirModel& fir,
                   const std::vector<std::string>& pair_names,
                   const std::vector<std::string>& pair_units, const std::string& description) {
  const Eigen::Index q = fir.taps.empty() ? 0 : fir.taps[0].rows();
  const Eigen::Index m = fir.taps.empty() ? 0 : fir.taps[0].cols();
  h5::Group g = where.CreateGroup(name);
  g.SetString("description", description);
  Eigen::MatrixXd taps(fir.length(), q * m);
  for (Eigen::Index j = 0; j < fir.length(); ++j) {
    for (Eigen::Index i = 0; i < q; ++i) {
      for (Eigen::Index k = 0; k < m; ++k) {
        taps(j, i * m + k) = fir.taps[static_cast<size_t>(j)](i, k);
      }
    }
  }
  h5::Dataset d = g.WriteMatrix("taps", taps);
  d.SetStrings("channel_names", pair_names);
  if (!pair_units.empty()) d.SetStrings("units", pair_units);
  d.SetString("description", "FIR taps G_j: row j, column i m + k = output i from input k");
  g.WriteMatrix("truncation_error", fir.truncation_error);
  g.SetDouble("dt", fir.dt);
  g.SetInt("filled_bins", fir.filled_bins);
}

FirModel ReadFirGroup(const h5::Location& where, const std::string& name, Eigen::Index q,
                      Eigen::Index m) {
  h5::Group g = where.OpenGroup(name);
  const Eigen::MatrixXd taps = g.ReadMatrix("taps");
  if (taps.cols() != q * m || taps.rows() < 1) {
    throw InputError(g.Where() + "/taps: expected at least one row and " + std::to_string(q * m) +
                     " columns (outputs x inputs), found " + ShapeText(taps));
  }
  FirModel fir;
  fir.dt = g.GetDouble("dt");
  fir.truncation_error = g.ReadMatrix("truncation_error");
  if (g.HasAttribute("filled_bins")) fir.filled_bins = static_cast<int>(g.GetInt("filled_bins"));
  for (Eigen::Index j = 0; j < taps.rows(); ++j) {
    Eigen::MatrixXd gj(q, m);
    for (Eigen::Index i = 0; i < q; ++i) {
      for (Eigen::Index k = 0; k < m; ++k) gj(i, k) = taps(j, i * m + k);
    }
    fir.taps.push_back(std::move(gj));
  }
  return fir;
}

void WriteComplexMatrices(const h5::Location& where, const std::string& name,
                          const std::vector<Eigen::MatrixXcd>& matrices,
                          const std::vector<std::string>& pair_names,
                          const std::string& description) {
  const Eigen::Index rows = matrices.empty() ? 0 : matrices[0].rows();
  const Eigen::Index cols = matrices.empty() ? 0 : matrices[0].cols();
  Eigen::MatrixXd re(static_cast<Eigen::Index>(matrices.size()), rows * cols);
  Eigen::MatrixXd im(re.rows(), re.cols());
  for (size_t k = 0; k < matrices.size(); ++k) {
    for (Eigen::Index i = 0; i < rows; ++i) {
      for (Eigen::Index j = 0; j < cols; ++j) {
        re(static_cast<Eigen::Index>(k), i * cols + j) = matrices[k](i, j).real();
        im(static_cast<Eigen::Index>(k), i * cols + j) = matrices[k](i, j).imag();
      }
    }
  }
  for (const char* part : {"_real", "_imag"}) {
    const bool real = part[1] == 'r';
    h5::Dataset d = where.WriteMatrix(name + part, real ? re : im);
    if (!pair_names.empty()) d.SetStrings("channel_names", pair_names);
    d.SetString("description", description + (real ? " (real part)" : " (imaginary part)"));
  }
}

std::vector<Eigen::MatrixXcd> ReadComplexMatrices(const h5::Location& where,
                                                  const std::string& name, Eigen::Index rows,
                                                  Eigen::Index cols) {
  const Eigen::MatrixXd re = where.ReadMatrix(name + "_real");
  const Eigen::MatrixXd im = where.ReadMatrix(name + "_imag");
  if (re.cols() != rows * cols || im.rows() != re.rows() || im.cols() != re.cols()) {
    throw InputError(where.Where() + "/" + name + "_real, _imag: expected " +
                     std::to_string(rows * cols) + " columns (" + std::to_string(rows) + " x " +
                     std::to_string(cols) + " entries) in both, found " + ShapeText(re) + " and " +
                     ShapeText(im));
  }
  // Responses, eigenvalues and directions are finite by construction; NaN is what a chunk lost
  // in a damaged file reads as (hdf5_util.cc).
  for (const auto* part : {&re, &im}) {
    if (const auto bad = FirstNonFinite(*part)) {
      throw InputError(where.Where() + "/" + name + (part == &re ? "_real" : "_imag") +
                       ": row " + std::to_string(bad->row + 1) + ", column " +
                       std::to_string(bad->col + 1) + " is not a finite number");
    }
  }
  std::vector<Eigen::MatrixXcd> out;
  for (Eigen::Index k = 0; k < re.rows(); ++k) {
    Eigen::MatrixXcd m(rows, cols);
    for (Eigen::Index i = 0; i < rows; ++i) {
      for (Eigen::Index j = 0; j < cols; ++j) {
        m(i, j) = {re(k, i * cols + j), im(k, i * cols + j)};
      }
    }
    out.push_back(std::move(m));
  }
  return out;
}

}  // namespace vibiso
