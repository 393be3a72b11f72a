#define SNNPILOT_GEMM_NAME sgemm_default
#define SNNPILOT_EIGEN_NS snnpilot_eigen_default
#include "gemm_isa.inc"
