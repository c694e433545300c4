/* The methods as data (Butcher tableaux with their dense outputs), the
 * vector kernels the steppers share, and fixed-step integration.
 * See hx_solver.h for the contract. */
#include "hx_kernels.h"
#include "hx_solver.h"

#include <math.h>
#include <string.h>

/* ---- tableaux (data) ---------------------------------------------------- */

static const double rkf45_c[6] = {0.0, 1.0 / 4.0, 3.0 / 8.0, 12.0 / 13.0, 1.0, 1.0 / 2.0};
static const double rkf45_a[36] = {
    0, 0, 0, 0, 0, 0,
    1.0 / 4.0, 0, 0, 0, 0, 0,
    3.0 / 32.0, 9.0 / 32.0, 0, 0, 0, 0,
    1932.0 / 2197.0, -7200.0 / 2197.0, 7296.0 / 2197.0, 0, 0, 0,
    439.0 / 216.0, -8.0, 3680.0 / 513.0, -845.0 / 4104.0, 0, 0,
    -8.0 / 27.0, 2.0, -3544.0 / 2565.0, 1859.0 / 4104.0, -11.0 / 40.0, 0};
/* Watts & Shampine's RKF45 propagates the fifth-order solution. */
static const double rkf45_b[6] = {16.0 / 135.0, 0.0, 6656.0 / 12825.0,
                                  28561.0 / 56430.0, -9.0 / 50.0, 2.0 / 55.0};
/* b5 - b4, with b4 = (25/216, 0, 1408/2565, 2197/4104, -1/5, 0). */
static const double rkf45_e[6] = {1.0 / 360.0, 0.0, -128.0 / 4275.0,
                                  -2197.0 / 75240.0, 1.0 / 50.0, 2.0 / 55.0};
/* A free dense output for RKF45: the unique C1 continuous extension of order
 * 4 built on the six stages and f(t + h, y_new) (a seventh "stage" that the
 * next step reuses as its first), whose one remaining free coefficient
 * minimises the integral over [0, 1] of the squared fifth-order residuals.
 * Derived from the Butcher order conditions in exact rational arithmetic;
 * tests/test_solver.py checks the order conditions, the end conditions
 * w(1) = b, w'(0) = e_0, w'(1) = e_6, and the measured order.  Row j holds
 * the coefficients of th, th^2, th^3, th^4 in w_j(th). */
static const double rkf45_dense[28] = {
    1.0, -247887.0 / 97960.0, 3352513.0 / 1322460.0, -156235.0 / 176328.0,
    0.0, 0.0, 0.0, 0.0,
    0.0, 18387968.0 / 3489825.0, -265781248.0 / 31408425.0, 409088.0 / 110205.0,
    0.0, -195530803.0 / 61420920.0, 2319344339.0 / 276394140.0, -9119747.0 / 1939608.0,
    0.0, 120057.0 / 122450.0, -164139.0 / 61225.0, 18618.0 / 12245.0,
    0.0, -274176.0 / 134695.0, 567944.0 / 134695.0, -57774.0 / 26939.0,
    0.0, 3.0 / 2.0, -4.0, 5.0 / 2.0};
static const hx_tableau rkf45 = {"rkf45", 6, 5, 4, rkf45_c, rkf45_a, rkf45_b, rkf45_e, 4, 4, rkf45_dense};

static const double rk4_c[4] = {0.0, 0.5, 0.5, 1.0};
static const double rk4_a[16] = {0, 0, 0, 0, 0.5, 0, 0, 0, 0, 0.5, 0, 0, 0, 0, 1.0, 0};
static const double rk4_b[4] = {1.0 / 6.0, 1.0 / 3.0, 1.0 / 3.0, 1.0 / 6.0};
static const double rk4_e[4] = {0, 0, 0, 0};
static const hx_tableau rk4 = {"rk4", 4, 4, 0, rk4_c, rk4_a, rk4_b, rk4_e, 0, 0, NULL};

const hx_tableau *hx_tableau_rkf45(void) { return &rkf45; }
const hx_tableau *hx_tableau_rk4(void) { return &rk4; }

/* out[i] = base[i] + sum_{j<m} c[j] k[j n + i], one pass over the state with
 * the stage sum in registers.  Called with m a constant in each case of
 * hx_combine() below, so the compiler unrolls the stage sum and vectorises the
 * state loop. */
#if defined(__GNUC__)
#define HX_INLINE static inline __attribute__((always_inline))
#else
#define HX_INLINE static inline
#endif
HX_INLINE void combine_m(int m, double *restrict out, const double *restrict base, const double *restrict c,
                         const double *restrict k, int n) {
    for (int i = 0; i < n; ++i) {
        double acc = 0.0;
        for (int j = 0; j < m; ++j) acc += c[j] * k[(size_t)j * n + i];
        out[i] = base ? base[i] + acc : acc;
    }
}

void hx_combine(int m, double *restrict out, const double *restrict base, const double *restrict c,
                    const double *restrict k, int n) {
    switch (m) {
        case 1: combine_m(1, out, base, c, k, n); break;
        case 2: combine_m(2, out, base, c, k, n); break;
        case 3: combine_m(3, out, base, c, k, n); break;
        case 4: combine_m(4, out, base, c, k, n); break;
        case 5: combine_m(5, out, base, c, k, n); break;
        case 6: combine_m(6, out, base, c, k, n); break;
        case 7: combine_m(7, out, base, c, k, n); break;
        default: combine_m(m, out, base, c, k, n); break;
    }
}

/* The dense output's weights h w_j(th), j = 0..stages. */
void hx_dense_weights(const hx_tableau *tb, double h, double th, double *w) {
    const int S = tb->stages, D = tb->dense_degree;
    for (int j = 0; j <= S; ++j) {
        const double *d = tb->dense + (size_t)j * D;
        double acc = 0.0;
        for (int q = D - 1; q >= 0; --q) acc = (acc + d[q]) * th; /* Horner, no constant term */
        w[j] = h * acc;
    }
}

static int all_finite(const double *v, int n) {
    for (int i = 0; i < n; ++i)
        if (!isfinite(v[i])) return 0;
    return 1;
}

int hx_fixed_integrate(const hx_tableau *tab, int n, hx_rhs_fn f,
                       hx_switch_fn g, int n_switch, void *ctx, double t0,
                       double *y, double h, long n_steps, int save_every,
                       double *y_out, double *work, int *mode, long *nfev) {
    if (!tab || n <= 0 || !f || !(h > 0.0) || n_steps < 0 || tab->stages > HX_MAX_STAGES)
        return HX_ERR_BAD_ARGUMENT;
    const int S = tab->stages;
    double *k = work, *ytmp = work + (size_t)S * n, *gv = ytmp + n;
    long saved = 0;
    for (long step = 0; step < n_steps; ++step) {
        double t = t0 + (double)step * h;
        if (n_switch > 0) {
            g(t, y, gv, ctx);
            for (int j = 0; j < n_switch; ++j) mode[j] = gv[j] > 0.0;
        }
        f(t, y, k, mode, ctx);
        for (int st = 1; st < S; ++st) {
            for (int i = 0; i < n; ++i) {
                double acc = 0.0;
                for (int j = 0; j < st; ++j) acc += tab->a[st * S + j] * k[(size_t)j * n + i];
                ytmp[i] = y[i] + h * acc;
            }
            f(t + tab->c[st] * h, ytmp, k + (size_t)st * n, mode, ctx);
        }
        if (nfev) *nfev += S;
        for (int i = 0; i < n; ++i) {
            double acc = 0.0;
            for (int j = 0; j < S; ++j) acc += tab->b[j] * k[(size_t)j * n + i];
            y[i] += h * acc;
        }
        if (!all_finite(y, n)) return HX_ERR_NONFINITE;
        if (save_every > 0 && y_out && (step + 1) % save_every == 0)
            memcpy(y_out + (size_t)(saved++) * n, y, sizeof(double) * (size_t)n);
    }
    return HX_OK;
}
