/* hexcpg C core: a CPG network from a flat description.
 *
 * Three neuron kinds, each acting on named state slots:
 *  - Hopf pairs (x, y):   dx = a(mu - r^2)u - w v,  dy = w u + a(mu - r^2)v,
 *                         u = x - cx, v = y - cy, r^2 = u^2 + v^2 ((cx, cy): the limit cycle's centre)
 *  - phase-shift neurons: dy = (-y + k * I) / tau,  I = sum_j w_j y_src(j)
 *  - threshold neurons:   dy = (-y + gain * [I > thresh] + bias) / tau
 * The inputs of the last two are one CSR table (phase-shift rows first).
 * Each threshold neuron contributes a switching function I - thresh, so the
 * solver locates every on/off switch instead of stepping across it.
 */
#ifndef HX_NETWORK_H
#define HX_NETWORK_H

#include "hx_solver.h"

#ifdef __cplusplus
extern "C" {
#endif

/* Parameters of each neuron kind (one struct per neuron). */
typedef struct { double alpha, mu, omega, cx, cy; } hx_hopf_par;   /* 1/s, unit^2, rad/s, unit, unit */
typedef struct { double tau, k; } hx_shift_par;            /* s, - */
typedef struct { double tau, gain, thresh, bias; } hx_thresh_par; /* s, -, unit, - */

typedef struct {
    int n_states;
    int n_hopf;
    const int *hopf_idx;            /* 2 * n_hopf: x slot, y slot */
    const hx_hopf_par *hopf_par;    /* n_hopf */
    int n_shift;
    const int *shift_idx;           /* n_shift */
    const hx_shift_par *shift_par;  /* n_shift */
    int n_thresh;
    const int *thresh_idx;          /* n_thresh */
    const hx_thresh_par *thresh_par; /* n_thresh */
    const int *in_ptr;        /* n_shift + n_thresh + 1 */
    const int *in_src;        /* in_ptr[last] */
    const double *in_w;       /* in_ptr[last] */
} hx_network;

void hx_network_rhs(double t, const double *y, double *dydt, const int *mode, void *net);
void hx_network_switch(double t, const double *y, double *g, void *net);

/* Integrate one network from (t0, y0) to t1 with RKF45, sampling at t_out.
 * The derivative runs over constants derived once per call (reciprocal time
 * constants, gains folded into weights); hx_network_rhs is the same
 * function read straight from the parameters.
 * stats (may be NULL) receives the counts and, on failure, t_fail. */
int hx_network_integrate(const hx_network *net, const double *y0, double t0,
                         double t1, const double *t_out, int n_out,
                         double rtol, double atol, double *y_out, hx_stats *stats);

/* A batch of networks with one structure and per-network parameters:
 * hopf_par, shift_par, thresh_par, in_w and y0 are stacked along the batch.
 * status[b] receives each network's return code.  n_threads threads (<= 0:
 * one per online processor, at most HX_MAX_THREADS) share the batch; each
 * network's result does not depend on which thread ran it or how many did. */
#define HX_MAX_THREADS 256
int hx_network_integrate_batch(const hx_network *shape, int n_batch,
                               const hx_hopf_par *hopf_par, const hx_shift_par *shift_par,
                               const hx_thresh_par *thresh_par, const double *in_w,
                               const double *y0, double t0, double t1,
                               const double *t_out, int n_out, double rtol,
                               double atol, double *y_out, hx_stats *stats, int *status,
                               int n_threads);
/* Online processors (at least 1, at most HX_MAX_THREADS). */
int hx_cpu_count(void);

/* Closed-loop use: a solver bound to a network, advanced tick by tick
 * (opaque; the network's arrays must outlive it). */
typedef struct hx_network_stepper hx_network_stepper;

/* NULL on failure; *status (may be NULL) says why. */
hx_network_stepper *hx_stepper_new(const hx_network *net, const double *y0,
                                   double t0, double rtol, double atol, int *status);
int hx_stepper_advance(hx_network_stepper *st, double t_end, const double *t_out,
                       int n_out, double *y_out);
const double *hx_stepper_state(const hx_network_stepper *st);
double hx_stepper_time(const hx_network_stepper *st);
void hx_stepper_stats(const hx_network_stepper *st, hx_stats *stats);
/* Parameters changed in place (the arrays the network points at): re-read
 * the modes and drop the cached derivative. */
void hx_stepper_params_changed(hx_network_stepper *st);
/* Overwrite state slots no neuron owns (sensor inputs) between ticks; the
 * solver re-reads its modes and drops its cached derivative. */
void hx_stepper_set_slots(hx_network_stepper *st, int n, const int *idx, const double *values);
void hx_stepper_free(hx_network_stepper *st);

#ifdef __cplusplus
}
#endif
#endif
