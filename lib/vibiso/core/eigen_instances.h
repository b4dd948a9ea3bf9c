// The Eigen decompositions and product kernels vibiso uses on dynamic-size matrices, compiled once
// for the whole build instead of once in every translation unit that uses them.
//
// Each class template below (with the member templates its constructors call) is declared here
// as an explicit instantiation (`extern template`) and instantiated in one of the four
// eigen_instances_*.cc files of vibiso_core. A unit that sees this header calls those instances
// instead of compiling its own: EigenSolver<MatrixXd> alone costs about 15 s of compiler time in
// each unit that uses it at -O3 (docs/build.md). The code that runs is the same Eigen code with
// the same flags, so every result is bit for bit what it was.
//
// The product kernels are here for a second reason. Where several objects each compile a copy of
// a template function, the linker keeps one of them, and the test objects come first on a test's
// link line: in the sanitizer build, where the tests compile at -O0, the library's products ran
// the tests' unoptimised copy of the GEMM kernel, each vector multiply and add a function call.
// With one instance in vibiso_core, every caller runs the library's.
//
// Every unit sees this header: it is in the precompiled header (cmake/BuildSpeed.cmake), or
// force-included in a build without one. A decomposition of an expression (EigenSolver<MatrixXd>
// es(A - B * K)) still compiles compute<that expression> where it is used; the class's other
// members come from here. To add a decomposition or kernel, add it to one of the lists.
#pragma once

#include <Eigen/Dense>
#include <complex>

// X(declaration) for a decomposition class on a matrix type and, for the COMPUTED form, X(...)
// again for the compute() its constructors call, which is a member template there (a class's
// instantiation leaves its member templates out). `...` is what follows the matrix in compute()'s
// parameter list, its comma included: hence the empty argument in `(X, EigenSolver, MatrixXd, ,
// bool)`, and none at all for LLT and LDLT, whose compute() takes the matrix alone.
#define VIBISO_EIGEN_DECOMPOSITION(X, Decomposition, Matrix) \
  X(class Eigen::Decomposition<Eigen::Matrix>)
#define VIBISO_EIGEN_REAL_AND_COMPLEX(X, Decomposition)  \
  VIBISO_EIGEN_DECOMPOSITION(X, Decomposition, MatrixXd) \
  VIBISO_EIGEN_DECOMPOSITION(X, Decomposition, MatrixXcd)
#define VIBISO_EIGEN_COMPUTED_DECOMPOSITION(X, Decomposition, Matrix, ...)             \
  X(class Eigen::Decomposition<Eigen::Matrix>)                                         \
  X(Eigen::Decomposition<Eigen::Matrix>& Eigen::Decomposition<Eigen::Matrix>::compute( \
      const Eigen::EigenBase<Eigen::Matrix>& __VA_ARGS__))

// Eigenvalue problems: general, Hermitian and generalised symmetric, and the Schur and Hessenberg
// forms they are built on (eigen_instances_eigenvalues.cc).
#define VIBISO_EIGEN_EIGENVALUE_INSTANCES(X)                                       \
  VIBISO_EIGEN_COMPUTED_DECOMPOSITION(X, EigenSolver, MatrixXd, , bool)            \
  VIBISO_EIGEN_COMPUTED_DECOMPOSITION(X, ComplexEigenSolver, MatrixXcd, , bool)    \
  VIBISO_EIGEN_COMPUTED_DECOMPOSITION(X, SelfAdjointEigenSolver, MatrixXd, , int)  \
  VIBISO_EIGEN_COMPUTED_DECOMPOSITION(X, SelfAdjointEigenSolver, MatrixXcd, , int) \
  VIBISO_EIGEN_DECOMPOSITION(X, GeneralizedSelfAdjointEigenSolver, MatrixXd)       \
  VIBISO_EIGEN_COMPUTED_DECOMPOSITION(X, RealSchur, MatrixXd, , bool)              \
  VIBISO_EIGEN_COMPUTED_DECOMPOSITION(X, ComplexSchur, MatrixXcd, , bool)          \
  VIBISO_EIGEN_REAL_AND_COMPLEX(X, HessenbergDecomposition)

// Singular values and orthogonal factorisations (eigen_instances_orthogonal.cc).
#define VIBISO_EIGEN_ORTHOGONAL_INSTANCES(X)                   \
  VIBISO_EIGEN_REAL_AND_COMPLEX(X, JacobiSVD)                  \
  VIBISO_EIGEN_DECOMPOSITION(X, BDCSVD, MatrixXd)              \
  VIBISO_EIGEN_REAL_AND_COMPLEX(X, HouseholderQR)              \
  VIBISO_EIGEN_DECOMPOSITION(X, ColPivHouseholderQR, MatrixXd) \
  VIBISO_EIGEN_REAL_AND_COMPLEX(X, CompleteOrthogonalDecomposition)

// LU and Cholesky factorisations; inverse() uses PartialPivLU (eigen_instances_lu.cc).
#define VIBISO_EIGEN_LU_INSTANCES(X)                       \
  VIBISO_EIGEN_REAL_AND_COMPLEX(X, FullPivLU)              \
  VIBISO_EIGEN_REAL_AND_COMPLEX(X, PartialPivLU)           \
  VIBISO_EIGEN_COMPUTED_DECOMPOSITION(X, LLT, MatrixXd, )  \
  VIBISO_EIGEN_COMPUTED_DECOMPOSITION(X, LLT, MatrixXcd, ) \
  VIBISO_EIGEN_COMPUTED_DECOMPOSITION(X, LDLT, MatrixXd, )

namespace vibiso::eigen_instances {
// The template arguments Eigen's matrix products give their kernels; block sizes and packet types
// come from Eigen's traits for the target, so the instances follow its vector width.
template <typename S>
using Traits = Eigen::internal::gebp_traits<S, S>;
template <typename S, int Order>
using Mapper = Eigen::internal::const_blas_data_mapper<S, Eigen::Index, Order>;
template <typename S>
using ResultMapper =
    Eigen::internal::blas_data_mapper<S, Eigen::Index, Eigen::ColMajor, Eigen::Unaligned, 1>;
}  // namespace vibiso::eigen_instances

// The matrix-matrix product's packing and block-panel kernels and the matrix-vector product
// (A column-major or row-major), for real and complex S, with the left factor conjugated or not
// (A.adjoint() * B): eigen_instances_products.cc.
#define VIBISO_EIGEN_PACKING_INSTANCES(X, S, Order)                                            \
  X(struct Eigen::internal::gemm_pack_lhs<                                                     \
      S, Eigen::Index, vibiso::eigen_instances::Mapper<S, Order>,                              \
      vibiso::eigen_instances::Traits<S>::mr, vibiso::eigen_instances::Traits<S>::LhsProgress, \
      vibiso::eigen_instances::Traits<S>::LhsPacket4Packing, Order>)                           \
  X(struct Eigen::internal::gemm_pack_rhs<S, Eigen::Index,                                     \
                                          vibiso::eigen_instances::Mapper<S, Order>,           \
                                          vibiso::eigen_instances::Traits<S>::nr, Order>)
#define VIBISO_EIGEN_KERNEL_INSTANCES(X, S, Conj)                                                  \
  X(struct Eigen::internal::gebp_kernel<S, S, Eigen::Index,                                        \
                                        vibiso::eigen_instances::ResultMapper<S>,                  \
                                        vibiso::eigen_instances::Traits<S>::mr,                    \
                                        vibiso::eigen_instances::Traits<S>::nr, Conj, false>)      \
  X(struct Eigen::internal::general_matrix_vector_product<                                         \
      Eigen::Index, S, vibiso::eigen_instances::Mapper<S, Eigen::ColMajor>, Eigen::ColMajor, Conj, \
      S, vibiso::eigen_instances::Mapper<S, Eigen::RowMajor>, false>)                              \
  X(struct Eigen::internal::general_matrix_vector_product<                                         \
      Eigen::Index, S, vibiso::eigen_instances::Mapper<S, Eigen::RowMajor>, Eigen::RowMajor, Conj, \
      S, vibiso::eigen_instances::Mapper<S, Eigen::ColMajor>, false>)
#define VIBISO_EIGEN_PRODUCT_INSTANCES(X)                                  \
  VIBISO_EIGEN_PACKING_INSTANCES(X, double, Eigen::ColMajor)               \
  VIBISO_EIGEN_PACKING_INSTANCES(X, double, Eigen::RowMajor)               \
  VIBISO_EIGEN_PACKING_INSTANCES(X, std::complex<double>, Eigen::ColMajor) \
  VIBISO_EIGEN_PACKING_INSTANCES(X, std::complex<double>, Eigen::RowMajor) \
  VIBISO_EIGEN_KERNEL_INSTANCES(X, double, false)                          \
  VIBISO_EIGEN_KERNEL_INSTANCES(X, std::complex<double>, false)            \
  VIBISO_EIGEN_KERNEL_INSTANCES(X, std::complex<double>, true)

#define VIBISO_EIGEN_EXTERN_INSTANCE(...) extern template __VA_ARGS__;
VIBISO_EIGEN_EIGENVALUE_INSTANCES(VIBISO_EIGEN_EXTERN_INSTANCE)
VIBISO_EIGEN_ORTHOGONAL_INSTANCES(VIBISO_EIGEN_EXTERN_INSTANCE)
VIBISO_EIGEN_LU_INSTANCES(VIBISO_EIGEN_EXTERN_INSTANCE)
VIBISO_EIGEN_PRODUCT_INSTANCES(VIBISO_EIGEN_EXTERN_INSTANCE)
#undef VIBISO_EIGEN_EXTERN_INSTANCE

// The instantiation definitions each eigen_instances_*.cc expands its list with.
#define VIBISO_EIGEN_INSTANCE(...) template __VA_ARGS__;
