// Single-precision matrix products for the BPTT pass, dispatched at load time to the widest ISA the CPU
// has (AVX-512, AVX2+FMA, or the build's default). Raw column-major pointers only: each ISA variant is a
// separate source compiled with its own -march, holding its own copy of Eigen under a renamed namespace
// (see gemm_isa.inc), so no Eigen symbol is shared between code built for different ISAs.
#pragma once

namespace snnpilot::trainer::gemm {

/// C = beta·C + A'·B' with A' = A or Aᵀ, B' = B or Bᵀ; C is m × n, the inner size k; column-major with
/// leading dimensions lda, ldb, ldc. beta is 0 or 1.
using SgemmFn = void (*)(bool trans_a, bool trans_b, int m, int n, int k, const float* a, int lda,
                         const float* b, int ldb, float beta, float* c, int ldc);

void sgemm(bool trans_a, bool trans_b, int m, int n, int k, const float* a, int lda, const float* b, int ldb,
           float beta, float* c, int ldc);

/// "avx512", "avx2" or "default": the variant sgemm() uses.
const char* isa();

namespace detail {
void sgemm_default(bool, bool, int, int, int, const float*, int, const float*, int, float, float*, int);
void sgemm_avx2(bool, bool, int, int, int, const float*, int, const float*, int, float, float*, int);
void sgemm_avx512(bool, bool, int, int, int, const float*, int, const float*, int, float, float*, int);
}  // namespace detail

}  // namespace snnpilot::trainer::gemm
