"""Where each foot's load goes: stance loads, and feet that drag on the
ground while they swing forward (pure functions of a trajectory).

A leg swings forward while its hip's commanded angle rises (the leg neuron
is charging: its drive is on); it drags when its foot carries more than
LOAD_N then.  These say why a climb stalls: a foot that meets the slope or
a riser during its swing pushes the body back instead of stepping over.
"""
from __future__ import annotations

import numpy as np


#: A foot carries load above this normal force [N] (as the contact flag's).
LOAD_N = 0.05


def swing_mask(hip_target: np.ndarray, t: np.ndarray) -> np.ndarray:
    """(T, legs) True where each hip's commanded angle is rising (forward swing)."""
    rate = np.gradient(hip_target, t, axis=0)
    return rate > 1e-3


def leg_loads(traj, mask: np.ndarray) -> dict:
    """Per leg over the samples in ``mask``: the fraction of forward swing
    with the foot loaded, the mean load then [N], and the mean load in
    stance (the rest of the cycle) [N]."""
    t = traj.t[mask]
    out = {}
    if t.size < 3 or traj.hip_target is None:
        return {leg: {"swing_contact_fraction": None, "swing_load_N": None, "stance_load_N": None}
                for leg in traj.legs}
    swing = swing_mask(traj.hip_target[mask], t)
    grf = traj.grf[mask]
    for i, leg in enumerate(traj.legs):
        sw, load = swing[:, i], grf[:, i]
        dragging = sw & (load > LOAD_N)
        out[leg] = {
            "swing_contact_fraction": float(dragging.sum() / sw.sum()) if sw.any() else None,
            "swing_load_N": float(load[dragging].mean()) if dragging.any() else 0.0,
            "stance_load_N": float(load[~sw].mean()) if (~sw).any() else None}
    return out
