/* hexcpg C core, internal: the vector kernels the steppers share
 * (hx_methods.c).  Not part of the public interface. */
#ifndef HX_KERNELS_H
#define HX_KERNELS_H

#include "hx_solver.h"

/* out[i] = (base ? base[i] : 0) + sum_{j<m} c[j] k[j n + i], i < n. */
void hx_combine(int m, double *restrict out, const double *restrict base, const double *restrict c,
                const double *restrict k, int n);

/* The dense output's weights w[j] = h w_j(th), j = 0..stages. */
void hx_dense_weights(const hx_tableau *tb, double h, double th, double *w);

#endif
