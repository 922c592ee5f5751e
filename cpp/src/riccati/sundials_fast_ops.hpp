#pragma once
// Private: a platform workaround, not DRE logic. Debian's SUNDIALS 6.4 packages are compiled
// without optimization (-O0: every loop variable lives on the stack), so its serial vector
// operations, dense matrix operations and dense LU take 5-10x the instructions of an optimized
// build: a 27 x 27 SUNDlsMat_denseGETRS takes ~20 000 instructions, and the sweep ran 2.1x
// slower (bench/bench_dre.cpp). The DRE sweep (dre_cvodes.cpp) therefore, by default, replaces
// the hot serial N_Vector operations and the SUNDenseMatrix operations in their ops tables
// (clones inherit them) and factors the SUNDenseMatrix with Eigen's partial-pivoting LU, with
// the same semantics as the SUNDIALS versions. DreOptions (optimized_vector_ops,
// linear_solver) switches each back.

#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sundials/sundials_linearsolver.h>
#include <sunmatrix/sunmatrix_dense.h>

namespace vpflip::sundials_fast {

/// Replaces the hot operations of a serial N_Vector (before CVODES clones it).
void install_vector_ops(N_Vector v);
/// Replaces zero, copy, scale-add-identity and clone of a SUNDenseMatrix.
void install_matrix_ops(SUNMatrix A);
/// A direct SUNLinearSolver on a SUNDenseMatrix of at most 42 x 42: Eigen's LU with partial
/// pivoting, in fixed-capacity storage (no allocation after creation). nullptr on failure.
SUNLinearSolver new_lu_solver(SUNContext ctx);

}  // namespace vpflip::sundials_fast
