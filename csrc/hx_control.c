/* Joint targets from neuron outputs. */
#include "hx_control.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

struct hx_controller {
    int n_legs, n_states;
    int *leg_idx;            /* n_legs */
    double *out_w;           /* n_legs x n_states */
    hx_leg_mapping *map;     /* n_legs */
    hx_joint_limits lim;
    double *prev_hip;        /* n_legs: the last tick's hip targets */
    int has_prev;
};

static double clampd(double v, double lo, double hi) { return v < lo ? lo : (v > hi ? hi : v); }

hx_controller *hx_controller_new(int n_legs, int n_states, const int *leg_idx,
                                 const double *out_w, const hx_joint_limits *limits) {
    if (n_legs <= 0 || n_states <= 0 || !leg_idx || !out_w || !limits) return NULL;
    hx_controller *c = calloc(1, sizeof *c);
    if (!c) return NULL;
    c->n_legs = n_legs;
    c->n_states = n_states;
    c->leg_idx = malloc(sizeof(int) * (size_t)n_legs);
    c->out_w = malloc(sizeof(double) * (size_t)n_legs * (size_t)n_states);
    c->map = calloc((size_t)n_legs, sizeof *c->map);
    c->prev_hip = calloc((size_t)n_legs, sizeof(double));
    if (!c->leg_idx || !c->out_w || !c->map || !c->prev_hip) {
        hx_controller_free(c);
        return NULL;
    }
    memcpy(c->leg_idx, leg_idx, sizeof(int) * (size_t)n_legs);
    memcpy(c->out_w, out_w, sizeof(double) * (size_t)n_legs * (size_t)n_states);
    c->lim = *limits;
    return c;
}

void hx_controller_free(hx_controller *c) {
    if (!c) return;
    free(c->leg_idx);
    free(c->out_w);
    free(c->map);
    free(c->prev_hip);
    free(c);
}

void hx_controller_set_mapping(hx_controller *c, int leg, const hx_leg_mapping *m) {
    if (leg >= 0 && leg < c->n_legs) c->map[leg] = *m;
}

void hx_controller_set_outputs(hx_controller *c, const double *out_w) {
    memcpy(c->out_w, out_w, sizeof(double) * (size_t)c->n_legs * (size_t)c->n_states);
}

void hx_controller_reset(hx_controller *c) { c->has_prev = 0; }
int hx_controller_n_legs(const hx_controller *c) { return c->n_legs; }

void hx_controller_targets(hx_controller *c, const double *y, double dt, double *ctrl) {
    const int L = c->n_legs, n = c->n_states;
    const hx_joint_limits *lim = &c->lim;
    for (int i = 0; i < L; ++i) {
        const hx_leg_mapping *m = &c->map[i];
        double hip = clampd(m->hip_scale * (y[c->leg_idx[i]] - m->hip_offset), lim->hip_lo, lim->hip_hi);
        if (c->has_prev && lim->hip_rate > 0.0 && dt > 0.0) {
            double step = lim->hip_rate * dt, d = hip - c->prev_hip[i];
            hip = c->prev_hip[i] + clampd(d, -step, step);
        }
        c->prev_hip[i] = hip;
        double out = 0.0;
        const double *w = c->out_w + (size_t)i * n;
        for (int j = 0; j < n; ++j) out += w[j] * y[j];
        ctrl[i] = hip;
        ctrl[L + i] = clampd(m->foot_offset + m->foot_scale * out, lim->foot_lo, lim->foot_hi);
    }
    c->has_prev = 1;
}

void hx_controller_map(hx_controller *c, int n_steps, const double *Y, double dt, double *ctrl) {
    for (int k = 0; k < n_steps; ++k)
        hx_controller_targets(c, Y + (size_t)k * c->n_states, dt, ctrl + (size_t)k * 2 * c->n_legs);
}
