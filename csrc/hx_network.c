/* Right-hand side and switching functions of a flat CPG network. */
#include "hx_network.h"

#include <stdlib.h>
#include <string.h>

struct hx_network_stepper {
    hx_solver *solver;
    hx_network net;
};

static double input_sum(const hx_network *n, int row, const double *y) {
    double acc = 0.0;
    for (int p = n->in_ptr[row]; p < n->in_ptr[row + 1]; ++p) acc += n->in_w[p] * y[n->in_src[p]];
    return acc;
}

void hx_network_rhs(double t, const double *y, double *dydt, const int *mode, void *ctx) {
    (void)t;
    const hx_network *n = (const hx_network *)ctx;
    for (int i = 0; i < n->n_states; ++i) dydt[i] = 0.0; /* slots no neuron owns stay put */
    for (int h = 0; h < n->n_hopf; ++h) {
        int ix = n->hopf_idx[2 * h], iy = n->hopf_idx[2 * h + 1];
        const hx_hopf_par *p = &n->hopf_par[h];
        double a = p->alpha, mu = p->mu, w = p->omega;
        double x = y[ix] - p->cx, v = y[iy] - p->cy, rad = a * (mu - (x * x + v * v));
        dydt[ix] = rad * x - w * v;
        dydt[iy] = w * x + rad * v;
    }
    for (int s = 0; s < n->n_shift; ++s) {
        int i = n->shift_idx[s];
        const hx_shift_par *p = &n->shift_par[s];
        dydt[i] = (-y[i] + p->k * input_sum(n, s, y)) / p->tau;
    }
    for (int r = 0; r < n->n_thresh; ++r) {
        int i = n->thresh_idx[r];
        const hx_thresh_par *p = &n->thresh_par[r];
        double drive = mode ? (double)mode[r] : (input_sum(n, n->n_shift + r, y) > p->thresh);
        dydt[i] = (-y[i] + p->gain * drive + p->bias) / p->tau;
    }
}

void hx_network_switch(double t, const double *y, double *g, void *ctx) {
    (void)t;
    const hx_network *n = (const hx_network *)ctx;
    for (int r = 0; r < n->n_thresh; ++r)
        g[r] = input_sum(n, n->n_shift + r, y) - n->thresh_par[r].thresh;
}

static int run_one(const hx_network *net, const double *y0, double t0, double t1,
                   const double *t_out, int n_out, double rtol, double atol,
                   double *y_out, hx_stats *stats, double *wd, int *wi) {
    hx_solver s;
    int rc = hx_solver_init(&s, hx_tableau_rkf45(), net->n_states, hx_network_rhs,
                            hx_network_switch, net->n_thresh, (void *)net, t0, y0,
                            rtol, atol, 0.0, wd, wi);
    if (rc != HX_OK) return rc;
    rc = hx_solver_advance(&s, t1, t_out, n_out, y_out);
    if (stats) {
        *stats = s.stats;
        if (rc == HX_OK) stats->t_fail = 0.0;
    }
    return rc;
}

int hx_network_integrate(const hx_network *net, const double *y0, double t0,
                         double t1, const double *t_out, int n_out,
                         double rtol, double atol, double *y_out, hx_stats *stats) {
    const hx_tableau *tab = hx_tableau_rkf45();
    double *wd = malloc(sizeof(double) * hx_solver_work_doubles(net->n_states, net->n_thresh, tab));
    int *wi = malloc(sizeof(int) * (hx_solver_work_ints(net->n_thresh) + 1));
    int rc = (wd && wi) ? run_one(net, y0, t0, t1, t_out, n_out, rtol, atol, y_out, stats, wd, wi)
                        : HX_ERR_NO_MEMORY;
    free(wd);
    free(wi);
    return rc;
}

int hx_network_integrate_batch(const hx_network *shape, int n_batch,
                               const hx_hopf_par *hopf_par, const hx_shift_par *shift_par,
                               const hx_thresh_par *thresh_par, const double *in_w,
                               const double *y0, double t0, double t1,
                               const double *t_out, int n_out, double rtol,
                               double atol, double *y_out, hx_stats *stats, int *status) {
    const hx_tableau *tab = hx_tableau_rkf45();
    const int n = shape->n_states;
    const int n_in = shape->in_ptr[shape->n_shift + shape->n_thresh];
    double *wd = malloc(sizeof(double) * hx_solver_work_doubles(n, shape->n_thresh, tab));
    int *wi = malloc(sizeof(int) * (hx_solver_work_ints(shape->n_thresh) + 1));
    if (!wd || !wi) {
        free(wd);
        free(wi);
        return HX_ERR_NO_MEMORY;
    }
    int worst = HX_OK;
    for (int b = 0; b < n_batch; ++b) {
        hx_network net = *shape;
        net.hopf_par = hopf_par + (size_t)b * shape->n_hopf;
        net.shift_par = shift_par + (size_t)b * shape->n_shift;
        net.thresh_par = thresh_par + (size_t)b * shape->n_thresh;
        net.in_w = in_w + (size_t)b * n_in;
        int rc = run_one(&net, y0 + (size_t)b * n, t0, t1, t_out, n_out, rtol, atol,
                         y_out + (size_t)b * n_out * n, stats + b, wd, wi);
        status[b] = rc;
        if (rc != HX_OK) worst = rc;
    }
    free(wd);
    free(wi);
    return worst;
}

hx_network_stepper *hx_stepper_new(const hx_network *net, const double *y0,
                                   double t0, double rtol, double atol, int *status) {
    hx_network_stepper *st = calloc(1, sizeof *st);
    if (!st) {
        if (status) *status = HX_ERR_NO_MEMORY;
        return NULL;
    }
    st->net = *net;
    st->solver = hx_solver_new(hx_tableau_rkf45(), net->n_states, hx_network_rhs, hx_network_switch,
                               net->n_thresh, &st->net, t0, y0, rtol, atol, 0.0, status);
    if (!st->solver) {
        free(st);
        return NULL;
    }
    return st;
}

int hx_stepper_advance(hx_network_stepper *st, double t_end, const double *t_out,
                       int n_out, double *y_out) {
    return hx_solver_advance(st->solver, t_end, t_out, n_out, y_out);
}

const double *hx_stepper_state(const hx_network_stepper *st) { return st->solver->y; }
double hx_stepper_time(const hx_network_stepper *st) { return st->solver->t; }
void hx_stepper_stats(const hx_network_stepper *st, hx_stats *stats) { *stats = st->solver->stats; }
void hx_stepper_params_changed(hx_network_stepper *st) { hx_solver_reset_modes(st->solver); }

void hx_stepper_set_slots(hx_network_stepper *st, int n, const int *idx, const double *values) {
    int changed = 0;
    for (int i = 0; i < n; ++i) {
        if (st->solver->y[idx[i]] != values[i]) {
            st->solver->y[idx[i]] = values[i];
            changed = 1;
        }
    }
    if (changed) hx_solver_reset_modes(st->solver);
}

void hx_stepper_free(hx_network_stepper *st) {
    if (!st) return;
    hx_solver_free(st->solver);
    free(st);
}
