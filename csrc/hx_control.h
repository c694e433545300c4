/* hexcpg C core: neuron outputs -> joint targets, and the closed loop.
 *
 * hip target  = clamp(hip_scale * (y_leg - hip_offset)), rate-limited
 * foot target = clamp(foot_offset + foot_scale * y_out)
 * Controls are laid out [hip x n_legs, foot x n_legs].
 */
#ifndef HX_CONTROL_H
#define HX_CONTROL_H

#include "hx_network.h"

#ifdef __cplusplus
extern "C" {
#endif

#define HX_MAX_LEGS 8

typedef struct {
    int n_legs;
    int n_states;
    const int *leg_idx;      /* n_legs: state index of each leg neuron */
    const double *out_w;     /* n_legs x n_states: foot-driving outputs */
    double hip_scale[HX_MAX_LEGS], hip_offset[HX_MAX_LEGS];
    double foot_scale[HX_MAX_LEGS], foot_offset[HX_MAX_LEGS];
    double hip_lo, hip_hi, foot_lo, foot_hi;
    double hip_rate;         /* max |d target / dt| [rad/s]; 0 = unlimited */
    double prev_hip[HX_MAX_LEGS];
    int has_prev;
} hx_controller;

/* One control tick from the circuit state y; dt is the time since the
 * previous tick (for the rate limit). */
void hx_controller_targets(hx_controller *c, const double *y, double dt, double *ctrl);

/* Targets for a whole recorded circuit run: Y is n_steps x n_states. */
void hx_controller_map(hx_controller *c, int n_steps, const double *Y, double dt, double *ctrl);

/* MuJoCo's mj_step, passed in as a pointer so the core has no link-time
 * dependency on MuJoCo. */
typedef void (*hx_physics_step_fn)(const void *model, void *data);

/* Closed loop for n_steps physics steps from physics time t0: at each step
 * advance the circuit to the step's time, write the targets into ctrl (the
 * physics' control buffer), step the physics, and add the actuators'
 * mechanical work sum |force * velocity| * dt to *work.
 * Returns HX_OK or the solver's error code (then *t_fail is set). */
int hx_closed_loop(hx_network_stepper *st, hx_controller *c, hx_physics_step_fn step,
                   const void *model, void *data, double *ctrl, const double *act_force,
                   const double *act_vel, int n_act, double t0, double dt, int n_steps,
                   double *work, double *t_fail);

#ifdef __cplusplus
}
#endif
#endif
