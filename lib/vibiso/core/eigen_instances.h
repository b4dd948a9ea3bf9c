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

// Eigenvalue problems: general, Hermitian and generalised symmetric, and the Schur and Hessenberg
// forms they are built on (eigen_instances_eigenvalues.cc).
#define VIBISO_EIGEN_EIGENVALUE_INSTANCES(X)                                               \
  X(class Eigen::EigenSolver<Eigen::MatrixXd>)                                             \
  X(Eigen::EigenSolver<Eigen::MatrixXd>& Eigen::EigenSolver<Eigen::MatrixXd>::compute(     \
      const Eigen::EigenBase<Eigen::MatrixXd>&, bool))                                     \
  X(class Eigen::ComplexEigenSolver<Eigen::MatrixXcd>)                                     \
  X(Eigen::ComplexEigenSolver<Eigen::MatrixXcd>&                                           \
        Eigen::ComplexEigenSolver<Eigen::MatrixXcd>::compute(                              \
            const Eigen::EigenBase<Eigen::MatrixXcd>&, bool))                              \
  X(class Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>)                                  \
  X(Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>&                                        \
        Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>::compute(                           \
            const Eigen::EigenBase<Eigen::MatrixXd>&, int))                                \
  X(class Eigen::SelfAdjointEigenSolver<Eigen::MatrixXcd>)                                 \
  X(Eigen::SelfAdjointEigenSolver<Eigen::MatrixXcd>&                                       \
        Eigen::SelfAdjointEigenSolver<Eigen::MatrixXcd>::compute(                          \
            const Eigen::EigenBase<Eigen::MatrixXcd>&, int))                               \
  X(class Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd>)                       \
  X(class Eigen::RealSchur<Eigen::MatrixXd>)                                               \
  X(Eigen::RealSchur<Eigen::MatrixXd>& Eigen::RealSchur<Eigen::MatrixXd>::compute(         \
      const Eigen::EigenBase<Eigen::MatrixXd>&, bool))                                     \
  X(class Eigen::ComplexSchur<Eigen::MatrixXcd>)                                           \
  X(Eigen::ComplexSchur<Eigen::MatrixXcd>& Eigen::ComplexSchur<Eigen::MatrixXcd>::compute( \
      const Eigen::EigenBase<Eigen::MatrixXcd>&, bool))                                    \
  X(class Eigen::HessenbergDecomposition<Eigen::MatrixXd>)                                 \
  X(class Eigen::HessenbergDecomposition<Eigen::MatrixXcd>)

// Singular values and orthogonal factorisations (eigen_instances_orthogonal.cc).
#define VIBISO_EIGEN_ORTHOGONAL_INSTANCES(X)                       \
  X(class Eigen::JacobiSVD<Eigen::MatrixXd>)                       \
  X(class Eigen::JacobiSVD<Eigen::MatrixXcd>)                      \
  X(class Eigen::BDCSVD<Eigen::MatrixXd>)                          \
  X(class Eigen::HouseholderQR<Eigen::MatrixXd>)                   \
  X(class Eigen::HouseholderQR<Eigen::MatrixXcd>)                  \
  X(class Eigen::ColPivHouseholderQR<Eigen::MatrixXd>)             \
  X(class Eigen::CompleteOrthogonalDecomposition<Eigen::MatrixXd>) \
  X(class Eigen::CompleteOrthogonalDecomposition<Eigen::MatrixXcd>)

// LU and Cholesky factorisations; inverse() uses PartialPivLU (eigen_instances_lu.cc).
#define VIBISO_EIGEN_LU_INSTANCES(X)                                     \
  X(class Eigen::FullPivLU<Eigen::MatrixXd>)                             \
  X(class Eigen::FullPivLU<Eigen::MatrixXcd>)                            \
  X(class Eigen::PartialPivLU<Eigen::MatrixXd>)                          \
  X(class Eigen::PartialPivLU<Eigen::MatrixXcd>)                         \
  X(class Eigen::LLT<Eigen::MatrixXd>)                                   \
  X(Eigen::LLT<Eigen::MatrixXd>& Eigen::LLT<Eigen::MatrixXd>::compute(   \
      const Eigen::EigenBase<Eigen::MatrixXd>&))                         \
  X(class Eigen::LLT<Eigen::MatrixXcd>)                                  \
  X(Eigen::LLT<Eigen::MatrixXcd>& Eigen::LLT<Eigen::MatrixXcd>::compute( \
      const Eigen::EigenBase<Eigen::MatrixXcd>&))                        \
  X(class Eigen::LDLT<Eigen::MatrixXd>)                                  \
  X(Eigen::LDLT<Eigen::MatrixXd>& Eigen::LDLT<Eigen::MatrixXd>::compute( \
      const Eigen::EigenBase<Eigen::MatrixXd>&))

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
