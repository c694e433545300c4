/* Standalone tests of the C core against published and exact references.
 * Build and run: make -C csrc test */
#include <float.h>
#include <math.h>
#include <stdio.h>
#include <string.h>
#include <stdlib.h>

#include "../hx_abi.h"
#include "../hx_cosim.h"
#include "../hx_feedback.h"
#include "../hx_ik.h"
#include "../hx_network.h"
#include "../hx_solver.h"
#include "../hx_step.h"
#include <time.h>

static int failures = 0, passes = 0;

#define CHECK(cond, ...)                              \
    do {                                              \
        if (cond) {                                   \
            passes++;                                 \
        } else {                                      \
            failures++;                               \
            printf("FAIL %s:%d: ", __FILE__, __LINE__); \
            printf(__VA_ARGS__);                      \
            printf("\n");                             \
        }                                             \
    } while (0)

static void logistic(double t, const double *y, double *dy, const int *m, void *c) {
    (void)t; (void)m; (void)c;
    dy[0] = 0.25 * y[0] * (1.0 - y[0] / 20.0);
}

static void harmonic(double t, const double *y, double *dy, const int *m, void *c) {
    (void)t; (void)m; (void)c;
    dy[0] = y[1];
    dy[1] = -y[0];
}

static void test_tableaux(void) {
    const hx_tableau *tabs[2] = {hx_tableau_rkf45(), hx_tableau_rk4()};
    for (int k = 0; k < 2; ++k) {
        const hx_tableau *t = tabs[k];
        double sb = 0.0, se = 0.0;
        for (int i = 0; i < t->stages; ++i) {
            sb += t->b[i];
            se += t->e[i];
            double row = 0.0;
            for (int j = 0; j < t->stages; ++j) row += t->a[i * t->stages + j];
            CHECK(fabs(row - t->c[i]) < 1e-14, "%s row %d sums to %g, c=%g", t->name, i, row, t->c[i]);
        }
        CHECK(fabs(sb - 1.0) < 1e-14, "%s sum b = %.17g", t->name, sb);
        CHECK(fabs(se) < 1e-14, "%s sum e = %.17g", t->name, se);
    }
}

/* Watts & Shampine's published RKF45 example (logistic growth). */
static void test_watts_shampine(void) {
    const double ref[5] = {2.503220, 5.600091, 10.277734, 14.836827, 17.730166};
    double t_out[5] = {4, 8, 12, 16, 20}, y_out[5], y0 = 1.0, tol = sqrt(DBL_EPSILON);
    double wd[64];
    int wi[1];
    hx_solver s;
    hx_solver_init(&s, hx_tableau_rkf45(), 1, logistic, NULL, 0, NULL, 0.0, &y0, tol, tol, 0.0, wd, wi);
    int rc = hx_solver_advance(&s, 20.0, t_out, 5, y_out);
    CHECK(rc == HX_OK, "logistic rc=%d", rc);
    for (int i = 0; i < 5; ++i) {
        double exact = 20.0 / (1.0 + 19.0 * exp(-t_out[i] / 4.0));
        CHECK(fabs(y_out[i] - ref[i]) < 1e-6, "y(%g)=%.9f published %.6f", t_out[i], y_out[i], ref[i]);
        CHECK(fabs(y_out[i] - exact) < 1e-6, "y(%g)=%.9f exact %.9f", t_out[i], y_out[i], exact);
    }
}

static void test_harmonic(void) {
    double y[2] = {1.0, 0.0}, t_out[1] = {2.0 * M_PI}, y_out[2], wd[64];
    int wi[1];
    hx_solver s;
    hx_solver_init(&s, hx_tableau_rkf45(), 2, harmonic, NULL, 0, NULL, 0.0, y, 1e-9, 1e-12, 0.0, wd, wi);
    int rc = hx_solver_advance(&s, 2.0 * M_PI, t_out, 1, y_out);
    CHECK(rc == HX_OK, "harmonic rc=%d", rc);
    CHECK(fabs(y_out[0] - 1.0) < 1e-6 && fabs(y_out[1]) < 1e-6, "harmonic y=(%g,%g)", y_out[0], y_out[1]);
}

/* Fixed-step RK4: halving h divides the error by about 16. */
static void test_rk4_order(void) {
    double err[2], wd[64];
    int wi[1];
    for (int k = 0; k < 2; ++k) {
        long nsteps = 50L << k;
        double y[2] = {1.0, 0.0};
        hx_fixed_integrate(hx_tableau_rk4(), 2, harmonic, NULL, 0, NULL, 0.0, y,
                           2.0 * M_PI / (double)nsteps, nsteps, 0, NULL, wd, wi, NULL);
        err[k] = hypot(y[0] - 1.0, y[1]);
    }
    double order = log2(err[0] / err[1]);
    CHECK(fabs(order - 4.0) < 0.2, "rk4 measured order %.3f", order);
}

/* One phase-shift neuron fed by a Hopf oscillator on its limit cycle. */
static void test_phase_shift(void) {
    const double w = 2.0 * M_PI, phi = 60.0 * M_PI / 180.0;
    const double tau = tan(phi) / w, k = sqrt(1.0 + tau * tau * w * w);
    int hopf_idx[2] = {0, 1}, shift_idx[1] = {2}, in_ptr[2] = {0, 1}, in_src[1] = {0};
    hx_hopf_par hopf_par[1] = {{5.0, 1.0, w, 0.0, 0.0}};
    hx_shift_par shift_par[1] = {{tau, k}};
    double in_w[1] = {1.0};
    hx_network net = {3, 1, hopf_idx, hopf_par, 1, shift_idx, shift_par, 0, NULL, NULL,
                      in_ptr, in_src, in_w};
    enum { N = 400 };
    double t_out[N], y_out[N * 3], y0[3] = {1.0, 0.0, 0.0};
    for (int i = 0; i < N; ++i) t_out[i] = 20.0 + (double)i / N * 2.0; /* two periods */
    hx_stats stats;
    int rc = hx_network_integrate(&net, y0, 0.0, 22.0, t_out, N, 1e-10, 1e-12, y_out, &stats);
    CHECK(rc == HX_OK, "phase shift rc=%d", rc);
    double ci = 0, si = 0, co = 0, so = 0;
    for (int i = 0; i < N; ++i) {
        double th = w * t_out[i];
        ci += y_out[3 * i] * cos(th); si += y_out[3 * i] * sin(th);
        co += y_out[3 * i + 2] * cos(th); so += y_out[3 * i + 2] * sin(th);
    }
    double lag = atan2(so, co) - atan2(si, ci);
    double gain = hypot(co, so) / hypot(ci, si);
    CHECK(fabs(lag * 180.0 / M_PI - 60.0) < 0.01, "lag %.5f deg", lag * 180.0 / M_PI);
    CHECK(fabs(gain - 1.0) < 1e-4, "gain %.6f", gain);
}

/* A threshold neuron switches exactly where its input crosses. */
static void test_threshold_event(void) {
    const double w = 2.0 * M_PI;
    int hopf_idx[2] = {0, 1}, thr_idx[1] = {2}, in_ptr[2] = {0, 1}, in_src[1] = {0};
    hx_hopf_par hopf_par[1] = {{5.0, 1.0, w, 0.0, 0.0}};
    hx_thresh_par thr_par[1] = {{0.2, 5.0, 0.5, 0.0}};
    double in_w[1] = {1.0};
    hx_network net = {3, 1, hopf_idx, hopf_par, 0, NULL, NULL, 1, thr_idx, thr_par,
                      in_ptr, in_src, in_w};
    double y0[3] = {1.0, 0.0, 0.0}, t_out[1] = {1.0}, y_out[3];
    hx_stats stats;
    int rc = hx_network_integrate(&net, y0, 0.0, 1.0, t_out, 1, 1e-10, 1e-12, y_out, &stats);
    /* x = cos(wt) on the limit cycle: on for t < 1/6 and t > 5/6 of the period.
     * y(t) from 0: on  -> 5(1 - e^{-t/tau}); off -> decay; on again at 5/6. */
    double tau = 0.2, a = 5.0 * (1.0 - exp(-(1.0 / 6.0) / tau));
    double b = a * exp(-(4.0 / 6.0) / tau);
    double exact = 5.0 + (b - 5.0) * exp(-(1.0 / 6.0) / tau);
    CHECK(rc == HX_OK, "threshold rc=%d", rc);
    CHECK(stats.n_switches == 2, "switches %ld", stats.n_switches);
    CHECK(fabs(y_out[2] - exact) < 1e-7, "threshold y(1)=%.10f exact %.10f", y_out[2], exact);
}

/* A degenerate neuron (tau = 1e-300) must fail with a status, never loop:
 * the step floor holds on every path and each call has a step budget. */
static void test_degenerate_fails_fast(void) {
    const double w = 2.0 * M_PI;
    int hopf_idx[2] = {0, 1}, shift_idx[1] = {2}, in_ptr[2] = {0, 1}, in_src[1] = {0};
    hx_hopf_par hopf_par[1] = {{5.0, 1.0, w, 0.0, 0.0}};
    hx_shift_par shift_par[1] = {{1e-300, 1.0}};
    double in_w[1] = {1.0};
    hx_network net = {3, 1, hopf_idx, hopf_par, 1, shift_idx, shift_par, 0, NULL, NULL,
                      in_ptr, in_src, in_w};
    double y0[3] = {1.0, 0.0, 0.0}, t_out[1] = {1.0}, y_out[3];
    hx_stats stats;
    clock_t c0 = clock();
    int rc = hx_network_integrate(&net, y0, 0.0, 1.0, t_out, 1, 1e-6, 1e-9, y_out, &stats);
    double secs = (double)(clock() - c0) / CLOCKS_PER_SEC;
    CHECK(rc == HX_ERR_STEP_TOO_SMALL || rc == HX_ERR_NONFINITE || rc == HX_ERR_MAX_STEPS,
          "degenerate rc=%d", rc);
    CHECK(secs < 5.0, "degenerate problem took %.2f s", secs);
    /* a tiny budget is honoured */
    hx_shift_par ok[1] = {{0.05, 1.0}};
    net.shift_par = ok;
    double wd[64];
    int wi[1];
    hx_solver s;
    hx_solver_init(&s, hx_tableau_rkf45(), 3, hx_network_rhs, NULL, 0, &net, 0.0, y0, 1e-10, 1e-12, 0.0, wd, wi);
    hx_solver_set_step_budget(&s, 5);
    rc = hx_solver_advance(&s, 10.0, NULL, 0, NULL);
    CHECK(rc == HX_ERR_MAX_STEPS, "budget rc=%d", rc);
    CHECK(s.stats.n_accepted + s.stats.n_rejected <= 5, "budget steps %ld", s.stats.n_accepted);
}

static void test_abi(void) {
    int n = 0, structs = 0, found = 0;
    const hx_abi_field *rows = hx_abi_fields(&n);
    CHECK(hx_abi_version() == HX_ABI_VERSION, "abi version");
    for (int i = 0; i < n; i++) {
        if (rows[i].field[0] == '\0') structs++;
        if (!strcmp(rows[i].type, "hx_stats") && !strcmp(rows[i].field, "")) {
            CHECK(rows[i].size == sizeof(hx_stats), "sizeof stats");
            found++;
        }
        if (!strcmp(rows[i].type, "hx_stats") && !strcmp(rows[i].field, "t_fail")) {
            CHECK(rows[i].offset == offsetof(hx_stats, t_fail) && rows[i].size == sizeof(double), "stats.t_fail");
            found++;
        }
    }
    CHECK(structs == 23 && found == 2, "layout table: %d structs, %d rows found", structs, found);
}

/* A closed loop is a list of stages: each runs in order before every physics step, the first sets the
 * state, the later ones see it and the targets the earlier ones wrote; a failing stage stops the loop. */
static double STATE[2] = {1.0, 2.0};
static int steps_taken = 0;
static int source_stage(void *self, hx_step_ctx *ctx) {
    (void)self;
    STATE[0] = ctx->t;
    ctx->y = STATE;
    return HX_OK;
}
static int write_stage(void *self, hx_step_ctx *ctx) {
    ctx->ctrl[0] = ctx->y[0] + ctx->y[1];
    ctx->ctrl[1] = *(double *)self;
    return HX_OK;
}
static int after_stage(void *self, hx_step_ctx *ctx) {
    (void)self;
    ctx->ctrl[1] += ctx->ctrl[0];  /* sees what the stage before it wrote */
    if (ctx->t > 0.0405) {
        ctx->t_fail = ctx->t;
        return HX_ERR_BAD_ARGUMENT;
    }
    return HX_OK;
}
static void count_step(const void *model, void *data) {
    (void)model;
    (void)data;
    steps_taken++;
}

static void test_stage_list(void) {
    double ctrl[2] = {0, 0}, offset = 10.0, work = 0.0, t_fail = -1.0, f = 0.0, v = 0.0;
    hx_stage stages[3] = {{source_stage, NULL}, {write_stage, &offset}, {after_stage, NULL}};
    int rc = hx_closed_loop_stages(stages, 2, count_step, NULL, NULL, ctrl, &f, &v, 1, NULL, 0, 0.0, 0.01, 4, &work,
                                   &t_fail);
    CHECK(rc == HX_OK && steps_taken == 4, "stages: rc %d, %d steps", rc, steps_taken);
    CHECK(fabs(ctrl[0] - (0.03 + 2.0)) < 1e-12 && ctrl[1] == 10.0, "stages wrote %g %g", ctrl[0], ctrl[1]);
    steps_taken = 0;
    rc = hx_closed_loop_stages(stages, 3, count_step, NULL, NULL, ctrl, &f, &v, 1, NULL, 0, 0.0, 0.01, 10, &work,
                               &t_fail);
    CHECK(rc == HX_ERR_BAD_ARGUMENT && steps_taken == 5 && fabs(t_fail - 0.05) < 1e-12,
          "a failing stage stops the loop: rc %d after %d steps, t_fail %g", rc, steps_taken, t_fail);
    CHECK(fabs(ctrl[1] - (10.0 + 0.05 + 2.0)) < 1e-12, "a stage sees the targets before it: %g", ctrl[1]);
    hx_stage empty[1] = {{NULL, NULL}};
    CHECK(hx_closed_loop_stages(empty, 1, count_step, NULL, NULL, ctrl, &f, &v, 1, NULL, 0, 0.0, 0.01, 1, &work,
                                &t_fail) == HX_ERR_BAD_ARGUMENT, "a stage without a function is refused");
}

/* The seed's hexapod (LF LM LR RF RM RR) as hexcpg's body model passes it in, and a one-legged body. */
static const int HEX_SIDE[6] = {1, 1, 1, -1, -1, -1}, HEX_ANT[6] = {-1, 0, 1, -1, 3, 4};
static const int HEX_POST[6] = {1, 2, -1, 4, 5, -1}, HEX_CON[6] = {3, 4, 5, 0, 1, 2};
static const hx_body_layout HEXAPOD = {6, HEX_SIDE, HEX_ANT, HEX_POST, HEX_CON};
static const int ONE_SIDE[1] = {1}, ONE_NONE[1] = {-1}, ONE_CON[1] = {0};
static const hx_body_layout ONE_LEG = {1, ONE_SIDE, ONE_NONE, ONE_NONE, ONE_CON};

/* A leg driven through swing and stance by hand: a shin strike during the
 * swing starts the stumbling correction (hip back, foot up) at once and it
 * ends stumble_hold after the strike; a stance with no load starts the
 * retraction after search_delay, a loaded one never does. */
static void test_reflexes(void) {
    double load = 0.0, shin = 0.0, foot = 0.0;
    const double *lp[1] = {&load}, *sp[1] = {&shin}, *fp[1] = {&foot};
    double quat[4] = {1.0, 0.0, 0.0, 0.0};
    hx_leg_sensors sens = {lp, sp, fp, quat, NULL};
    hx_reflex_par par = {5.0, 0.01, 0.2, 0.1, 1.0, 0.05, 0.012, 0.15, 0.2, 0.003, 0.03, 0.05, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0};
    int idx[1] = {0}, flags[1];
    long ns[1], nr[1];
    double lo[2] = {-1, -1}, hi[2] = {1, 1}, dt = 0.001, y = 1.0;
    hx_reflex *r = hx_reflex_new(&ONE_LEG, idx, &par, &sens);
    CHECK(r != NULL, "reflex created");
    double ctrl[2];
    int first_active = -1, last_active = -1;
    for (int k = 0; k < 400; ++k) {  /* swing: y rises; strike from tick 100 to 120 */
        y += 0.01;
        shin = (k >= 100 && k < 120) ? 10.0 : 0.0;
        ctrl[0] = 0.3; ctrl[1] = 0.0;
        hx_reflex_apply(r, &y, dt, lo, hi, ctrl);
        hx_reflex_active(r, flags);
        if (flags[0] & 1) { if (first_active < 0) first_active = k; last_active = k; }
        if (k == 110) CHECK(fabs(ctrl[0] - 0.1) < 1e-12 && fabs(ctrl[1] - 0.01) < 1e-12, "stumble offsets %g %g", ctrl[0], ctrl[1]);
    }
    CHECK(first_active == 100, "stumble starts at the strike (%d)", first_active);
    CHECK(abs(last_active - (119 + 100)) <= 1, "stumble holds 0.1 s after the last strike (%d)", last_active);
    load = 20.0;
    for (int k = 0; k < 300; ++k) {  /* loaded stance: no retraction */
        y -= 0.01; ctrl[0] = 0.0; ctrl[1] = 0.0;
        hx_reflex_apply(r, &y, dt, lo, hi, ctrl);
        hx_reflex_active(r, flags);
        CHECK(!(flags[0] & 2), "no retraction on ground");
    }
    load = 0.0;
    for (int k = 0; k < 50; ++k) {  /* a swing, then a stance that finds no ground */
        y += 0.01; ctrl[0] = 0.0; ctrl[1] = 0.0;
        hx_reflex_apply(r, &y, dt, lo, hi, ctrl);
    }
    for (int k = 0; k < 100; ++k) {  /* while the foot target still descends it is not looking for ground */
        y -= 0.01; ctrl[0] = 0.0; ctrl[1] = 0.01 - 0.0001 * k; foot = ctrl[1];
        hx_reflex_apply(r, &y, dt, lo, hi, ctrl);
        hx_reflex_active(r, flags);
        CHECK(!(flags[0] & 2), "no retraction while the foot descends");
    }
    foot = 0.0;
    int started = -1;
    for (int k = 0; k < 300; ++k) {  /* no ground: retraction after search_delay */
        y -= 0.01; ctrl[0] = 0.0; ctrl[1] = 0.0;
        hx_reflex_apply(r, &y, dt, lo, hi, ctrl);
        hx_reflex_active(r, flags);
        if ((flags[0] & 2) && started < 0) started = k;
    }
    CHECK(abs(started - 49) <= 1, "retraction starts after search_delay (%d)", started);
    load = 20.0;
    for (int k = 0; k < 200; ++k) {  /* ground found after the hold: no more searching */
        y -= 0.01; ctrl[0] = 0.0; ctrl[1] = 0.0;
        hx_reflex_apply(r, &y, dt, lo, hi, ctrl);
    }
    hx_reflex_counts(r, ns, nr);
    /* the hold ends at 249 with still no ground: once per stance, it does not search again */
    CHECK(ns[0] == 1 && nr[0] == 1, "counts %ld %ld", ns[0], nr[0]);
    hx_reflex_free(r);
}

/* Six legs: a front foot that left the ground in its swing and is loaded
 * again while its target is up (its tip struck a face) starts the stumbling
 * correction, a foot still on the ground at lift-off does not, nor one
 * that lands at the stance level; while LF's correction acts the
 * rear legs in stance raise their feet by climb_drop and the others keep
 * theirs. */
static void test_tip_strike_and_climbing_posture(void) {
    double load[6] = {20, 20, 20, 20, 20, 20}, shin[6] = {0}, foot[6] = {0};
    const double *lp[6], *sp[6], *fp[6];
    for (int i = 0; i < 6; ++i) { lp[i] = &load[i]; sp[i] = &shin[i]; fp[i] = &foot[i]; }
    double quat[4] = {1.0, 0.0, 0.0, 0.0};
    hx_leg_sensors sens = {lp, sp, fp, quat, NULL};
    /* shins off (force 1e9); tip_stumble 5 N, climb_drop 0.02 m, no smoothing */
    hx_reflex_par par = {1e9, 0.01, 0.2, 0.1, 1.0, 0.05, 0.0, 0.0, 0.2, 0.003, 0.0, 0.05, 0.0, 0.02, 5.0, 0.0, 0.0, 0.0, 0.0};
    int idx[6] = {0, 1, 2, 3, 4, 5}, flags[6];
    double lo[2] = {-1, -1}, hi[2] = {1, 1}, dt = 0.001, y[6] = {1, 1, 1, 1, 1, 1};
    hx_reflex *r = hx_reflex_new(&HEXAPOD, idx, &par, &sens);
    CHECK(r != NULL, "reflex created (6 legs)");
    double ctrl[12];
    int struck_at = -1, early = 0, posture_ok = 1, posture_seen = 0;
    for (int k = 0; k < 300; ++k) {
        y[0] += 0.01;                       /* LF swings, the others stand (their neurons decay) */
        for (int i = 1; i < 6; ++i) y[i] -= 0.001;
        load[0] = k < 20 ? 20.0 : (k < 100 ? 0.0 : 10.0);   /* lifts off, then its tip hits at tick 100 */
        for (int i = 0; i < 12; ++i) ctrl[i] = 0.0;
        ctrl[6] = k < 40 ? 0.0005 * k : 0.02;   /* LF's foot target lifts from 0 and stays up */
        hx_reflex_apply(r, y, dt, lo, hi, ctrl);
        hx_reflex_active(r, flags);
        if (k > 0 && k < 100 && (flags[0] & 1)) early = 1;
        if ((flags[0] & 1) && struck_at < 0) struck_at = k;
        if (flags[0] & 1) {
            posture_seen = 1;
            for (int i = 1; i < 6; ++i) {
                double want = (i == 2 || i == 5) ? 0.02 : 0.0;
                if (fabs(ctrl[6 + i] - want) > 1e-12) posture_ok = 0;
            }
        }
    }
    CHECK(!early, "no tip strike while the foot is still on the ground or in the air");
    CHECK(struck_at == 100, "tip strike at the load (%d)", struck_at);
    CHECK(posture_seen && posture_ok, "rear stance legs raised by climb_drop, the others not");
    hx_reflex_reset(r);
    int landed_strike = 0;
    for (int k = 0; k < 300; ++k) {  /* a swing whose foot comes back down to the stance level and lands */
        y[0] += 0.01;
        load[0] = k < 20 ? 20.0 : (k < 150 ? 0.0 : 20.0);
        for (int i = 0; i < 12; ++i) ctrl[i] = 0.0;
        ctrl[6] = k < 150 ? 0.01 * sin(3.14159265358979 * k / 150.0) : 0.0;
        hx_reflex_apply(r, y, dt, lo, hi, ctrl);
        hx_reflex_active(r, flags);
        if (flags[0] & 1) landed_strike = 1;
    }
    CHECK(!landed_strike, "a touchdown at the stance level is no strike");
    hx_reflex_free(r);
}

/* The heading hold scales the left hips by 1 + g e and the right by 1 - g e:
 * e the turn from the start heading, plus atan(line_gain d) with d the
 * distance left of the start line (in the start heading's frame, so the same
 * for a walk that starts facing +y). */
static void test_heading_and_line_hold(void) {
    double load[6] = {20, 20, 20, 20, 20, 20}, shin[6] = {0}, foot[6] = {0};
    const double *lp[6], *sp[6], *fp[6];
    for (int i = 0; i < 6; ++i) { lp[i] = &load[i]; sp[i] = &shin[i]; fp[i] = &foot[i]; }
    double g = 0.8, k = 2.0, lo[2] = {-1, -1}, hi[2] = {1, 1}, y[6] = {0};
    hx_reflex_par par = {1e9, 0.0, 0.0, 0.1, 1.0, 10.0, 0.0, 0.0, 0.2, 0.003, 0.0, 0.05, 0.0, 0.0, 0.0, g, k, 0.0, 0.0};
    int idx[6] = {0, 1, 2, 3, 4, 5};
    for (int facing = 0; facing < 2; ++facing) {
        double yaw0 = facing ? M_PI / 2 : 0.0, quat[4], pos[3] = {0.3, -0.1, 0.1};
        hx_leg_sensors sens = {lp, sp, fp, quat, pos};
        hx_reflex *r = hx_reflex_new(&HEXAPOD, idx, &par, &sens);
        CHECK(r != NULL, "reflex created");
        /* (turn from the start heading, distance left of the start line) -> the expected error */
        double cases[3][2] = {{0.0, 0.0}, {0.1, 0.0}, {-0.05, 0.2}};
        for (int c = 0; c < 3; ++c) {
            double yaw = yaw0 + cases[c][0], d = cases[c][1], ctrl[12];
            quat[0] = cos(yaw / 2); quat[1] = 0.0; quat[2] = 0.0; quat[3] = sin(yaw / 2);
            /* d to the left of the start line: along the start heading's left normal (-sin, cos) */
            pos[0] = 0.3 - d * sin(yaw0) + 0.5 * cos(yaw0); pos[1] = -0.1 + d * cos(yaw0) + 0.5 * sin(yaw0);
            if (c == 0) { pos[0] = 0.3; pos[1] = -0.1; }
            for (int i = 0; i < 12; ++i) ctrl[i] = i < 6 ? 0.2 : 0.0;
            hx_reflex_apply(r, y, 0.001, lo, hi, ctrl);
            double e = cases[c][0] + atan(k * d);
            for (int i = 0; i < 6; ++i)
                CHECK(fabs(ctrl[i] - 0.2 * (1.0 + HEX_SIDE[i] * g * e)) < 1e-9,
                      "facing %d case %d leg %d: hip %g, expected %g", facing, c, i, ctrl[i],
                      0.2 * (1.0 + HEX_SIDE[i] * g * e));
        }
        hx_reflex_free(r);
    }
}

/* The see-saw hold: while the body's low-passed pitch is tail down past seesaw_tilt the middle legs'
 * hips (LM, RM: a front and a rear neighbour each) move back by seesaw_shift, the others' stay; not
 * nose down, not below the tilt once the low-pass has followed, and never with seesaw_shift 0. */
static void test_seesaw_hold(void) {
    double load[6] = {20, 20, 20, 20, 20, 20}, shin[6] = {0}, foot[6] = {0}, quat[4], pos[3] = {0, 0, 0.1};
    const double *lp[6], *sp[6], *fp[6];
    for (int i = 0; i < 6; ++i) { lp[i] = &load[i]; sp[i] = &shin[i]; fp[i] = &foot[i]; }
    hx_leg_sensors sens = {lp, sp, fp, quat, pos};
    double lo[2] = {-1, -1}, hi[2] = {1, 1}, y[6] = {0}, tilt = 6.0 * M_PI / 180.0, shift = 0.5;
    int idx[6] = {0, 1, 2, 3, 4, 5};
    for (int on = 0; on < 2; ++on) {
        hx_reflex_par par = {1e9, 0.0, 0.0, 0.1, 1.0, 10.0, 0.0, 0.0, 0.2, 0.003, 0.0, 0.05, 0.0, 0.0, 0.0, 0.0, 0.0,
                             tilt, on ? shift : 0.0};
        hx_reflex *r = hx_reflex_new(&HEXAPOD, idx, &par, &sens);
        CHECK(r != NULL, "reflex created");
        /* (pitch in degrees, > 0 nose down; seconds held) -> whether the middle legs are moved back after it */
        double cases[4][2] = {{-10.0, 0.01}, {-3.0, 2.0}, {10.0, 2.0}, {-10.0, 2.0}};
        int expect[4] = {1, 0, 0, 1};
        for (int c = 0; c < 4; ++c) {
            double th = cases[c][0] * M_PI / 180.0, ctrl[12];
            quat[0] = cos(th / 2); quat[1] = 0.0; quat[2] = sin(th / 2); quat[3] = 0.0;
            for (double t = 0.0; t < cases[c][1]; t += 0.001) {
                for (int i = 0; i < 12; ++i) ctrl[i] = i < 6 ? 0.2 : 0.0;
                hx_reflex_apply(r, y, 0.001, lo, hi, ctrl);
            }
            for (int i = 0; i < 6; ++i) {
                int middle = i == 1 || i == 4;
                double want = 0.2 - (on && expect[c] && middle ? shift : 0.0);
                CHECK(fabs(ctrl[i] - want) < 1e-9, "seesaw %s, pitch %g deg, leg %d: hip %g, expected %g",
                      on ? "on" : "off", cases[c][0], i, ctrl[i], want);
            }
        }
        hx_reflex_free(r);
    }
}

/* The rule-based legs: rule 1 holds at every tick (no leg lifts off while
 * its posterior neighbour swings) and every leg keeps stepping. */
static void test_rules(void) {
    hx_rules_par par = {0.12, 5.0, 3.4, 0.66, 0.5, 0.3, 0.1, 0.4, 0.1, 0.25, 0.5, 1.0, 1.2, 0.02, 0.0};
    double y0[12] = {3.0, 1.5, 0.9, 1.2, 2.6, 2.0, -1, -1, -1, -1, -1, -1};
    hx_rules *r = hx_rules_new(&HEXAPOD, &par, y0, NULL);
    CHECK(r != NULL, "rules created");
    int prev[6] = {0}, sw[6], onsets[6] = {0}, violations = 0;
    hx_rules_swing(r, prev);
    for (int k = 0; k < 20000; ++k) {
        hx_rules_step(r, 0.001);
        hx_rules_swing(r, sw);
        for (int i = 0; i < 6; ++i) {
            if (sw[i] && !prev[i]) {
                onsets[i]++;
                int post = (i % 3) == 2 ? -1 : i + 1;
                if (post >= 0 && prev[post]) violations++;
            }
        }
        for (int i = 0; i < 6; ++i) prev[i] = sw[i];
    }
    CHECK(violations == 0, "rule 1 violated %d times", violations);
    for (int i = 0; i < 6; ++i) CHECK(onsets[i] >= 10, "leg %d stepped %d times in 20 s", i, onsets[i]);
    hx_rules_free(r);
}

/* Three-joint legs: the inverse kinematics puts the tip where it was asked (forward kinematics of
 * its answer, over the workspace and every mount angle), says when a tip is out of reach, and the
 * stage clamps to the joints' limits and moves no faster than the servos. */
static void test_leg_ik(void) {
    const double mounts[3] = {0.785398, 0.0, -0.785398};
    for (int m = 0; m < 3; ++m) {
        /* mount 1 also with a model's own zero pose: a femur joint below the coxa, offsets */
        hx_leg_ik leg = {0.052, 0.066, 0.133, 0.10, 0.10, 0.07, 0.875, -0.02, mounts[m], 0.10 * tan(mounts[m]),
                         {-9, -9, -9}, {9, 9, 9}, m == 1 ? -0.01 : 0.0, {m == 1 ? 0.1 : 0.0, m == 1 ? -0.3 : 0.0,
                         m == 1 ? -1.2 : 0.0}};
        double worst = 0.0;
        int reach_ok = 1, knee_down = 1;
        for (int a = 0; a <= 20; ++a)
            for (int b = 0; b <= 20; ++b) {
                double tip[3], q[3], back[3];
                hx_ik_tip(&leg, -0.7 + 0.07 * a, -0.02 + 0.002 * b, tip);
                reach_ok &= hx_ik_solve(&leg, tip, q) == 0;
                hx_ik_forward(&leg, q, back);
                for (int k = 0; k < 3; ++k) worst = fmax(worst, fabs(back[k] - tip[k]));
                knee_down &= q[2] + leg.offset[2] <= 0.0;
            }
        CHECK(knee_down, "the knee bends down (mount %d)", m);
        CHECK(reach_ok && worst < 1e-12, "ik round trip, mount %d: worst %.3g m", m, worst);
        double far[3] = {0.0, 0.30, -0.05}, q[3], back[3];
        CHECK(hx_ik_solve(&leg, far, q) == 1, "a tip beyond femur + tibia is out of reach");
        hx_ik_forward(&leg, q, back);
        CHECK(fabs(hypot(hypot(back[0], back[1]) - 0.052, back[2] - leg.femur_z) - 0.199) < 1e-12, "nearest pose: leg stretched");
    }
    /* the stage: limits and the servos' speed */
    hx_leg_ik legs[1] = {{0.052, 0.066, 0.133, 0.10, 0.08, 0.07, 0.875, -0.02, 0.0, 0.0, {-0.2, -3, -3}, {0.2, 3, 3},
                          0.0, {0.0, 0.0, 0.0}}};
    double out[3], prev[3];
    hx_ik_stage st = {1, legs, 5.0, out, prev, 1, NULL, NULL, NULL};
    double ctrl[2] = {0.7, -0.02};  /* coxa wants atan(0.049/0.1) = 0.456 rad: clamped to 0.2 */
    hx_step_ctx ctx = {0.0, 0.002, NULL, ctrl, 0.0};
    CHECK(hx_stage_ik(&st, &ctx) == HX_OK && fabs(out[0] - 0.2) < 1e-15, "coxa clamped to its limit: %g", out[0]);
    ctrl[0] = -0.7;
    hx_stage_ik(&st, &ctx);
    CHECK(fabs(out[0] - (0.2 - 5.0 * 0.002)) < 1e-15, "coxa moves at the servo speed: %g", out[0]);
    double rows[4] = {0.7, -0.02, -0.7, -0.02}, mapped[6];
    st.first = 1;
    hx_ik_map(&st, 2, rows, 0.002, mapped);
    CHECK(fabs(mapped[0] - 0.2) < 1e-15 && fabs(mapped[3] - 0.19) < 1e-15, "hx_ik_map is the stage step by step");
    /* the measured leg space is the inverse of the tip map: a pose solved for (theta, f) reads back as it */
    {
        double tip[3], q[3], qpos[3], measured[2];
        int adr[3] = {2, 0, 1};
        hx_ik_tip(&legs[0], 0.3, 0.01, tip);
        hx_ik_solve(&legs[0], tip, q);
        qpos[2] = q[0]; qpos[0] = q[1]; qpos[1] = q[2];
        hx_ik_stage sense = {1, legs, 0.0, NULL, NULL, 0, qpos, adr, measured};
        CHECK(hx_stage_leg_sense(&sense, &ctx) == HX_OK && fabs(measured[0] - 0.3) < 1e-12 &&
              fabs(measured[1] - 0.01) < 1e-12, "leg sense reads back the swing and lift: %g %g", measured[0], measured[1]);
    }
}

/* A command written in place: omega and each neuron's lag constants; the leg neurons' gain and bias for
 * each side's factor; the body read back: a known pose (yaw 30 deg, pitch 10 deg), contact by load or by
 * clearance, the oscillator's angle about its centre. */
static void test_steer_and_read(void) {
    hx_hopf_par hopf = {1.0, 1.0, 2.0, 0.5, -0.25};
    hx_shift_par shift[3] = {{0.1, 1.1}, {0.1, 1.1}, {0.2, 1.2}};
    hx_thresh_par thresh[3] = {{0.05, 5.0, 0.1, 0.0}, {0.05, 5.0, 0.1, 0.0}, {0.05, 9.0, 0.1, 9.0}};
    int lag[3] = {1, 1, 0}, row[2] = {0, 1}, side[2] = {1, 2};
    double gain[2] = {5.0, 4.0}, bias[2] = {0.0, 1.0}, swing[2] = {0.5, 0.25}, tau[2] = {0.3, 0.4}, k[2] = {1.3, 1.4};
    hx_steering s = {&hopf, shift, 3, lag, thresh, 2, row, side, gain, bias, swing};
    hx_steer(&s, 1, 7.0, tau, k, 1, 0.6, 1.0);
    CHECK(hopf.omega == 7.0 && shift[0].tau == 0.4 && shift[1].k == 1.4 && shift[2].tau == 0.3 && shift[2].k == 1.3,
          "steer: frequency and lags");
    CHECK(thresh[0].gain == 5.0 * 0.6 && thresh[0].bias == 5.0 * (1.0 - 0.6) * 0.5 && thresh[1].gain == 4.0 &&
          thresh[1].bias == 1.0 && thresh[2].gain == 9.0, "steer: turn (%g %g)", thresh[0].gain, thresh[0].bias);
    hx_steer(&s, 0, 1.0, NULL, NULL, 0, 0.0, 0.0);
    CHECK(hopf.omega == 7.0 && thresh[0].gain == 5.0 * 0.6, "steer: nothing asked, nothing written");

    const double yaw = M_PI / 6, pitch = M_PI / 18;
    /* q = yaw about z then pitch about y */
    double qpos[9] = {1.0, 2.0, 0.3, cos(yaw / 2) * cos(pitch / 2), -sin(yaw / 2) * sin(pitch / 2),
                      cos(yaw / 2) * sin(pitch / 2), sin(yaw / 2) * cos(pitch / 2), 0.25, -0.5};
    double qvel[6] = {0.1, 0.2, 0.3, 0.4, 0.5, 0.6};
    /* touch 0, 1; tips (x y z) 2-4, 5-7; torso 8 */
    double sens[9] = {0.0, 0.0, 0.0, 0.0, 0.0045, 0.0, 0.0, 0.02, 0.07};
    int touch[2] = {0, 1}, tip[2] = {2, 5}, legq[4] = {7, 8, 7, 8};
    double y[3] = {0.0, 0.5 + 1.0, -0.25 + 1.0}, out[HX_READ_HEAD + 6];
    hx_body_reader r = {qpos, qvel, sens, 2, touch, tip, legq, 8, 0.002, 0.05, 0.003, y, 1, 2, &hopf};
    hx_read_body(&r, NULL, out);
    CHECK(out[0] == 1.0 && out[2] == 0.3 && fabs(out[3]) < 1e-12 && fabs(out[4] - pitch) < 1e-12 &&
          fabs(out[5] - yaw) < 1e-12, "read: pose (%g %g %g)", out[3], out[4], out[5]);
    CHECK(out[6] == 0.1 && out[11] == 0.6 && fabs(out[12] - M_PI / 4) < 1e-12 && out[13] == 0.07, "read: velocities, phase");
    CHECK(out[14] == 1.0 && out[15] == 0.0 && out[16] == 0.25 && out[19] == -0.5, "read: contact by clearance, joints");
    sens[1] = 0.06;
    double ground[2] = {0.01, 0.0};
    hx_read_body(&r, ground, out);
    CHECK(out[14] == 1.0 && out[15] == 1.0, "read: contact by load, and below the ground's height");
    r.y = NULL;
    hx_read_body(&r, NULL, out);
    CHECK(isnan(out[12]), "read: no circuit, no phase");
}

int main(void) {
    test_steer_and_read();
    test_leg_ik();
    test_reflexes();
    test_tip_strike_and_climbing_posture();
    test_heading_and_line_hold();
    test_seesaw_hold();
    test_rules();
    test_degenerate_fails_fast();
    test_abi();
    test_stage_list();
    test_tableaux();
    test_watts_shampine();
    test_harmonic();
    test_rk4_order();
    test_phase_shift();
    test_threshold_event();
    printf("%d passed, %d failed\n", passes, failures);
    return failures ? 1 : 0;
}
