#include "compiled_vector_ops.hpp"

#include <cmath>

#include <sundials/sundials_config.h>

namespace deltasim::sundials {
namespace {

using Index = sunindextype;

inline double* data(N_Vector v) { return NV_DATA_S(v); }
inline Index length(N_Vector v) { return NV_LENGTH_S(v); }

/// y += a x, as SUNDIALS' Vaxpy (a = 1 and a = -1 without the product).
void axpy(double a, N_Vector xv, N_Vector yv) {
  const double* x = data(xv);
  double* y = data(yv);
  const Index n = length(xv);
  if (a == 1.0) {
    for (Index i = 0; i < n; ++i) y[i] += x[i];
  } else if (a == -1.0) {
    for (Index i = 0; i < n; ++i) y[i] -= x[i];
  } else {
    for (Index i = 0; i < n; ++i) y[i] += a * x[i];
  }
}

void linear_sum(double a, N_Vector xv, double b, N_Vector yv, N_Vector zv) {
  if (b == 1.0 && zv == yv) return axpy(a, xv, yv);
  if (a == 1.0 && zv == xv) return axpy(b, yv, xv);
  const double* x = data(xv);
  const double* y = data(yv);
  double* z = data(zv);
  const Index n = length(xv);
  if (a == 1.0 && b == 1.0) {
    for (Index i = 0; i < n; ++i) z[i] = x[i] + y[i];
  } else if (a == 1.0 && b == -1.0) {
    for (Index i = 0; i < n; ++i) z[i] = x[i] - y[i];
  } else if (a == -1.0 && b == 1.0) {
    for (Index i = 0; i < n; ++i) z[i] = y[i] - x[i];
  } else if (a == 1.0) {
    for (Index i = 0; i < n; ++i) z[i] = (b * y[i]) + x[i];
  } else if (b == 1.0) {
    for (Index i = 0; i < n; ++i) z[i] = (a * x[i]) + y[i];
  } else if (a == -1.0) {
    for (Index i = 0; i < n; ++i) z[i] = (b * y[i]) - x[i];
  } else if (b == -1.0) {
    for (Index i = 0; i < n; ++i) z[i] = (a * x[i]) - y[i];
  } else if (a == b) {
    for (Index i = 0; i < n; ++i) z[i] = a * (x[i] + y[i]);
  } else if (a == -b) {
    for (Index i = 0; i < n; ++i) z[i] = a * (x[i] - y[i]);
  } else {
    for (Index i = 0; i < n; ++i) z[i] = (a * x[i]) + (b * y[i]);
  }
}

void constant(double c, N_Vector zv) {
  double* z = data(zv);
  for (Index i = 0, n = length(zv); i < n; ++i) z[i] = c;
}

void product(N_Vector xv, N_Vector yv, N_Vector zv) {
  const double *x = data(xv), *y = data(yv);
  double* z = data(zv);
  for (Index i = 0, n = length(xv); i < n; ++i) z[i] = x[i] * y[i];
}

void quotient(N_Vector xv, N_Vector yv, N_Vector zv) {
  const double *x = data(xv), *y = data(yv);
  double* z = data(zv);
  for (Index i = 0, n = length(xv); i < n; ++i) z[i] = x[i] / y[i];
}

void scale(double c, N_Vector xv, N_Vector zv) {
  const double* x = data(xv);
  double* z = data(zv);
  const Index n = length(xv);
  if (zv == xv) {
    for (Index i = 0; i < n; ++i) z[i] *= c;
  } else if (c == 1.0) {
    for (Index i = 0; i < n; ++i) z[i] = x[i];
  } else if (c == -1.0) {
    for (Index i = 0; i < n; ++i) z[i] = -x[i];
  } else {
    for (Index i = 0; i < n; ++i) z[i] = c * x[i];
  }
}

void absolute(N_Vector xv, N_Vector zv) {
  const double* x = data(xv);
  double* z = data(zv);
  for (Index i = 0, n = length(xv); i < n; ++i) z[i] = std::abs(x[i]);
}

void inverse(N_Vector xv, N_Vector zv) {
  const double* x = data(xv);
  double* z = data(zv);
  for (Index i = 0, n = length(xv); i < n; ++i) z[i] = 1.0 / x[i];
}

void add_constant(N_Vector xv, double b, N_Vector zv) {
  const double* x = data(xv);
  double* z = data(zv);
  for (Index i = 0, n = length(xv); i < n; ++i) z[i] = x[i] + b;
}

double max_norm(N_Vector xv) {
  const double* x = data(xv);
  double m = 0.0;
  for (Index i = 0, n = length(xv); i < n; ++i)
    if (std::abs(x[i]) > m) m = std::abs(x[i]);
  return m;
}

double weighted_square_sum(N_Vector xv, N_Vector wv) {
  const double *x = data(xv), *w = data(wv);
  double sum = 0.0;
  for (Index i = 0, n = length(xv); i < n; ++i) {
    const double p = x[i] * w[i];
    sum += p * p;
  }
  return sum;
}

double weighted_square_sum_masked(N_Vector xv, N_Vector wv, N_Vector idv) {
  const double *x = data(xv), *w = data(wv), *id = data(idv);
  double sum = 0.0;
  for (Index i = 0, n = length(xv); i < n; ++i)
    if (id[i] > 0.0) {
      const double p = x[i] * w[i];
      sum += p * p;
    }
  return sum;
}

double wrms_norm(N_Vector xv, N_Vector wv) {
  return std::sqrt(weighted_square_sum(xv, wv) / static_cast<double>(length(xv)));
}

double wrms_norm_masked(N_Vector xv, N_Vector wv, N_Vector idv) {
  return std::sqrt(weighted_square_sum_masked(xv, wv, idv) / static_cast<double>(length(xv)));
}

int linear_combination(int nvec, double* c, N_Vector* X, N_Vector zv) {
  if (nvec < 1) return -1;
  if (nvec == 1) {
    scale(c[0], X[0], zv);
    return 0;
  }
  if (nvec == 2) {
    linear_sum(c[0], X[0], c[1], X[1], zv);
    return 0;
  }
  double* z = data(zv);
  const Index n = length(zv);
  if (X[0] == zv && c[0] == 1.0) {
    // z += c_i X_i
  } else if (X[0] == zv) {
    for (Index j = 0; j < n; ++j) z[j] *= c[0];
  } else {
    const double* x0 = data(X[0]);
    for (Index j = 0; j < n; ++j) z[j] = c[0] * x0[j];
  }
  for (int i = 1; i < nvec; ++i) {
    const double ci = c[i];
    const double* xi = data(X[i]);
    for (Index j = 0; j < n; ++j) z[j] += ci * xi[j];
  }
  return 0;
}

int scale_add_multi(int nvec, double* a, N_Vector xv, N_Vector* Y, N_Vector* Z) {
  if (nvec < 1) return -1;
  if (nvec == 1) {
    linear_sum(a[0], xv, 1.0, Y[0], Z[0]);
    return 0;
  }
  const double* x = data(xv);
  const Index n = length(xv);
  for (int i = 0; i < nvec; ++i) {
    const double ai = a[i];
    double* z = data(Z[i]);
    if (Y == Z) {
      for (Index j = 0; j < n; ++j) z[j] += ai * x[j];
    } else {
      const double* y = data(Y[i]);
      for (Index j = 0; j < n; ++j) z[j] = ai * x[j] + y[j];
    }
  }
  return 0;
}

/// Z_i = a X_i + b Y_i for each i: SUNDIALS picks its special case of a and b once for the
/// array, and they are those of linear_sum, element by element.
int linear_sum_vector_array(int nvec, double a, N_Vector* X, double b, N_Vector* Y, N_Vector* Z) {
  if (nvec < 1) return -1;
  for (int i = 0; i < nvec; ++i) linear_sum(a, X[i], b, Y[i], Z[i]);
  return 0;
}

/// Z_i = c_i X_i. SUNDIALS' array kernel has no cases for c_i = 1 or -1, but those products
/// are exact, so scale's copy and negation give the same numbers.
int scale_vector_array(int nvec, double* c, N_Vector* X, N_Vector* Z) {
  if (nvec < 1) return -1;
  for (int i = 0; i < nvec; ++i) scale(c[i], X[i], Z[i]);
  return 0;
}

}  // namespace

bool compiled_vector_ops_apply() {
  return (SUNDIALS_VERSION_MAJOR == 6 && SUNDIALS_VERSION_MINOR == 4) ||
         (SUNDIALS_VERSION_MAJOR == 7 && SUNDIALS_VERSION_MINOR == 1);
}

void use_compiled_vector_ops(N_Vector v) {
  if (!compiled_vector_ops_apply()) return;
  N_Vector_Ops ops = v->ops;
  ops->nvlinearsum = &linear_sum;
  ops->nvconst = &constant;
  ops->nvprod = &product;
  ops->nvdiv = &quotient;
  ops->nvscale = &scale;
  ops->nvabs = &absolute;
  ops->nvinv = &inverse;
  ops->nvaddconst = &add_constant;
  ops->nvmaxnorm = &max_norm;
  ops->nvwrmsnorm = &wrms_norm;
  ops->nvwrmsnormmask = &wrms_norm_masked;
  ops->nvwsqrsumlocal = &weighted_square_sum;
  ops->nvwsqrsummasklocal = &weighted_square_sum_masked;
  if (ops->nvlinearcombination) ops->nvlinearcombination = &linear_combination;
  if (ops->nvscaleaddmulti) ops->nvscaleaddmulti = &scale_add_multi;
  if (ops->nvlinearsumvectorarray) ops->nvlinearsumvectorarray = &linear_sum_vector_array;
  if (ops->nvscalevectorarray) ops->nvscalevectorarray = &scale_vector_array;
}

}  // namespace deltasim::sundials
