// The continuous mode's Newton systems (docs/model.md §5.1) are 27 × 27 and
// dense: a SUNLinearSolver whose LU factorization and solve have that size
// fixed at compile time, for the SUNDenseMatrix CVODES builds and fills
// (internal to formtune_simulation; needs the SUNDIALS headers).
//
// Why: SUNDIALS' dense solver loops over run-time sizes through column
// pointers; on the 27-state loop the factorizations and solves took about a
// fifth of an episode (measured: reports/benchmarks/README.md). This one
// does the same elimination in the same order — partial pivoting on the
// first largest |a_ik|, row swaps across the whole matrix, multipliers
// scaled by the reciprocal of the pivot, column updates skipping a zero
// a_kj, then permutation, unit-lower and upper substitution — so every
// result is bit for bit that of SUNLinSol_Dense (a test compares runs),
// only faster because the compiler knows the sizes.
#pragma once

#include <sundials/sundials_context.h>
#include <sundials/sundials_linearsolver.h>

namespace formtune::detail {

/// The size it solves.
inline constexpr int kFixedDenseSize = 27;

/// A new solver for kFixedDenseSize × kFixedDenseSize SUNDenseMatrix
/// systems (SUNLinSolFree frees it). Throws RunFailure when out of memory.
SUNLinearSolver make_fixed_dense_solver(SUNContext context);

/// In-place LU factorization of the column-major kFixedDenseSize² matrix a
/// with row pivots p; returns 0, or k + 1 if the k-th pivot is 0.
sunindextype fixed_lu_factor(double* a, sunindextype* p);
/// Solves with the factors of fixed_lu_factor, b overwritten by x.
void fixed_lu_solve(const double* a, const sunindextype* p, double* b);

}  // namespace formtune::detail
