/* hexcpg C core: neuron outputs -> joint targets.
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

/* One leg's mapping: rad per unit, state units, m per unit, m. */
typedef struct { double hip_scale, hip_offset, foot_scale, foot_offset; } hx_leg_mapping;

/* Joint limits of the robot: +-hip_range rad, +-foot_range m, hip_rate
 * rad/s the hip target may change at (0 = unlimited). */
typedef struct { double hip_lo, hip_hi, foot_lo, foot_hi, hip_rate; } hx_joint_limits;

typedef struct hx_controller hx_controller;  /* opaque */

/* leg_idx: n_legs state indices of the leg (hip) neurons; out_w: n_legs x
 * n_states weights of the foot-driving outputs (both copied).  Every leg
 * starts with a zero mapping: set it with hx_controller_set_mapping.
 * NULL when out of memory or the arguments are bad. */
hx_controller *hx_controller_new(int n_legs, int n_states, const int *leg_idx,
                                 const double *out_w, const hx_joint_limits *limits);
void hx_controller_free(hx_controller *c);
void hx_controller_set_mapping(hx_controller *c, int leg, const hx_leg_mapping *m);
void hx_controller_set_outputs(hx_controller *c, const double *out_w);
/* Forget the rate limiter's previous targets (the next tick is a first). */
void hx_controller_reset(hx_controller *c);
int hx_controller_n_legs(const hx_controller *c);

/* One control tick from the circuit state y; dt is the time since the
 * previous tick (for the rate limit). */
void hx_controller_targets(hx_controller *c, const double *y, double dt, double *ctrl);

/* Targets for a whole recorded circuit run: Y is n_steps x n_states. */
void hx_controller_map(hx_controller *c, int n_steps, const double *Y, double dt, double *ctrl);

#ifdef __cplusplus
}
#endif
#endif
