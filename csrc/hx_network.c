/* Right-hand side and switching functions of a flat CPG network. */
#define _POSIX_C_SOURCE 200809L /* sysconf */
#include "hx_network.h"

#include <pthread.h>
#include <stdlib.h>
#include <unistd.h>
#include <string.h>

/* What the right-hand side can compute once per parameter set instead of
 * once per evaluation: reciprocal time constants, the phase-shift gains k/tau
 * folded into the input weights, the threshold neurons' two drive levels
 * over tau, and the state slots no neuron owns.  Refreshed whenever the
 * parameters change (hx_stepper_params_changed). */
typedef struct {
    const hx_network *net;
    double *shift_rate;    /* n_shift: 1/tau */
    double *shift_w;       /* inputs of the phase-shift rows: w k / tau */
    double *thresh_rate;   /* n_thresh: 1/tau */
    double *thresh_on;     /* n_thresh: (gain + bias) / tau */
    double *thresh_off;    /* n_thresh: bias / tau */
    int *free_slot;        /* slots no neuron owns (their derivative is 0) */
    int n_free;
    int shift_single;      /* every phase-shift neuron has one input (the seed's chains) */
} net_eval;

static size_t eval_doubles(const hx_network *n) {
    return (size_t)n->n_shift * 1u + (size_t)n->in_ptr[n->n_shift] + 3u * (size_t)n->n_thresh;
}

static size_t eval_ints(const hx_network *n) { return (size_t)n->n_states; }

/* Lay the derived arrays over caller workspace and mark the free slots. */
static void eval_bind(net_eval *e, const hx_network *n, double *wd, int *wi) {
    e->net = n;
    e->shift_rate = wd; wd += n->n_shift;
    e->shift_w = wd; wd += n->in_ptr[n->n_shift];
    e->thresh_rate = wd; wd += n->n_thresh;
    e->thresh_on = wd; wd += n->n_thresh;
    e->thresh_off = wd;
    e->free_slot = wi;
    for (int i = 0; i < n->n_states; ++i) wi[i] = 1;
    for (int h = 0; h < n->n_hopf; ++h) wi[n->hopf_idx[2 * h]] = wi[n->hopf_idx[2 * h + 1]] = 0;
    for (int q = 0; q < n->n_shift; ++q) wi[n->shift_idx[q]] = 0;
    for (int r = 0; r < n->n_thresh; ++r) wi[n->thresh_idx[r]] = 0;
    int m = 0;
    for (int i = 0; i < n->n_states; ++i)
        if (wi[i]) wi[m++] = i;
    e->n_free = m;
    e->shift_single = 1;
    for (int q = 0; q < n->n_shift; ++q)
        if (n->in_ptr[q] != q || n->in_ptr[q + 1] != q + 1) e->shift_single = 0;
}

static void eval_refresh(net_eval *e) {
    const hx_network *n = e->net;
    for (int q = 0; q < n->n_shift; ++q) {
        const hx_shift_par *p = &n->shift_par[q];
        double rate = 1.0 / p->tau;
        e->shift_rate[q] = rate;
        for (int i = n->in_ptr[q]; i < n->in_ptr[q + 1]; ++i) e->shift_w[i] = n->in_w[i] * p->k * rate;
    }
    for (int r = 0; r < n->n_thresh; ++r) {
        const hx_thresh_par *p = &n->thresh_par[r];
        double rate = 1.0 / p->tau;
        e->thresh_rate[r] = rate;
        e->thresh_on[r] = (p->gain + p->bias) * rate;
        e->thresh_off[r] = p->bias * rate;
    }
}

/* The solver's right-hand side: hx_network_rhs over the derived arrays.
 * The solver always passes the modes. */
static void eval_rhs(double t, const double *y, double *dydt, const int *mode, void *ctx) {
    (void)t;
    const net_eval *e = (const net_eval *)ctx;
    const hx_network *n = e->net;
    for (int i = 0; i < e->n_free; ++i) dydt[e->free_slot[i]] = 0.0;
    for (int h = 0; h < n->n_hopf; ++h) {
        int ix = n->hopf_idx[2 * h], iy = n->hopf_idx[2 * h + 1];
        const hx_hopf_par *p = &n->hopf_par[h];
        double x = y[ix] - p->cx, v = y[iy] - p->cy, rad = p->alpha * (p->mu - (x * x + v * v));
        dydt[ix] = rad * x - p->omega * v;
        dydt[iy] = p->omega * x + rad * v;
    }
    const int *ptr = n->in_ptr, *src = n->in_src;
    if (e->shift_single) { /* input q is row q's only one */
        for (int q = 0; q < n->n_shift; ++q) {
            int i = n->shift_idx[q];
            dydt[i] = e->shift_w[q] * y[src[q]] - e->shift_rate[q] * y[i];
        }
    } else {
        for (int q = 0; q < n->n_shift; ++q) {
            int i = n->shift_idx[q];
            double acc = -e->shift_rate[q] * y[i];
            for (int p = ptr[q]; p < ptr[q + 1]; ++p) acc += e->shift_w[p] * y[src[p]];
            dydt[i] = acc;
        }
    }
    for (int r = 0; r < n->n_thresh; ++r) {
        int i = n->thresh_idx[r];
        dydt[i] = (mode[r] ? e->thresh_on[r] : e->thresh_off[r]) - e->thresh_rate[r] * y[i];
    }
}

struct hx_network_stepper {
    hx_solver *solver;
    hx_network net;
    net_eval eval;
    double *eval_d;
    int *eval_i;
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

static void eval_switch(double t, const double *y, double *g, void *ctx) {
    hx_network_switch(t, y, g, (void *)((const net_eval *)ctx)->net);
}

/* Everything one integration needs, allocated once and reused over a batch. */
typedef struct {
    double *solver_d, *eval_d;
    int *solver_i, *eval_i;
} workspace;

static void work_free(workspace *w) {
    free(w->solver_d);
    free(w->eval_d);
    free(w->solver_i);
    free(w->eval_i);
}

static int work_alloc(workspace *w, const hx_network *shape) {
    const hx_tableau *tab = hx_tableau_rkf45();
    w->solver_d = malloc(sizeof(double) * hx_solver_work_doubles(shape->n_states, shape->n_thresh, tab));
    w->solver_i = malloc(sizeof(int) * (hx_solver_work_ints(shape->n_thresh) + 1));
    w->eval_d = malloc(sizeof(double) * (eval_doubles(shape) + 1));
    w->eval_i = malloc(sizeof(int) * (eval_ints(shape) + 1));
    if (w->solver_d && w->solver_i && w->eval_d && w->eval_i) return HX_OK;
    work_free(w);
    return HX_ERR_NO_MEMORY;
}

static int run_one(const hx_network *net, const double *y0, double t0, double t1,
                   const double *t_out, int n_out, double rtol, double atol,
                   double *y_out, hx_stats *stats, const workspace *w) {
    net_eval e;
    eval_bind(&e, net, w->eval_d, w->eval_i);
    eval_refresh(&e);
    hx_solver s;
    int rc = hx_solver_init(&s, hx_tableau_rkf45(), net->n_states, eval_rhs,
                            eval_switch, net->n_thresh, (void *)&e, t0, y0,
                            rtol, atol, 0.0, w->solver_d, w->solver_i);
    if (rc != HX_OK) return rc;
    hx_solver_set_affine_switches(&s, 1);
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
    workspace w;
    if (work_alloc(&w, net) != HX_OK) return HX_ERR_NO_MEMORY;
    int rc = run_one(net, y0, t0, t1, t_out, n_out, rtol, atol, y_out, stats, &w);
    work_free(&w);
    return rc;
}

/* A batch job shared by its threads: each takes the next circuit under the
 * lock, so which thread runs a circuit never changes its result. */
typedef struct {
    const hx_network *shape;
    int n_batch, n_in;
    const hx_hopf_par *hopf_par;
    const hx_shift_par *shift_par;
    const hx_thresh_par *thresh_par;
    const double *in_w, *y0, *t_out;
    double t0, t1, rtol, atol;
    int n_out;
    double *y_out;
    hx_stats *stats;
    int *status;
    int next;
    int out_of_memory;
    pthread_mutex_t lock;
} batch_job;

static int take_next(batch_job *job) {
    pthread_mutex_lock(&job->lock);
    int b = job->next < job->n_batch ? job->next++ : -1;
    pthread_mutex_unlock(&job->lock);
    return b;
}

static void *batch_worker(void *arg) {
    batch_job *job = (batch_job *)arg;
    const hx_network *shape = job->shape;
    const int n = shape->n_states;
    workspace w;
    if (work_alloc(&w, shape) != HX_OK) {
        pthread_mutex_lock(&job->lock);
        job->out_of_memory = 1;
        pthread_mutex_unlock(&job->lock);
        return NULL;
    }
    for (int b = take_next(job); b >= 0; b = take_next(job)) {
        hx_network net = *shape;
        net.hopf_par = job->hopf_par + (size_t)b * shape->n_hopf;
        net.shift_par = job->shift_par + (size_t)b * shape->n_shift;
        net.thresh_par = job->thresh_par + (size_t)b * shape->n_thresh;
        net.in_w = job->in_w + (size_t)b * job->n_in;
        job->status[b] = run_one(&net, job->y0 + (size_t)b * n, job->t0, job->t1, job->t_out, job->n_out,
                                 job->rtol, job->atol, job->y_out + (size_t)b * job->n_out * n,
                                 job->stats + b, &w);
    }
    work_free(&w);
    return NULL;
}

int hx_network_integrate_batch(const hx_network *shape, int n_batch,
                               const hx_hopf_par *hopf_par, const hx_shift_par *shift_par,
                               const hx_thresh_par *thresh_par, const double *in_w,
                               const double *y0, double t0, double t1,
                               const double *t_out, int n_out, double rtol,
                               double atol, double *y_out, hx_stats *stats, int *status,
                               int n_threads) {
    if (n_batch < 0 || !shape) return HX_ERR_BAD_ARGUMENT;
    if (n_threads <= 0) n_threads = hx_cpu_count();
    if (n_threads > n_batch) n_threads = n_batch > 0 ? n_batch : 1;
    if (n_threads > HX_MAX_THREADS) n_threads = HX_MAX_THREADS;
    batch_job job = {shape, n_batch, shape->in_ptr[shape->n_shift + shape->n_thresh], hopf_par, shift_par,
                     thresh_par, in_w, y0, t_out, t0, t1, rtol, atol, n_out, y_out, stats, status, 0, 0,
                     PTHREAD_MUTEX_INITIALIZER};
    for (int b = 0; b < n_batch; ++b) status[b] = HX_ERR_NO_MEMORY; /* until a worker runs it */
    pthread_t tid[HX_MAX_THREADS];
    int started = 0;
    for (int i = 1; i < n_threads; ++i) {
        if (pthread_create(&tid[started], NULL, batch_worker, &job) != 0) break; /* run on fewer */
        started++;
    }
    batch_worker(&job); /* the calling thread works too */
    for (int i = 0; i < started; ++i) pthread_join(tid[i], NULL);
    pthread_mutex_destroy(&job.lock);
    int worst = HX_OK;
    for (int b = 0; b < n_batch; ++b)
        if (status[b] != HX_OK) worst = status[b];
    return worst;
}

int hx_cpu_count(void) {
    long n = sysconf(_SC_NPROCESSORS_ONLN);
    return n > 0 ? (int)(n < HX_MAX_THREADS ? n : HX_MAX_THREADS) : 1;
}

hx_network_stepper *hx_stepper_new(const hx_network *net, const double *y0,
                                   double t0, double rtol, double atol, int *status) {
    hx_network_stepper *st = calloc(1, sizeof *st);
    if (!st) {
        if (status) *status = HX_ERR_NO_MEMORY;
        return NULL;
    }
    st->net = *net;
    st->eval_d = malloc(sizeof(double) * (eval_doubles(net) + 1));
    st->eval_i = malloc(sizeof(int) * (eval_ints(net) + 1));
    if (!st->eval_d || !st->eval_i) {
        hx_stepper_free(st);
        if (status) *status = HX_ERR_NO_MEMORY;
        return NULL;
    }
    eval_bind(&st->eval, &st->net, st->eval_d, st->eval_i);
    eval_refresh(&st->eval);
    st->solver = hx_solver_new(hx_tableau_rkf45(), net->n_states, eval_rhs, eval_switch,
                               net->n_thresh, &st->eval, t0, y0, rtol, atol, 0.0, status);
    if (!st->solver) {
        hx_stepper_free(st);
        return NULL;
    }
    hx_solver_set_affine_switches(st->solver, 1);
    return st;
}

int hx_stepper_advance(hx_network_stepper *st, double t_end, const double *t_out,
                       int n_out, double *y_out) {
    return hx_solver_advance(st->solver, t_end, t_out, n_out, y_out);
}

const double *hx_stepper_state(const hx_network_stepper *st) { return st->solver->y; }
double hx_stepper_time(const hx_network_stepper *st) { return st->solver->t; }
void hx_stepper_stats(const hx_network_stepper *st, hx_stats *stats) { *stats = st->solver->stats; }
void hx_stepper_params_changed(hx_network_stepper *st) {
    eval_refresh(&st->eval);
    hx_solver_reset_modes(st->solver);
}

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
    free(st->eval_d);
    free(st->eval_i);
    free(st);
}
