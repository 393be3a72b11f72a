// Included by gemm_<isa>.cpp after defining SNNPILOT_GEMM_NAME (the function) and SNNPILOT_EIGEN_NS
// (Eigen's namespace for this file). Nothing else may include Eigen in such a file: renaming the
// namespace gives this ISA's Eigen instantiations their own symbols, so the linker never merges a
// function built for one ISA (or one blocking heuristic) with its twin built for another.
#define Eigen SNNPILOT_EIGEN_NS
#include <Eigen/Core>

#include "gemm.hpp"

namespace snnpilot::trainer::gemm::detail {

void SNNPILOT_GEMM_NAME(bool ta, bool tb, int m, int n, int k, const float* a, int lda, const float* b, int ldb,
                        float beta, float* c, int ldc) {
  using M = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::ColMajor>;
  using CMap = Eigen::Map<const M, Eigen::Unaligned, Eigen::OuterStride<>>;
  using OMap = Eigen::Map<M, Eigen::Unaligned, Eigen::OuterStride<>>;
  OMap C(c, m, n, Eigen::OuterStride<>(ldc));
  const CMap A(a, ta ? k : m, ta ? m : k, Eigen::OuterStride<>(lda));
  const CMap B(b, tb ? n : k, tb ? k : n, Eigen::OuterStride<>(ldb));
  if (beta == 0.0f) {
    if (!ta && !tb) C.noalias() = A * B;
    else if (ta && !tb) C.noalias() = A.transpose() * B;
    else if (!ta && tb) C.noalias() = A * B.transpose();
    else C.noalias() = A.transpose() * B.transpose();
  } else {
    if (!ta && !tb) C.noalias() += A * B;
    else if (ta && !tb) C.noalias() += A.transpose() * B;
    else if (!ta && tb) C.noalias() += A * B.transpose();
    else C.noalias() += A.transpose() * B.transpose();
  }
}

}  // namespace snnpilot::trainer::gemm::detail
