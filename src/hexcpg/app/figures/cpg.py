"""The seed's circuit figures, reproduced from real integrations."""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from ...circuit.network import CircuitSolution
from ...circuit.neurons import chain_plan, phase_shift_constants
from ...core.files import save_figure
from ...core.layout import LEGS
from .style import LEG_COLOURS
from ...sim.presets import reference_circuit
from ...solver import rkf45
from ...core.lazy import lazy_import

plt = lazy_import("matplotlib.pyplot")


def oscillator_figure(mu: float, omega: float, alphas=(5.0, 1.0), duration: float = 6.0):
    """Phase plane and y0(t) of the Hopf pair for two values of alpha."""
    fig, axes = plt.subplots(2, len(alphas), figsize=(5 * len(alphas), 8))
    r = math.sqrt(mu)
    for col, alpha in enumerate(alphas):
        def f(t, y, a=alpha):
            rad = a * (mu - y[0] ** 2 - y[1] ** 2)
            return [rad * y[0] - omega * y[1], omega * y[0] + rad * y[1]]
        t = np.linspace(0, duration, 1500)
        sol = rkf45(f, (0, duration), [0.1 * r, 0.0], t_eval=t, rtol=1e-8, atol=1e-10)
        ax = axes[0, col]
        ax.plot(sol.y[0], sol.y[1], lw=1)
        th = np.linspace(0, 2 * np.pi, 200)
        ax.plot(r * np.cos(th), r * np.sin(th), "k--", lw=0.8, label=f"limit cycle r = sqrt(mu) = {r:g}")
        ax.plot(sol.y[0][0], sol.y[1][0], "o", color="tab:blue", ms=4, label="start")
        ax.set(xlabel="y0 [state units]", ylabel="y1 [state units]", title=f"Phase plane, alpha = {alpha:g} 1/s",
               aspect="equal")
        ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.15), ncol=2, fontsize=8, frameon=False)
        ax = axes[1, col]
        ax.plot(sol.t, sol.y[0], lw=1, label="y0")
        ax.axhline(r, color="k", ls="--", lw=0.8, label="+/- sqrt(mu)")
        ax.axhline(-r, color="k", ls="--", lw=0.8)
        ax.set(xlabel="time [s]", ylabel="y0 [state units]", title=f"y0(t), alpha = {alpha:g} 1/s")
        ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.18), ncol=2, fontsize=8, frameon=False)
    fig.suptitle(f"Hopf oscillator (mu = {mu:g} state units^2, omega = {omega:.3g} rad/s): two rates of approach")
    fig.tight_layout()
    return fig


def single_neuron_figure(omega: float, mu: float, phase: float = 60.0, periods: float = 3.0):
    """One phase-shift neuron's input and output for a requested lag."""
    tau, k = phase_shift_constants(phase, omega)
    r = math.sqrt(mu)

    def f(t, y):
        rad = 5.0 * (mu - y[0] ** 2 - y[1] ** 2)
        return [rad * y[0] - omega * y[1], omega * y[0] + rad * y[1], (-y[2] + k * y[0]) / tau]

    settle, period = 10 * tau + 4.0, 2 * math.pi / omega
    t = np.linspace(settle, settle + periods * period, 600)
    sol = rkf45(f, (0, t[-1]), [r, 0.0, 0.0], t_eval=t, rtol=1e-9, atol=1e-11)
    fig, ax = plt.subplots(figsize=(10, 4))
    ts = sol.t - settle
    ax.plot(ts, sol.y[0], color="tab:red", label="input I = y0")
    ax.plot(ts, sol.y[2], color="tab:green", label=f"output y (requested lag {phase:g} deg)")
    ax.axvline(0.0, color="tab:red", ls=":", lw=0.8)
    ax.axvline(math.radians(phase) / omega, color="tab:green", ls=":", lw=0.8,
               label=f"lag = {phase:g}/360 of a period = {math.radians(phase) / omega * 1e3:.0f} ms")
    return _neuron_axes(fig, ax, "time [s] (after settling)",
                        f"One phase-shift neuron: tau = {tau * 1e3:.1f} ms, k = {k:.3f}")


def _neuron_axes(fig, ax, xlabel: str, title: str):
    """Labels, legend (beside the axes, never over a curve) and layout shared
    by the neuron-state figures."""
    ax.set(xlabel=xlabel, ylabel="neuron state [state units]", title=title)
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0, fontsize=8, frameon=False)
    fig.tight_layout()
    return fig


def chain_figure(sol: CircuitSolution, periods: float = 3.0):
    """The LF -> LM chain: y0 and the three neurons y2, y3, y4."""
    names = sol.circuit.state_names
    t_end = sol.t[-1]
    period = 2 * math.pi / sol.circuit.omega
    m = sol.t >= t_end - periods * period
    fig, ax = plt.subplots(figsize=(9.5, 4))
    for nm, style in (("y0", "-"), ("y2", "--"), ("y3", "-."), ("y4", "-")):
        if nm in names:
            ax.plot(sol.t[m], sol.y[names.index(nm), m], style,
                    label={"y0": "y0 (oscillator, LF)", "y4": "y4 (chain output, LM)"}.get(nm, f"{nm} (in the chain)"))
    phi = sol.circuit.options.get("phase", sol.circuit.spec.phase) or 180.0
    weight, per = chain_plan(phi)
    split = f"inverting input (180) + 3 x {per:g} deg" if weight < 0 else f"3 x {per:g} deg"
    return _neuron_axes(fig, ax, "time [s]", f"A chain of 3 phase-shift neurons (LF -> LM, {phi:g} deg = {split})")


def leg_outputs_figure(sol: CircuitSolution, periods: float = 4.0):
    """Per leg: its chain output (drives the foot) and its leg neuron (the hip)."""
    period = 2 * math.pi / sol.circuit.omega
    m = sol.t >= sol.t[-1] - periods * period
    thr = sol.circuit.options.get("thresh")
    fig, axes = plt.subplots(len(LEGS), 1, figsize=(9, 9.5), sharex=True)
    for i, (leg, ax) in enumerate(zip(LEGS, axes)):
        ax.plot(sol.t[m], sol.outputs[i, m], color=LEG_COLOURS[leg], label="chain output (drives the foot)")
        ax.plot(sol.t[m], sol.legs[i, m], color="k", lw=1, ls="--", label="leg neuron (drives the hip)")
        if thr is not None:
            ax.axhline(thr, color="grey", ls=":", lw=0.8, label=f"threshold {thr:g}")
        ax.set_ylabel(f"{leg}\n[state units]")
    phase = f", phase {sol.circuit.spec.phase:g} deg" if sol.circuit.spec.phase is not None else ""
    axes[0].set_title(f"{sol.circuit.name} circuit{phase}: chain outputs (feet) and leg neurons (hips)", pad=24)
    handles, labels = axes[0].get_legend_handles_labels()  # one key for every panel, above them
    axes[0].legend(handles, labels, loc="lower center", bbox_to_anchor=(0.5, 1.0), ncol=3, fontsize=8,
                   frameon=False)
    axes[-1].set_xlabel("time [s]")
    fig.tight_layout()
    return fig


def neuron_figure_lag(phase: float | None) -> float:
    """The lag [deg] of one neuron in the chains of a circuit with this
    phase (what phase_shift_neuron.png shows); 60 when it has no phase."""
    return chain_plan(phase)[1] if phase is not None else 60.0


#: The figures `hexcpg cpg` writes (and removes when a later run does not write them).
CPG_FIGURES = ("oscillator.png", "phase_shift_neuron.png", "chain.png", "leg_outputs.png")


def write_cpg_figures(sol: CircuitSolution, out_dir: Path) -> list[Path]:
    out_dir = Path(out_dir)
    o = sol.circuit.spec.oscillator
    chain_source = sol if sol.circuit.name == "reference" else reference_circuit(
        omega=o.omega, mu=o.mu, alpha=o.alpha, phase=sol.circuit.spec.phase or 180.0).integrate(
        float(sol.t[-1] - sol.t[0]))
    figs = {
        "oscillator.png": oscillator_figure(o.mu, o.omega, alphas=(max(o.alpha, 1e-3), o.alpha / 5)),
        "phase_shift_neuron.png": single_neuron_figure(o.omega, o.mu, neuron_figure_lag(sol.circuit.spec.phase)),
        "chain.png": chain_figure(chain_source),
        "leg_outputs.png": leg_outputs_figure(sol),
    }
    paths = []
    for name, fig in figs.items():
        p = out_dir / name
        save_figure(fig, p)
        plt.close(fig)
        paths.append(p)
    return paths
