// The continuous mode's vectors (27 states, 19 quadratures) and its 27 × 27
// Newton matrices are small and of sizes known at compile time. SUNDIALS'
// serial N_Vector and dense SUNMatrix loop over run-time lengths behind two
// levels of function pointers; on the paper-exp1 episode those loops were
// about half of the time (perf, reports/benchmarks/README.md). These
// functions swap the operations of a serial vector or a dense matrix for
// ones with the length fixed at compile time (internal to
// formtune_simulation; needs the SUNDIALS headers).
//
// Each operation computes, element by element, exactly the expression of
// SUNDIALS' serial or dense one — the same special cases of N_VLinearSum
// (a == b computes a (x + y), not a x + a y), the WRMS norm's sum in index
// order — so every run is bit for bit what it was with the stock
// operations (tests/simulation/fixed_size_ops_test.cpp compares them). The
// data layout stays SUNDIALS' own: N_VGetArrayPointer, SUNDenseMatrix_Data
// and every SUNDIALS function that reads them keep working, and vectors and
// matrices cloned from these (CVODES clones its work space from y0) inherit
// the fixed-size operations.
#pragma once

#include <sundials/sundials_matrix.h>
#include <sundials/sundials_nvector.h>

namespace formtune::detail {

/// Gives a serial N_Vector the fixed-size operations if its length is one
/// of those compiled in (27 and 19); returns whether it did. Other vectors
/// keep SUNDIALS' operations.
bool use_fixed_size_vector_ops(N_Vector v);

/// Gives a 27 × 27 SUNDenseMatrix fixed-size copy, scale-add-identity,
/// zero and clone operations (a clone gets them too); returns whether it did.
bool use_fixed_size_matrix_ops(SUNMatrix A);

}  // namespace formtune::detail
