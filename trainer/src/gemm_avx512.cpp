#define SNNPILOT_GEMM_NAME sgemm_avx512
#define SNNPILOT_EIGEN_NS snnpilot_eigen_avx512
#include "gemm_isa.inc"
