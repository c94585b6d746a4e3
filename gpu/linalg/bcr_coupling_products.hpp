#pragma once
// The two products of a BCR solve level with the kept coupling blocks (BcrSolve::Couplings,
// gpu/linalg/device_bcr.cu), each one launch a level instead of a copy and two cuBLAS
// strided-batched GEMMs with one or a few columns (which ran at about 5 us a launch whatever
// the level's size). Level k has dk blocks of size B; its odd blocks d = 2j + 1 were eliminated,
// W_j = [F_{2j} | G_{2j+2}] = A_d^{-1} [L_{2j} | L_{2j+1}^T] (B x 2B, column-major, ld B, W_j at
// W + 2 j B^2; the right half is zero for the last odd block when dk is even). Right-hand sides
// are column-major with m columns: r (dk B rows, ld ldr) and the next level's rn (ld ldn).
// Plain C++ header: `stream` is a cudaStream_t.
namespace trajopt::gpu {

// rn_i = r_{2i} - G_{2i}^T r_{2i-1} - F_{2i}^T r_{2i+1} for the ceil(dk / 2) even blocks i (the
// terms whose blocks do not exist left out). Uses W_j^T = [L_{2j}^T; L_{2j+1}] A_d^{-1}, which
// holds because the diagonal blocks are symmetric.
void bcr_reduce_rhs(const double* W, const double* r, double* rn, int B, int m, int dk, long ldr, long ldn,
                    void* stream);

// x_{2j+1} = r_{2j+1} - F_{2j} x'_j - G_{2j+2} x'_{j+1} (r_{2j+1} holding A_d^{-1} r_{2j+1} on entry)
// and x_{2i} = x'_i, in place in r; xn is the next level's solution (ld ldn).
void bcr_back_substitute(const double* W, double* r, const double* xn, int B, int m, int dk, long ldr, long ldn,
                         void* stream);

}  // namespace trajopt::gpu
