// SUNDIALS' serial vector operations compiled with the project (src/ida_ops.hpp says why).
#include "ida_ops.hpp"

#include <sunmatrix/sunmatrix_sparse.h>

#include <cmath>
#include <cstring>

namespace hexo::ida_ops {

namespace {

// ---- element loops (z may be x or y: each element is read before it is written) ----
void axpy(double a, const double* x, double* y, sunindextype n) {  // y <- a x + y
  if (a == 1.0) {
    for (sunindextype i = 0; i < n; ++i) y[i] += x[i];
  } else if (a == -1.0) {
    for (sunindextype i = 0; i < n; ++i) y[i] -= x[i];
  } else {
    for (sunindextype i = 0; i < n; ++i) y[i] += a * x[i];
  }
}

/// z = a x + b y, with the serial module's special cases in its order of tests (each rounds as there).
void linearSum(double a, N_Vector xv, double b, N_Vector yv, N_Vector zv) {
  const sunindextype n = NV_LENGTH_S(xv);
  double* x = NV_DATA_S(xv);
  double* y = NV_DATA_S(yv);
  double* z = NV_DATA_S(zv);
  if (b == 1.0 && zv == yv) return axpy(a, x, y, n);
  if (a == 1.0 && zv == xv) return axpy(b, y, x, n);
  if (a == 1.0 && b == 1.0) {
    for (sunindextype i = 0; i < n; ++i) z[i] = x[i] + y[i];
  } else if (a == 1.0 && b == -1.0) {
    for (sunindextype i = 0; i < n; ++i) z[i] = x[i] - y[i];
  } else if (a == -1.0 && b == 1.0) {
    for (sunindextype i = 0; i < n; ++i) z[i] = y[i] - x[i];
  } else if (a == 1.0) {
    for (sunindextype i = 0; i < n; ++i) z[i] = (b * y[i]) + x[i];
  } else if (b == 1.0) {
    for (sunindextype i = 0; i < n; ++i) z[i] = (a * x[i]) + y[i];
  } else if (a == -1.0) {
    for (sunindextype i = 0; i < n; ++i) z[i] = (b * y[i]) - x[i];
  } else if (b == -1.0) {
    for (sunindextype i = 0; i < n; ++i) z[i] = (a * x[i]) - y[i];
  } else if (a == b) {
    for (sunindextype i = 0; i < n; ++i) z[i] = a * (x[i] + y[i]);
  } else if (a == -b) {
    for (sunindextype i = 0; i < n; ++i) z[i] = a * (x[i] - y[i]);
  } else {
    for (sunindextype i = 0; i < n; ++i) z[i] = (a * x[i]) + (b * y[i]);
  }
}

void scale(double c, N_Vector xv, N_Vector zv) {  // z = c x
  const sunindextype n = NV_LENGTH_S(xv);
  double* x = NV_DATA_S(xv);
  double* z = NV_DATA_S(zv);
  if (zv == xv) {
    for (sunindextype i = 0; i < n; ++i) x[i] *= c;
  } else if (c == 1.0) {
    for (sunindextype i = 0; i < n; ++i) z[i] = x[i];
  } else if (c == -1.0) {
    for (sunindextype i = 0; i < n; ++i) z[i] = -x[i];
  } else {
    for (sunindextype i = 0; i < n; ++i) z[i] = c * x[i];
  }
}

void constant(double c, N_Vector zv) {
  double* z = NV_DATA_S(zv);
  for (sunindextype i = 0, n = NV_LENGTH_S(zv); i < n; ++i) z[i] = c;
}
void absolute(N_Vector xv, N_Vector zv) {
  const double* x = NV_DATA_S(xv);
  double* z = NV_DATA_S(zv);
  for (sunindextype i = 0, n = NV_LENGTH_S(xv); i < n; ++i) z[i] = std::abs(x[i]);
}
void inverse(N_Vector xv, N_Vector zv) {
  const double* x = NV_DATA_S(xv);
  double* z = NV_DATA_S(zv);
  for (sunindextype i = 0, n = NV_LENGTH_S(xv); i < n; ++i) z[i] = 1.0 / x[i];
}

/// sum (x_i w_i)^2 in the order of i (a reduction the compiler keeps in order: no reassociation)
double wSqrSum(N_Vector xv, N_Vector wv) {
  const double* x = NV_DATA_S(xv);
  const double* w = NV_DATA_S(wv);
  double sum = 0.0;
  for (sunindextype i = 0, n = NV_LENGTH_S(xv); i < n; ++i) {
    const double p = x[i] * w[i];
    sum += p * p;
  }
  return sum;
}
/// the same over the i with id_i > 0
double wSqrSumMask(N_Vector xv, N_Vector wv, N_Vector idv) {
  const double* x = NV_DATA_S(xv);
  const double* w = NV_DATA_S(wv);
  const double* id = NV_DATA_S(idv);
  double sum = 0.0;
  for (sunindextype i = 0, n = NV_LENGTH_S(xv); i < n; ++i)
    if (id[i] > 0.0) {
      const double p = x[i] * w[i];
      sum += p * p;
    }
  return sum;
}
double wrmsNorm(N_Vector xv, N_Vector wv) { return std::sqrt(wSqrSum(xv, wv) / static_cast<double>(NV_LENGTH_S(xv))); }
double wrmsNormMask(N_Vector xv, N_Vector wv, N_Vector idv) {
  return std::sqrt(wSqrSumMask(xv, wv, idv) / static_cast<double>(NV_LENGTH_S(xv)));
}

int zeroSparse(SUNMatrix A) {
  std::memset(SM_DATA_S(A), 0, static_cast<size_t>(SM_NNZ_S(A)) * sizeof(double));
  std::memset(SM_INDEXVALS_S(A), 0, static_cast<size_t>(SM_NNZ_S(A)) * sizeof(sunindextype));
  std::memset(SM_INDEXPTRS_S(A), 0, static_cast<size_t>(SM_NP_S(A) + 1) * sizeof(sunindextype));
  return 0;
}

}  // namespace

void useCompiledVectorOps(N_Vector v) {
  N_Vector_Ops ops = v->ops;
  ops->nvlinearsum = linearSum;
  ops->nvscale = scale;
  ops->nvconst = constant;
  ops->nvabs = absolute;
  ops->nvinv = inverse;
  ops->nvwrmsnorm = wrmsNorm;
  ops->nvwrmsnormmask = wrmsNormMask;
  ops->nvwsqrsumlocal = wSqrSum;
  ops->nvwsqrsummasklocal = wSqrSumMask;
}

void useCompiledSparseZero(SUNMatrix A) { A->ops->zero = zeroSparse; }

}  // namespace hexo::ida_ops
