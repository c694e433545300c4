/* hexcpg C core: explicit Runge-Kutta integration with switching events.
 *
 * The stepper is generic: a method is its Butcher tableau (data below), the
 * right-hand side is a function pointer, and discontinuous right-hand sides
 * are described by "switching functions" g_j(t, y) whose sign selects a mode.
 * No allocation happens inside the step loop: the caller provides the
 * workspace (see hx_solver_worksize).  C99, no dependencies beyond libm.
 */
#ifndef HX_SOLVER_H
#define HX_SOLVER_H

#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

#define HX_MAX_STAGES 8

/* Butcher tableau: a is row-major stages x stages (strictly lower part used),
 * b the weights of the propagated solution, e = b - b_hat the weights of the
 * error estimate (all zero for a fixed-step method). */
typedef struct {
    const char *name;
    int stages;
    int order;          /* order of the propagated solution */
    int error_order;    /* order of the embedded (lower) solution, 0 if none */
    const double *c;
    const double *a;
    const double *b;
    const double *e;
} hx_tableau;

const hx_tableau *hx_tableau_rkf45(void);  /* Fehlberg 4(5), 5th order propagated */
const hx_tableau *hx_tableau_rk4(void);    /* classic RK4 */

/* dy/dt = f(t, y; mode).  mode may be NULL when there are no switches. */
typedef void (*hx_rhs_fn)(double t, const double *y, double *dydt,
                          const int *mode, void *ctx);
/* Switching functions: g[j] for j < n_switch.  Mode j is 1 while g_j > 0. */
typedef void (*hx_switch_fn)(double t, const double *y, double *g, void *ctx);

enum {
    HX_OK = 0,
    HX_ERR_STEP_TOO_SMALL = -1,  /* step size underflow: stiff or singular */
    HX_ERR_NONFINITE = -2,       /* NaN or Inf in the state or derivative */
    HX_ERR_MAX_STEPS = -3,       /* step budget exhausted */
    HX_ERR_BAD_ARGUMENT = -4
};

typedef struct {
    /* problem */
    int n;
    hx_rhs_fn f;
    hx_switch_fn g;
    int n_switch;
    void *ctx;
    const hx_tableau *tab;
    /* controls */
    double rtol, atol;
    double h_max;        /* 0: unlimited */
    long max_steps;      /* per advance call, 0: unlimited */
    /* state */
    double t;
    double *y;
    int *mode;
    double h;            /* next step size to try (kept across advance calls) */
    int k1_valid;
    /* statistics */
    long nfev, n_accepted, n_rejected, n_switches;
    /* where a failure happened */
    double t_fail;
    /* workspace */
    double *k;           /* stages * n */
    double *ytmp, *ynew, *yerr, *fnew, *yint, *ymid, *fmid;
    int mid_valid;
    double *g0, *g1, *gscratch, *theta;
} hx_solver;

/* Number of doubles and ints the workspace needs. */
size_t hx_solver_work_doubles(int n, int n_switch, const hx_tableau *tab);
size_t hx_solver_work_ints(int n_switch);

/* Set up a solver over caller-provided workspace; y0 is copied. */
int hx_solver_init(hx_solver *s, const hx_tableau *tab, int n, hx_rhs_fn f,
                   hx_switch_fn g, int n_switch, void *ctx, double t0,
                   const double *y0, double rtol, double atol, double h0,
                   double *work_d, int *work_i);

/* Re-read the modes from the switching functions at the current state
 * (after a caller changed parameters between advance calls). */
void hx_solver_reset_modes(hx_solver *s);

/* Adaptive integration to t_end.  Samples at t_out[0..n_out) (increasing,
 * within (t, t_end]) are written row-major into y_out (n_out x n) by cubic
 * Hermite interpolation.  Switching crossings are located and the step is
 * restarted there.  Returns HX_OK or an HX_ERR_* code (t_fail says when). */
int hx_solver_advance(hx_solver *s, double t_end, const double *t_out,
                      int n_out, double *y_out);

/* Fixed-step integration with the tableau's b weights: n_steps of size h
 * from (t0, y) in place.  Modes are read at the start of each step.
 * work must hold (stages + 2) * n doubles, mode n_switch ints. */
int hx_fixed_integrate(const hx_tableau *tab, int n, hx_rhs_fn f,
                       hx_switch_fn g, int n_switch, void *ctx, double t0,
                       double *y, double h, long n_steps, int save_every,
                       double *y_out, double *work, int *mode, long *nfev);

#ifdef __cplusplus
}
#endif
#endif
