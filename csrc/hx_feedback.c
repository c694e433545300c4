/* Sensory feedback and the rule-based legs. */
#include "hx_feedback.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

/* The body's layout, copied: side, anterior, posterior, contralateral per leg. */
typedef struct {
    int n;
    int *side, *ant, *post, *con;
} layout;

static int layout_copy(layout *l, const hx_body_layout *b) {
    if (!b || b->n_legs <= 0 || !b->side || !b->anterior || !b->posterior || !b->contralateral) return 0;
    size_t n = (size_t)b->n_legs;
    l->n = b->n_legs;
    l->side = malloc(sizeof(int) * n); l->ant = malloc(sizeof(int) * n);
    l->post = malloc(sizeof(int) * n); l->con = malloc(sizeof(int) * n);
    if (!l->side || !l->ant || !l->post || !l->con) return 0;
    memcpy(l->side, b->side, sizeof(int) * n); memcpy(l->ant, b->anterior, sizeof(int) * n);
    memcpy(l->post, b->posterior, sizeof(int) * n); memcpy(l->con, b->contralateral, sizeof(int) * n);
    for (int i = 0; i < l->n; ++i)
        if (l->ant[i] >= l->n || l->post[i] >= l->n || l->con[i] >= l->n || l->con[i] < 0) return 0;
    return 1;
}

static void layout_free(layout *l) { free(l->side); free(l->ant); free(l->post); free(l->con); }

struct hx_reflex {
    int n_legs, first;
    layout body;
    double yaw0;  /* the body's heading at the first call: what the heading hold keeps */
    double pitch_lp;  /* the body's pitch (> 0 nose down), low-passed: what the see-saw hold reads */
    double x0, y0;  /* the body's position then: the line hold's line goes through it along yaw0 */
    double cos0, sin0;  /* of yaw0, once */
    int *leg_idx;
    hx_reflex_par par;
    hx_leg_sensors sens;
    double *prev_y, *prev_foot, *swing_floor, *stance_t, *no_ground_t, *stumble_t, *search_t, *off_hip, *off_lift;
    int *swing, *flags, *found, *airborne;
    long *n_stumble, *n_search;
};

static double clampd(double v, double lo, double hi) { return v < lo ? lo : (v > hi ? hi : v); }

hx_reflex *hx_reflex_new(const hx_body_layout *body, const int *leg_idx, const hx_reflex_par *par,
                         const hx_leg_sensors *sensors) {
    if (!body || body->n_legs <= 0 || !leg_idx || !par || !sensors || !sensors->load || !sensors->shin ||
        !sensors->foot || !sensors->body_quat)
        return NULL;
    int n_legs = body->n_legs;
    hx_reflex *r = calloc(1, sizeof *r);
    if (!r) return NULL;
    if (!layout_copy(&r->body, body)) {
        hx_reflex_free(r);
        return NULL;
    }
    r->n_legs = n_legs;
    r->par = *par;
    r->sens = *sensors;
    size_t n = (size_t)n_legs;
    r->leg_idx = malloc(sizeof(int) * n);
    double **d[] = {&r->prev_y, &r->prev_foot, &r->swing_floor, &r->stance_t, &r->no_ground_t, &r->stumble_t, &r->search_t, &r->off_hip, &r->off_lift};
    int ok = r->leg_idx != NULL;
    for (size_t k = 0; k < sizeof d / sizeof d[0]; ++k) ok = ok && (*d[k] = calloc(n, sizeof(double))) != NULL;
    ok = ok && (r->swing = calloc(n, sizeof(int))) && (r->flags = calloc(n, sizeof(int))) &&
         (r->found = calloc(n, sizeof(int))) &&
         (r->airborne = calloc(n, sizeof(int)));
    ok = ok && (r->n_stumble = calloc(n, sizeof(long))) && (r->n_search = calloc(n, sizeof(long)));
    if (!ok) {
        hx_reflex_free(r);
        return NULL;
    }
    memcpy(r->leg_idx, leg_idx, sizeof(int) * n);
    hx_reflex_reset(r);
    return r;
}

void hx_reflex_free(hx_reflex *r) {
    if (!r) return;
    free(r->leg_idx); free(r->prev_y); free(r->prev_foot); free(r->swing_floor); free(r->stance_t); free(r->no_ground_t); free(r->stumble_t);
    free(r->search_t); free(r->off_hip); free(r->off_lift); free(r->swing); free(r->flags); free(r->found); free(r->airborne);
    free(r->n_stumble); free(r->n_search);
    layout_free(&r->body);
    free(r);
}

void hx_reflex_reset(hx_reflex *r) {
    size_t n = (size_t)r->n_legs;
    memset(r->stance_t, 0, n * sizeof(double));
    memset(r->no_ground_t, 0, n * sizeof(double));
    memset(r->stumble_t, 0, n * sizeof(double));
    memset(r->search_t, 0, n * sizeof(double));
    memset(r->off_hip, 0, n * sizeof(double));
    memset(r->off_lift, 0, n * sizeof(double));
    memset(r->swing_floor, 0, n * sizeof(double));
    memset(r->swing, 0, n * sizeof(int));
    memset(r->flags, 0, n * sizeof(int));
    memset(r->airborne, 0, n * sizeof(int));
    for (size_t i = 0; i < n; ++i) r->found[i] = 1;  /* a walk starts on the ground */
    memset(r->n_stumble, 0, n * sizeof(long));
    memset(r->n_search, 0, n * sizeof(long));
    r->first = 1;
}

void hx_reflex_apply(hx_reflex *r, const double *y, double dt, const double *lo, const double *hi, double *ctrl) {
    const hx_reflex_par *p = &r->par;
    const int L = r->n_legs;
    double a = p->smooth_tau > 0.0 ? 1.0 - exp(-dt / p->smooth_tau) : 1.0;
    for (int i = 0; i < L; ++i) {
        double yl = y[r->leg_idx[i]];
        if (!r->first) {
            /* the leg neuron rises exactly while its drive is on: that is the swing */
            if (yl > r->prev_y[i] && !r->swing[i]) {
                r->swing[i] = 1;
                r->airborne[i] = 0;
                r->swing_floor[i] = ctrl[L + i];  /* the stance level the swing lifts from */
            }
            else if (yl < r->prev_y[i] && r->swing[i]) {
                r->swing[i] = 0;
                r->stance_t[i] = 0.0;
                r->no_ground_t[i] = 0.0;
                r->found[i] = 0;
            }
        }
        r->prev_y[i] = yl;
        double load = *r->sens.load[i], shin = *r->sens.shin[i], foot = *r->sens.foot[i];
        double target = ctrl[L + i];  /* the mapping's foot target, before any reflex */
        int descending = !r->first && target < r->prev_foot[i] - 1e-9;
        int reached = foot - target < p->extend_tol;
        r->prev_foot[i] = target;
        /* a swinging foot that has left the ground and is loaded again while its target is still above
         * the stance level it lifted from has struck something with its tip (a touchdown at that
         * level, as on flat ground, is none) */
        int tip_strike = 0;
        if (r->swing[i] && p->tip_stumble > 0.0) {
            if (load < 0.5 * p->tip_stumble) r->airborne[i] = 1;
            else if (r->airborne[i] && load > p->tip_stumble && target > r->swing_floor[i] + p->extend_tol)
                tip_strike = 1;
        }
        if ((shin > p->stumble_force || tip_strike) && (r->swing[i] || r->stumble_t[i] > 0.0)) {
            if (r->stumble_t[i] <= 0.0) r->n_stumble[i]++;
            r->stumble_t[i] = p->stumble_hold;
        } else if (r->stumble_t[i] > 0.0) {
            r->stumble_t[i] -= dt;
        }
        if (!r->swing[i]) {
            r->stance_t[i] += dt;
            if (load >= p->ground_load && r->search_t[i] <= 0.0) r->found[i] = 1;
            if (r->search_t[i] > 0.0) {
                r->search_t[i] -= dt;
            } else if (!r->found[i] && !descending && reached) {
                /* the foot reached down to its stance position and found nothing since stance began */
                r->no_ground_t[i] += dt;
                if (r->no_ground_t[i] >= p->search_delay) {  /* no ground where stance should be */
                    r->search_t[i] = p->search_hold;
                    r->no_ground_t[i] = 0.0;
                    r->n_search[i]++;
                    r->found[i] = 1;  /* once per stance: set down again, the leg takes what it finds */
                }
            }
        } else {
            r->search_t[i] = 0.0;  /* a new swing ends the search */
        }
    }
    /* the body's tilt from upright: cos(tilt) = 1 - 2 (qx^2 + qy^2) */
    const double *q = r->sens.body_quat;
    double qn = q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3];
    double cos_tilt = qn > 0.0 ? 1.0 - 2.0 * (q[1] * q[1] + q[2] * q[2]) / qn : 1.0;
    /* the heading hold: the body's heading (yaw about the world's z), only when the hold acts */
    const layout *B = &r->body;
    if (p->heading_gain != 0.0) {
        double yaw = qn > 0.0 ? atan2(2.0 * (q[0] * q[3] + q[1] * q[2]), qn - 2.0 * (q[2] * q[2] + q[3] * q[3])) : 0.0;
        const double *pos = r->sens.body_pos;
        if (r->first) {
            r->yaw0 = yaw;
            r->cos0 = cos(yaw);
            r->sin0 = sin(yaw);
            if (pos) { r->x0 = pos[0]; r->y0 = pos[1]; }
        }
        double turned = remainder(yaw - r->yaw0, 6.283185307179586);  /* wrapped to [-pi, pi] */
        if (pos && p->line_gain > 0.0) {  /* left of the line: aim right of the start heading */
            double left = -(pos[0] - r->x0) * r->sin0 + (pos[1] - r->y0) * r->cos0;
            turned += atan(p->line_gain * left);
        }
        for (int i = 0; i < L; ++i) ctrl[i] *= clampd(1.0 + B->side[i] * p->heading_gain * turned, 0.0, 2.0);
    }
    int tipping = cos_tilt < cos(p->support_tilt);
    /* the see-saw hold: the pitch (about the body's y, > 0 nose down) low-passed, so a stride's rocking
     * does not set it off */
    int tail_down = 0;
    if (p->seesaw_shift != 0.0) {  /* off: no work in the loop */
        double sin_pitch = qn > 0.0 ? 2.0 * (q[0] * q[2] - q[3] * q[1]) / qn : 0.0;
        r->pitch_lp += (r->first ? 1.0 : 1.0 - exp(-dt / HX_SEESAW_TAU)) * (asin(clampd(sin_pitch, -1.0, 1.0)) - r->pitch_lp);
        tail_down = -r->pitch_lp > p->seesaw_tilt;
    }
    /* which ends of the body stumble: 1 front (no leg in front), 2 rear (no leg behind) */
    int stumbling_end = 0;
    for (int i = 0; i < L; ++i)
        if (r->stumble_t[i] > 0.0) stumbling_end |= (B->ant[i] < 0 ? 1 : 0) | (B->post[i] < 0 ? 2 : 0);
    /* both ends at once: each posture would shorten the legs the other needs, lowering the whole body */
    if (stumbling_end == 3) stumbling_end = 0;
    for (int i = 0; i < L; ++i) {
        int stumbling = r->stumble_t[i] > 0.0, searching = r->search_t[i] > 0.0, supporting = 0;
        if (r->swing[i] && tipping) {  /* a retracting neighbour needs this leg down */
            supporting = r->search_t[B->con[i]] > 0.0 || (B->ant[i] >= 0 && r->search_t[B->ant[i]] > 0.0) ||
                         (B->post[i] >= 0 && r->search_t[B->post[i]] > 0.0);
        }
        /* a stance leg at the other end from a stumbling one shortens: the body pitches up towards it */
        int climbing = !r->swing[i] && p->climb_drop != 0.0 &&
                       ((B->post[i] < 0 && (stumbling_end & 1)) || (B->ant[i] < 0 && (stumbling_end & 2)));
        double goal_lift = (stumbling ? p->stumble_lift : 0.0) + (searching ? p->search_lift : 0.0) -
                           (supporting ? p->support_drop : 0.0) + (climbing ? p->climb_drop : 0.0);
        int middle = B->ant[i] >= 0 && B->post[i] >= 0;
        double goal_hip = (stumbling ? p->stumble_retract : 0.0) + (searching ? p->search_retract : 0.0) +
                          (tail_down && middle ? p->seesaw_shift : 0.0);
        r->off_lift[i] += a * (goal_lift - r->off_lift[i]);
        r->off_hip[i] += a * (goal_hip - r->off_hip[i]);
        r->flags[i] = stumbling | (searching << 1) | (supporting << 2) | (climbing << 3);
        ctrl[i] = clampd(ctrl[i] - r->off_hip[i], lo[0], hi[0]);
        ctrl[L + i] = clampd(ctrl[L + i] + r->off_lift[i], lo[1], hi[1]);
    }
    r->first = 0;
}

void hx_reflex_active(const hx_reflex *r, int *flags) { memcpy(flags, r->flags, sizeof(int) * (size_t)r->n_legs); }

void hx_reflex_counts(const hx_reflex *r, long *stumbles, long *searches) {
    memcpy(stumbles, r->n_stumble, sizeof(long) * (size_t)r->n_legs);
    memcpy(searches, r->n_search, sizeof(long) * (size_t)r->n_legs);
}

struct hx_rules {
    hx_rules_par par;
    layout body;
    double *state;  /* y x n, s x n */
    int *swing;
    const double *const *load;
};

void hx_rules_free(hx_rules *r) {
    if (!r) return;
    layout_free(&r->body);
    free(r->state);
    free(r->swing);
    free(r);
}

hx_rules *hx_rules_new(const hx_body_layout *body, const hx_rules_par *par, const double *y0,
                       const double *const *load) {
    if (!body || !par || !y0 || !(par->tau > 0.0) || !(par->y_aep > par->y_pep) || !(par->gain > par->y_aep))
        return NULL;
    hx_rules *r = calloc(1, sizeof *r);
    if (!r) return NULL;
    if (!layout_copy(&r->body, body)) {
        hx_rules_free(r);
        return NULL;
    }
    int n = r->body.n;
    r->state = malloc(sizeof(double) * 2 * (size_t)n);
    r->swing = calloc((size_t)n, sizeof(int));
    if (!r->state || !r->swing) {
        hx_rules_free(r);
        return NULL;
    }
    r->par = *par;
    r->load = load;
    memcpy(r->state, y0, sizeof(double) * 2 * (size_t)n);
    for (int i = 0; i < n; ++i) r->swing[i] = r->state[n + i] > 0.0 && r->state[i] < par->y_aep;
    return r;
}

static double progress(const hx_rules *r, int i) {
    const hx_rules_par *p = &r->par;
    return clampd((p->y_aep - r->state[i]) / (p->y_aep - p->y_pep), 0.0, 1.0);
}

const double *hx_rules_step(hx_rules *r, double dt) {
    const hx_rules_par *p = &r->par;
    const int n = r->body.n;
    for (int i = 0; i < n; ++i) {
        if (r->swing[i]) {
            int touched = r->load && p->touch_load > 0.0 && *r->load[i] > p->touch_load &&
                          r->state[i] >= 0.5 * (p->y_aep + p->y_pep);
            if (r->state[i] >= p->y_aep || touched) r->swing[i] = 0;
            continue;
        }
        int post = r->body.post[i], ant = r->body.ant[i], con = r->body.con[i];
        int blocked = (post >= 0 && r->swing[post]) || (p->contra1 > 0.0 && r->swing[con]);
        double e = 0.0;
        if (post >= 0 && !r->swing[post] && progress(r, post) < p->early) e += p->w2;
        if (!r->swing[con] && progress(r, con) < p->early) e += p->w2c;
        double late = p->late < 1.0 ? p->late : 1.0 - 1e-9;
        if (ant >= 0 && !r->swing[ant] && progress(r, ant) > late) e += p->w3 * (progress(r, ant) - late) / (1.0 - late);
        if (!r->swing[con] && progress(r, con) > late) e += p->w3c * (progress(r, con) - late) / (1.0 - late);
        double need = 1.0 - e;
        if (need < p->p_min) need = p->p_min;
        if (!blocked && progress(r, i) >= need) r->swing[i] = 1;
    }
    double ey = exp(-dt / p->tau), es = p->foot_tau > 0.0 ? exp(-dt / p->foot_tau) : 0.0;
    for (int i = 0; i < n; ++i) {
        double drive = r->swing[i] ? p->gain : 0.0;
        r->state[i] = drive + (r->state[i] - drive) * ey;
        double goal = r->swing[i] ? p->foot_amp : -p->foot_amp;
        r->state[n + i] = goal + (r->state[n + i] - goal) * es;
    }
    return r->state;
}

const double *hx_rules_state(const hx_rules *r) { return r->state; }

void hx_rules_swing(const hx_rules *r, int *swing) { memcpy(swing, r->swing, sizeof(int) * (size_t)r->body.n); }
