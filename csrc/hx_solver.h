/* hexcpg C core: explicit Runge-Kutta integration with switching events.
 *
 * The stepper is generic: a method is its Butcher tableau (data below), the
 * right-hand side is a function pointer, and discontinuous right-hand sides
 * are described by "switching functions" g_j(t, y) whose sign selects a mode.
 * No allocation happens inside the step loop: either the caller provides the
 * workspace (hx_solver_init, sized by hx_solver_work_doubles/_ints) or
 * hx_solver_new allocates it once.  C99, no dependencies beyond libm.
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
 * error estimate (all zero for a fixed-step method).  The step-size
 * controller's exponents follow from error_order.
 *
 * Dense output: the solution inside a step, y(t + th h) = y + h sum_j
 * w_j(th) K_j, from the stages K_0..K_{stages-1} and K_stages = f(t + h,
 * y_new), which the next step needs anyway, so a sample costs no
 * right-hand-side evaluation.  w_j(th) = sum_k dense[j * dense_degree + k]
 * th^(k+1); dense is (stages + 1) x dense_degree.  An adaptive method must
 * have one (dense_degree > 0). */
typedef struct {
    const char *name;
    int stages;
    int order;          /* order of the propagated solution */
    int error_order;    /* order of the embedded (lower) solution, 0 if none */
    const double *c;
    const double *a;
    const double *b;
    const double *e;
    int dense_order;    /* order of the dense output, 0 if none */
    int dense_degree;   /* its polynomial degree in th, 0 if none */
    const double *dense;
} hx_tableau;

const hx_tableau *hx_tableau_rkf45(void);  /* Fehlberg 4(5), 5th order propagated, C1 4th-order dense output */
const hx_tableau *hx_tableau_rk4(void);    /* classic RK4 */

/* dy/dt = f(t, y; mode).  mode may be NULL when there are no switches. */
typedef void (*hx_rhs_fn)(double t, const double *y, double *dydt,
                          const int *mode, void *ctx);
/* Switching functions: g[j] for j < n_switch.  Mode j is 1 while g_j > 0. */
typedef void (*hx_switch_fn)(double t, const double *y, double *g, void *ctx);

enum {
    HX_OK = 0,
    HX_ERR_STEP_TOO_SMALL = -1,  /* step size below the spacing of doubles at t */
    HX_ERR_NONFINITE = -2,       /* NaN or Inf in the state or derivative */
    HX_ERR_MAX_STEPS = -3,       /* step budget of one advance call exhausted */
    HX_ERR_BAD_ARGUMENT = -4,
    HX_ERR_NO_MEMORY = -5        /* an allocation failed */
};

/* Step budget of one advance call when max_steps is 0: HX_MIN_STEP_BUDGET
 * plus HX_STEPS_PER_UNIT_TIME per unit of the interval.  The seed's circuit
 * needs a few hundred steps per second at rtol 1e-6, so the budget only
 * stops problems that would otherwise run for hours. */
#define HX_MIN_STEP_BUDGET 100000L
#define HX_STEPS_PER_UNIT_TIME 100000.0

/* Solver statistics; t_fail is where a failure happened (0 on success);
 * sample_absmax the largest |y_i| among the samples written (so a binding
 * can check a run for runaway states without reading every sample again). */
typedef struct {
    long nfev, n_accepted, n_rejected, n_switches;
    double t_fail;
    double sample_absmax;
} hx_stats;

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
    long max_steps;      /* per advance call; 0: the default budget above */
    /* state */
    double t;
    double *y;
    int *mode;
    double h;            /* next step size to try (kept across advance calls) */
    double err_prev;     /* the last accepted step's scaled error (PI controller) */
    int last_rejected;   /* the last attempt was rejected: the next step may not grow */
    int k1_valid;
    hx_stats stats;
    /* workspace */
    double *k;           /* stages * n */
    double *ytmp, *ynew, *fnew, *yint;
    double *g0, *g1, *gscratch, *theta;
    int switch_affine;   /* g is affine in y and independent of t (hx_solver_set_affine_switches) */
    double *gproj;       /* (stages + 2) * n_switch: g's linear part applied to each stage, and g(0) */
    /* owned allocations (hx_solver_new), NULL for caller workspace */
    double *own_d;
    int *own_i;
} hx_solver;

/* Number of doubles and ints the workspace needs. */
size_t hx_solver_work_doubles(int n, int n_switch, const hx_tableau *tab);
size_t hx_solver_work_ints(int n_switch);

/* Set up a solver over caller-provided workspace; y0 is copied. */
int hx_solver_init(hx_solver *s, const hx_tableau *tab, int n, hx_rhs_fn f,
                   hx_switch_fn g, int n_switch, void *ctx, double t0,
                   const double *y0, double rtol, double atol, double h0,
                   double *work_d, int *work_i);

/* The same on the heap (an opaque handle for bindings); *status receives
 * HX_OK, HX_ERR_BAD_ARGUMENT or HX_ERR_NO_MEMORY.  Free with hx_solver_free. */
hx_solver *hx_solver_new(const hx_tableau *tab, int n, hx_rhs_fn f, hx_switch_fn g,
                         int n_switch, void *ctx, double t0, const double *y0,
                         double rtol, double atol, double h0, int *status);
void hx_solver_free(hx_solver *s);
void hx_solver_set_max_step(hx_solver *s, double h_max);
/* Declare the switching functions affine in y and independent of t (a
 * network's are: a weighted input sum minus a threshold).  A crossing is
 * then located on the scalar polynomial g(y(t + th h)) = g(y) + sum_j w_j(th)
 * (g(K_j) - g(0)), from S + 2 evaluations of g per located step, instead of
 * a dense state and a call of g per iteration. */
void hx_solver_set_affine_switches(hx_solver *s, int affine);
void hx_solver_set_step_budget(hx_solver *s, long max_steps);
void hx_solver_get_stats(const hx_solver *s, hx_stats *out);
double hx_solver_time(const hx_solver *s);

/* Re-read the modes from the switching functions at the current state
 * (after a caller changed parameters between advance calls). */
void hx_solver_reset_modes(hx_solver *s);

/* Adaptive integration to t_end.  Samples at t_out[0..n_out) (increasing,
 * within [t, t_end]) are written row-major into y_out (n_out x n) from the
 * tableau's dense output (no extra right-hand-side evaluation).  Switching
 * crossings are located on the dense output and the step is restarted
 * there.  Every step, the first and those after a
 * restart included, must be longer than the spacing of doubles at t, and one
 * call takes at most its step budget.  Returns HX_OK or an HX_ERR_* code
 * (stats.t_fail says when). */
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
