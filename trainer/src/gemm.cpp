#include "gemm.hpp"

namespace snnpilot::trainer::gemm {
namespace {

struct Dispatch {
  SgemmFn fn = detail::sgemm_default;
  const char* name = "default";
  Dispatch() {
#if defined(SNNPILOT_GEMM_X86)
    __builtin_cpu_init();
    if (__builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512dq") &&
        __builtin_cpu_supports("avx512bw") && __builtin_cpu_supports("avx512vl")) {
      fn = detail::sgemm_avx512;
      name = "avx512";
    } else if (__builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma")) {
      fn = detail::sgemm_avx2;
      name = "avx2";
    }
#endif
  }
};
const Dispatch& dispatch() {
  static const Dispatch d;
  return d;
}

}  // namespace

void sgemm(bool ta, bool tb, int m, int n, int k, const float* a, int lda, const float* b, int ldb,
           float beta, float* c, int ldc) {
  if (m <= 0 || n <= 0) return;
  if (k <= 0) {
    if (beta == 0.0f)
      for (int j = 0; j < n; ++j)
        for (int i = 0; i < m; ++i) c[static_cast<long>(j) * ldc + i] = 0.0f;
    return;
  }
  dispatch().fn(ta, tb, m, n, k, a, lda, b, ldb, beta, c, ldc);
}

const char* isa() {
  return dispatch().name;
}

}  // namespace snnpilot::trainer::gemm
