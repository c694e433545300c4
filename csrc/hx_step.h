/* hexcpg C core: what the step API (hexcpg.Simulation) and its Gymnasium
 * environment do every control period, set up once so that a period costs
 * one call each and no Python per value: the recorded closed loop
 * (hx_recorder), a turn or frequency command written into the running
 * network (hx_steering), and the body's state read from the physics'
 * arrays (hx_body_reader). */
#ifndef HX_STEP_H
#define HX_STEP_H

#include "hx_cosim.h"

#ifdef __cplusplus
extern "C" {
#endif

/* hx_closed_loop_recorded's arguments, kept: the recording arrays' row 0
 * (rows contiguous: nq, nv, ns, n_ctrl and 1 doubles apart). */
typedef struct {
    const hx_stage *stages;
    int n_stages;
    hx_physics_step_fn step;
    const void *model;
    void *data;
    double *ctrl;
    int n_ctrl;
    const double *act_force, *act_vel;
    int n_act;
    const double *qpos;
    int nq;
    const double *qvel;
    int nv;
    const double *sens;
    int ns;
    double dt;
    int every;
    double *work, *t_fail;
    double *out_qpos, *out_qvel, *out_sens, *out_ctrl, *out_work;
    int done; /* the chunks the last run completed */
} hx_recorder;

/* hx_closed_loop_recorded for n_samples chunks from t0, recorded into rows
 * row .. row + n_samples - 1. */
int hx_recorder_run(hx_recorder *r, double t0, int row, int n_samples);

/* Where a turn or frequency command goes in a running network: the
 * oscillator (its omega is the frequency), the phase-shift neurons (lag[i]:
 * neuron i's lag among the constants a command gives; NULL: not re-tuned)
 * and the leg neurons (row in thresh, side 0 neither / 1 left / 2 right,
 * base gain and bias, swing fraction). */
typedef struct {
    hx_hopf_par *hopf;
    hx_shift_par *shift;
    int n_shift;
    const int *lag;
    hx_thresh_par *thresh;
    int n_legs;
    const int *leg_row, *leg_side;
    const double *base_gain, *base_bias, *swing;
} hx_steering;

/* A new frequency (set_freq): omega, and with lag each phase-shift neuron's
 * tau[lag[i]] and k[lag[i]].  A new turn (set_turn): each leg neuron's gain
 * f * base gain and bias base bias + base gain * (1 - f) * swing, f its
 * side's factor (1 for neither).  The same operations as a rebuild's; the
 * stepper must be told (hx_stepper_params_changed). */
void hx_steer(const hx_steering *s, int set_freq, double omega, const double *tau, const double *k,
              int set_turn, double f_left, double f_right);

/* Where the body's state is in the physics' arrays (a free joint first:
 * qpos x y z, w x y z; qvel linear then angular), the feet's sensors and
 * the circuit's oscillator (y NULL: no circuit). */
typedef struct {
    const double *qpos, *qvel, *sens;
    int n_legs;
    const int *touch;    /* per leg: its touch sensor's column in sens */
    const int *tip;      /* per leg: its tip position's first column (x, then y, z) */
    const int *leg_qpos; /* the hips' then the feet's qpos columns (NULL: not read) */
    int torso;           /* the body's touch sensor's column */
    double tip_radius, contact_force, contact_clearance;
    const double *y;
    int osc_x, osc_y;
    const hx_hopf_par *hopf;
} hx_body_reader;

/* The values hx_read_body writes before the per-leg ones. */
#define HX_READ_HEAD 14

/* Into out: x, y, z; roll, pitch, yaw (ZYX, yaw in [-pi, pi]); vx, vy, vz;
 * wx, wy, wz; the oscillator's phase about its centre (NAN: no circuit);
 * the body's touch force; then per leg its contact (1: loaded above
 * contact_force or the tip within contact_clearance of the ground, at 0,
 * or at ground[i] when given); then with leg_qpos the hips and the feet. */
void hx_read_body(const hx_body_reader *r, const double *ground, double *out);

#ifdef __cplusplus
}
#endif
#endif
