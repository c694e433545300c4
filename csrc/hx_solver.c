/* Explicit Runge-Kutta stepping with error control and switching events.
 * See hx_solver.h for the contract. */
#include "hx_solver.h"
#include "hx_kernels.h"

#include <float.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

/* Step-size control.  An accepted step of scaled error err sets the next
 * step with a PI controller (Gustafsson 1991; Hairer & Wanner, Solving ODEs
 * II, IV.2): h_new = h * SAFETY * err^(-PI_ALPHA/q1) * err_prev^(PI_BETA/q1),
 * q1 = error_order + 1, err_prev the last accepted step's error (at least
 * ERR_PREV_MIN); the factor lies in [SHRINK_ACCEPTED, GROW_MAX], and it may
 * not exceed 1 right after a rejection.  A rejected step shrinks by
 * SAFETY * err^(-1/q1), within [SHRINK_REJECTED, 1]. */
static const double SAFETY = 0.9;
static const double PI_ALPHA = 0.7;
static const double PI_BETA = 0.4;
static const double ERR_PREV_MIN = 1e-4;
static const double GROW_MAX = 5.0;
static const double SHRINK_ACCEPTED = 0.2;
static const double SHRINK_REJECTED = 0.1;
/* A step whose stages overflowed is retried this much shorter. */
static const double SHRINK_NONFINITE = 0.25;
/* A step below this many ulps of t cannot advance t meaningfully. */
static const double FLOOR_ULPS = 16.0;
/* Switching-time location: at most this many Illinois iterations, to this
 * fraction of the step. */
enum { LOCATE_MAX_ITER = 80 };
static const double LOCATE_TOL = 1e-14;

/* ---- workspace ---------------------------------------------------------- */

size_t hx_solver_work_doubles(int n, int n_switch, const hx_tableau *tab) {
    return (size_t)(tab->stages + 5) * (size_t)n + (size_t)(tab->stages + 6) * (size_t)n_switch;
}

size_t hx_solver_work_ints(int n_switch) { return (size_t)n_switch; }

static double h_floor(double t) { return FLOOR_ULPS * DBL_EPSILON * fmax(fabs(t), 1.0); }

static int all_finite(const double *v, int n) {
    for (int i = 0; i < n; ++i)
        if (!isfinite(v[i])) return 0;
    return 1;
}

/* Hairer-Norsett-Wanner starting step from one extra evaluation. */
static double initial_step(hx_solver *s) {
    const int n = s->n;
    double d0 = 0.0, d1 = 0.0;
    for (int i = 0; i < n; ++i) {
        double sc = s->atol + s->rtol * fabs(s->y[i]);
        d0 = fmax(d0, fabs(s->y[i]) / sc);
        d1 = fmax(d1, fabs(s->k[i]) / sc);
    }
    double h0 = (d0 < 1e-5 || d1 < 1e-5) ? 1e-6 : 0.01 * d0 / d1;
    for (int i = 0; i < n; ++i) s->ytmp[i] = s->y[i] + h0 * s->k[i];
    s->f(s->t + h0, s->ytmp, s->fnew, s->mode, s->ctx);
    s->stats.nfev++;
    double d2 = 0.0;
    for (int i = 0; i < n; ++i) {
        double sc = s->atol + s->rtol * fabs(s->y[i]);
        d2 = fmax(d2, fabs(s->fnew[i] - s->k[i]) / sc / h0);
    }
    double p = (double)(s->tab->error_order + 1);
    double h1 = (fmax(d1, d2) <= 1e-15) ? fmax(1e-6, h0 * 1e-3)
                                         : pow(0.01 / fmax(d1, d2), 1.0 / p);
    return fmin(100.0 * h0, h1);
}

void hx_solver_reset_modes(hx_solver *s) {
    s->k1_valid = 0;
    if (s->n_switch <= 0) return;
    s->g(s->t, s->y, s->g0, s->ctx);
    for (int j = 0; j < s->n_switch; ++j) s->mode[j] = s->g0[j] > 0.0;
}

int hx_solver_init(hx_solver *s, const hx_tableau *tab, int n, hx_rhs_fn f,
                   hx_switch_fn g, int n_switch, void *ctx, double t0,
                   const double *y0, double rtol, double atol, double h0,
                   double *work_d, int *work_i) {
    if (!s || !tab || n <= 0 || !f || (n_switch > 0 && !g) || !(rtol >= 0.0) ||
        !(atol >= 0.0) || (rtol == 0.0 && atol == 0.0) || tab->stages > HX_MAX_STAGES ||
        tab->error_order <= 0 || tab->dense_degree <= 0 || !tab->dense)
        return HX_ERR_BAD_ARGUMENT;
    memset(s, 0, sizeof *s);
    s->n = n;
    s->f = f;
    s->g = g;
    s->n_switch = n_switch > 0 ? n_switch : 0;
    s->ctx = ctx;
    s->tab = tab;
    s->rtol = rtol;
    s->atol = atol;
    s->t = t0;
    double *w = work_d;
    s->k = w; w += (size_t)tab->stages * n;
    s->y = w; w += n;
    s->ytmp = w; w += n;
    s->ynew = w; w += n;
    s->fnew = w; w += n;
    s->yint = w; w += n; /* interpolated states */
    s->g0 = w; w += s->n_switch;
    s->g1 = w; w += s->n_switch;
    s->gscratch = w; w += s->n_switch;
    s->theta = w; w += s->n_switch;
    s->gproj = w;
    s->mode = work_i;
    memcpy(s->y, y0, sizeof(double) * (size_t)n);
    s->err_prev = ERR_PREV_MIN;
    hx_solver_reset_modes(s);
    s->h = h0 > 0.0 && isfinite(h0) ? h0 : 0.0;
    return HX_OK;
}

hx_solver *hx_solver_new(const hx_tableau *tab, int n, hx_rhs_fn f, hx_switch_fn g,
                         int n_switch, void *ctx, double t0, const double *y0,
                         double rtol, double atol, double h0, int *status) {
    int rc = HX_ERR_BAD_ARGUMENT;
    hx_solver *s = NULL;
    double *wd = NULL;
    int *wi = NULL;
    if (tab && n > 0 && tab->stages <= HX_MAX_STAGES && tab->dense_degree > 0) {
        rc = HX_ERR_NO_MEMORY;
        s = malloc(sizeof *s);
        wd = malloc(sizeof(double) * hx_solver_work_doubles(n, n_switch > 0 ? n_switch : 0, tab));
        wi = malloc(sizeof(int) * (hx_solver_work_ints(n_switch > 0 ? n_switch : 0) + 1));
        if (s && wd && wi)
            rc = hx_solver_init(s, tab, n, f, g, n_switch, ctx, t0, y0, rtol, atol, h0, wd, wi);
    }
    if (rc != HX_OK) {
        free(s);
        free(wd);
        free(wi);
        s = NULL;
    } else {
        s->own_d = wd;
        s->own_i = wi;
    }
    if (status) *status = rc;
    return s;
}

void hx_solver_free(hx_solver *s) {
    if (!s) return;
    free(s->own_d);
    free(s->own_i);
    free(s);
}

void hx_solver_set_max_step(hx_solver *s, double h_max) { s->h_max = h_max > 0.0 ? h_max : 0.0; }
void hx_solver_set_affine_switches(hx_solver *s, int affine) { s->switch_affine = affine != 0; }
void hx_solver_set_step_budget(hx_solver *s, long max_steps) { s->max_steps = max_steps > 0 ? max_steps : 0; }
void hx_solver_get_stats(const hx_solver *s, hx_stats *out) { *out = s->stats; }
double hx_solver_time(const hx_solver *s) { return s->t; }

static int fail(hx_solver *s, int code) {
    s->stats.t_fail = s->t;
    return code;
}

/* ---- one step ------------------------------------------------------------ */

/* Stages from k[0] = f(t, y); writes the propagated solution to yout and
 * returns the scaled error norm (Watts-Shampine test |err_i| <= rtol*|y_i| +
 * atol, with |y_i| the mean of the step's two ends), or INFINITY for a
 * non-finite result.  Stages 1.. are overwritten; k[0] is kept. */
static double rk_stages(hx_solver *s, double h, double *yout) {
    const hx_tableau *tb = s->tab;
    const int n = s->n, S = tb->stages;
    double c[HX_MAX_STAGES] = {0.0};
    for (int st = 1; st < S; ++st) {
        for (int j = 0; j < st; ++j) c[j] = h * tb->a[st * S + j];
        hx_combine(st, s->ytmp, s->y, c, s->k, n);
        s->f(s->t + tb->c[st] * h, s->ytmp, s->k + (size_t)st * n, s->mode, s->ctx);
    }
    s->stats.nfev += S - 1;
    for (int j = 0; j < S; ++j) c[j] = h * tb->b[j];
    hx_combine(S, yout, s->y, c, s->k, n);
    double *est = s->ytmp; /* the error estimate h sum e_j k_j */
    for (int j = 0; j < S; ++j) c[j] = h * tb->e[j];
    hx_combine(S, est, NULL, c, s->k, n);
    double err = 0.0;
    for (int i = 0; i < n; ++i) {
        double sc = s->rtol * 0.5 * (fabs(s->y[i]) + fabs(yout[i])) + s->atol;
        double r = fabs(est[i]) / sc;
        if (!(r <= err)) err = r; /* also catches NaN */
    }
    return isfinite(err) ? err : INFINITY;
}

static double rk_step(hx_solver *s, double h) { return rk_stages(s, h, s->ynew); }

/* The dense output at fraction th of the step of size h just computed (its
 * stages in k, f at its end in fnew). */
static void dense_eval(const hx_solver *s, double h, double th, double *out) {
    const int S = s->tab->stages, n = s->n;
    double w[HX_MAX_STAGES + 1];
    hx_dense_weights(s->tab, h, th, w);
    /* the stages K_0..K_{S-1} and f at the step's end are S + 1 vectors:
     * combine the stages, then add the last */
    hx_combine(S, out, s->y, w, s->k, n);
    for (int i = 0; i < n; ++i) out[i] += w[S] * s->fnew[i];
}

/* For affine switches: g's linear part applied to every stage of the step
 * (K_0..K_{S-1} and f at its end), into gproj (row j: the n_switch values). */
static void project_stages(hx_solver *s) {
    const int n = s->n, S = s->tab->stages, ns = s->n_switch;
    double *g_zero = s->gproj + (size_t)(S + 1) * ns;
    memset(s->yint, 0, sizeof(double) * (size_t)n);
    s->g(s->t, s->yint, g_zero, s->ctx);
    for (int j = 0; j <= S; ++j) {
        const double *kj = j < S ? s->k + (size_t)j * n : s->fnew;
        double *row = s->gproj + (size_t)j * ns;
        s->g(s->t, kj, row, s->ctx);
        for (int q = 0; q < ns; ++q) row[q] -= g_zero[q];
    }
}

/* Switching function j at fraction c of the step. */
static double switch_at(hx_solver *s, double h, double c, int j) {
    if (s->switch_affine) {
        double w[HX_MAX_STAGES + 1], acc = s->g0[j];
        hx_dense_weights(s->tab, h, c, w);
        for (int q = 0; q <= s->tab->stages; ++q) acc += w[q] * s->gproj[(size_t)q * s->n_switch + j];
        return acc;
    }
    dense_eval(s, h, c, s->yint);
    s->g(s->t + c * h, s->yint, s->gscratch, s->ctx);
    return s->gscratch[j];
}

/* Fraction of the step where switching function j crosses (Illinois). */
static double locate_crossing(hx_solver *s, double h, int j) {
    double a = 0.0, b = 1.0, ga = s->g0[j], gb = s->g1[j];
    int side = 0;
    for (int it = 0; it < LOCATE_MAX_ITER && (b - a) > LOCATE_TOL; ++it) {
        double c = (a * gb - b * ga) / (gb - ga);
        if (!(c > a && c < b)) c = 0.5 * (a + b);
        double gc = switch_at(s, h, c, j);
        if ((gc > 0.0) == (ga > 0.0)) {
            a = c; ga = gc;
            if (side == -1) gb *= 0.5;
            side = -1;
        } else {
            b = c; gb = gc;
            if (side == 1) ga *= 0.5;
            side = 1;
        }
    }
    return b; /* the first point on the new side */
}

static void note_sample(hx_solver *s, const double *row) {
    double m = s->stats.sample_absmax;
    for (int i = 0; i < s->n; ++i) m = fmax(m, fabs(row[i]));
    s->stats.sample_absmax = m;
}

static void copy_sample(hx_solver *s, double *row) {
    memcpy(row, s->y, sizeof(double) * (size_t)s->n);
    note_sample(s, row);
}

static void emit(hx_solver *s, double h, const double *t_out, int n_out,
                 double *y_out, int *iout, double t_hi) {
    while (*iout < n_out && t_out[*iout] <= t_hi) {
        double th = (t_out[*iout] - s->t) / h;
        if (th < 0.0) th = 0.0;
        if (th > 1.0) th = 1.0;
        double *row = y_out + (size_t)(*iout) * s->n;
        dense_eval(s, h, th, row);
        note_sample(s, row);
        (*iout)++;
    }
}

static void accept(hx_solver *s, double h) {
    s->t += h;
    memcpy(s->y, s->ynew, sizeof(double) * (size_t)s->n);
    memcpy(s->k, s->fnew, sizeof(double) * (size_t)s->n);
    if (s->n_switch) memcpy(s->g0, s->g1, sizeof(double) * (size_t)s->n_switch);
    s->stats.n_accepted++;
}

/* The factor after a rejected step of scaled error err (> 1). */
static double reject_factor(const hx_solver *s, double err) {
    double fac = SAFETY * pow(err, -1.0 / (double)(s->tab->error_order + 1));
    return fmin(1.0, fmax(SHRINK_REJECTED, fac));
}

/* The PI factor after an accepted step of scaled error err (<= 1). */
static double accept_factor(const hx_solver *s, double err) {
    const double q1 = (double)(s->tab->error_order + 1);
    double hi = s->last_rejected ? 1.0 : GROW_MAX;
    double fac = err > 0.0 ? SAFETY * pow(err, -PI_ALPHA / q1) * pow(s->err_prev, PI_BETA / q1) : hi;
    return fmin(hi, fmax(SHRINK_ACCEPTED, fac));
}

static void note_accepted(hx_solver *s, double err) {
    s->err_prev = fmax(err, ERR_PREV_MIN);
    s->last_rejected = 0;
}

int hx_solver_advance(hx_solver *s, double t_end, const double *t_out,
                      int n_out, double *y_out) {
    const int n = s->n, ns = s->n_switch;
    int iout = 0;
    while (iout < n_out && t_out[iout] <= s->t) {
        copy_sample(s, y_out + (size_t)iout * n);
        iout++;
    }
    if (!s->k1_valid) {
        s->f(s->t, s->y, s->k, s->mode, s->ctx);
        s->stats.nfev++;
        s->k1_valid = 1;
        if (!all_finite(s->k, n) || !all_finite(s->y, n)) return fail(s, HX_ERR_NONFINITE);
        if (ns) s->g(s->t, s->y, s->g0, s->ctx);
    }
    if (!(s->h > 0.0)) s->h = initial_step(s);
    const double span = t_end - s->t;
    const long budget = s->max_steps > 0 ? s->max_steps
                        : HX_MIN_STEP_BUDGET + (long)fmin(1e15, HX_STEPS_PER_UNIT_TIME * fmax(span, 0.0));
    long steps = 0;
    while (s->t < t_end) {
        /* every attempt counts, rejected ones and restarts at switches too */
        if (steps++ >= budget) return fail(s, HX_ERR_MAX_STEPS);
        double h = s->h;
        if (!isfinite(h)) h = t_end - s->t;
        if (s->h_max > 0.0 && h > s->h_max) h = s->h_max;
        int clipped = 0;
        if (s->t + h >= t_end || t_end - (s->t + h) < h_floor(t_end)) {
            h = t_end - s->t;
            clipped = 1;
        }
        /* the floor holds on every path: first steps, restarts, shrunk steps */
        if (!(h > h_floor(s->t)) && !(clipped && h > 0.0)) return fail(s, HX_ERR_STEP_TOO_SMALL);
        double err = rk_step(s, h);
        if (err > 1.0) {
            s->stats.n_rejected++;
            s->h = h * (isfinite(err) ? reject_factor(s, err) : SHRINK_NONFINITE);
            s->last_rejected = 1;
            if (s->h < h_floor(s->t)) return fail(s, isfinite(err) ? HX_ERR_STEP_TOO_SMALL : HX_ERR_NONFINITE);
            continue;
        }
        s->f(s->t + h, s->ynew, s->fnew, s->mode, s->ctx);
        s->stats.nfev++;
        double h_next = h * accept_factor(s, err);
        if (ns) {
            s->g(s->t + h, s->ynew, s->g1, s->ctx);
            double th_star = 2.0;
            int projected = 0;
            for (int j = 0; j < ns; ++j) {
                int before = s->g0[j] > 0.0, after = s->g1[j] > 0.0;
                if (after != s->mode[j] && before == s->mode[j] && s->switch_affine && !projected) {
                    project_stages(s);
                    projected = 1;
                }
                s->theta[j] = 2.0;
                if (after != s->mode[j]) {
                    /* a switch already past at the step's start (a landing
                     * that rounded onto the other side) flips there */
                    s->theta[j] = before == s->mode[j] ? locate_crossing(s, h, j) : 0.0;
                    if (s->theta[j] < th_star) th_star = s->theta[j];
                }
            }
            if (th_star <= 1.0) {
                /* Restart at the earliest crossing so that no step straddles
                 * a discontinuity of the right-hand side. */
                double hs = th_star * h;
                if (hs > h_floor(s->t)) {
                    double e2 = rk_step(s, hs);
                    if (e2 > 1.0) { /* rare: retry with a smaller step */
                        s->stats.n_rejected++;
                        s->h = hs * 0.5;
                        s->last_rejected = 1;
                        continue;
                    }
                    s->f(s->t + hs, s->ynew, s->fnew, s->mode, s->ctx);
                    s->stats.nfev++;
                    emit(s, hs, t_out, n_out, y_out, &iout, s->t + hs);
                    s->g(s->t + hs, s->ynew, s->g1, s->ctx);
                    accept(s, hs);
                    note_accepted(s, e2);
                }
                /* Flip every switch that crosses at this instant; the landing
                 * may sit a rounding error short of the new side, so the
                 * flip follows the located time, not the sign there. */
                double th_tol = th_star * (1.0 + 1e-9) + 1e-12;
                for (int j = 0; j < ns; ++j) {
                    /* also every switch whose crossing the accurate landing
                     * state shows to be behind it: two switches that cross
                     * within the dense output's error of each other (legs
                     * in phase) flip together */
                    int past = s->theta[j] <= 1.0 && ((s->g0[j] > 0.0) != s->mode[j]);
                    if (s->theta[j] <= th_tol || past) {
                        s->mode[j] = !s->mode[j];
                        s->stats.n_switches++;
                    }
                }
                s->f(s->t, s->y, s->k, s->mode, s->ctx);
                s->stats.nfev++;
                /* The first step after a switch: the controller's proposal
                 * from the step that found the crossing, no longer than that
                 * step.  (Re-estimating it from the new derivatives, as at
                 * the start, cost 10 % more evaluations on the tripod
                 * circuit at matched error: docs/solver.md.) */
                s->h = fmin(h_next, h);
                continue;
            }
        }
        emit(s, h, t_out, n_out, y_out, &iout, s->t + h);
        accept(s, h);
        note_accepted(s, err);
        /* A step shortened to land on t_end says nothing about the next one. */
        if (!clipped || h_next > s->h) s->h = h_next;
        if (!all_finite(s->y, n)) return fail(s, HX_ERR_NONFINITE);
    }
    while (iout < n_out) { /* samples at t_end within rounding */
        copy_sample(s, y_out + (size_t)iout * n);
        iout++;
    }
    return HX_OK;
}
