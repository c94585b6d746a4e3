#pragma once
// The CPU BlockCyclicReduction timed on the same matrix, for gpu_bcr_bench (kept in a .cpp: nvcc never sees Eigen).
namespace trajopt::bench {

// Factorizes the SBT compact buffer A (host, D blocks of size B) once to warm up, then once timed, with all
// OpenMP threads; returns the timed factorization's wall time in milliseconds.
double cpu_bcr_factorize_ms(const double* A, long D, long B);

}  // namespace trajopt::bench
