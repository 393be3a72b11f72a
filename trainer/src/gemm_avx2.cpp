#define SNNPILOT_GEMM_NAME sgemm_avx2
#define SNNPILOT_EIGEN_NS snnpilot_eigen_avx2
#include "gemm_isa.inc"
