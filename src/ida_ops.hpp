// SUNDIALS' serial vector operations and the sparse matrix's zeroing, compiled with the project.
//
// Debian bookworm's SUNDIALS 6.4.1 is built without optimisation: under callgrind its serial
// vector kernels (linear sums, scalings, weighted sums of squares) took a third of a default
// `hexo verify`'s instructions, about 20 instructions an element where an optimised loop takes
// two or three. SUNDIALS dispatches every vector operation through the vector's own table of
// function pointers (N_Vector_Ops; IDA's own vectors are clones of the state vector and copy its
// table), so the state's table can point at these instead (docs/performance.md, "SUNDIALS'
// vector operations compiled").
//
// Each operation is the serial module's arithmetic, case by case (the same special cases: y += a x,
// x + y, c (x + y), ... each element rounded as there; the sums of squares in the same order), so a
// run gives the same bits with either (test_dae.cpp compares the two tables' results on vectors
// of every case, and the verifier's outputs were compared to the byte).
#pragma once

#include <nvector/nvector_serial.h>
#include <sundials/sundials_matrix.h>

namespace hexo::ida_ops {

/// Points v's operations table at the compiled kernels (before IDAInit clones v).
void useCompiledVectorOps(N_Vector v);
/// The same for a CSC sparse matrix's zeroing (IDA zeroes the Jacobian before each evaluation).
void useCompiledSparseZero(SUNMatrix A);

}  // namespace hexo::ida_ops
