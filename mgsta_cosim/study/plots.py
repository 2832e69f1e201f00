"""The paper's three figures (sliding variables, configuration variables
against the reference, armature voltages) as PNG files."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from .closed_loop import vectors

__all__ = ["figures", "figure_names", "FIGURES"]

FIGURES = ("sliding", "configuration", "voltages")
"""The figures, in the order `figures` writes them."""


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def figure_names(scenario: str) -> list[str]:
    """The file names of the figures `figures` writes for `scenario`."""
    return [f"{scenario}_{kind}.png" for kind in FIGURES]


def figures(data: np.ndarray, out: Path, scenario: str, title: str | None = None) -> list[Path]:
    """Write the figures of run table `data` into folder `out`:
    <scenario>_sliding.png, _configuration.png, _voltages.png (`scenario`:
    the base name), each titled with `title` (default: `scenario`). Returns
    their paths."""
    plt = _pyplot()
    title = title or scenario
    out = Path(out)
    t = data["time"]
    names = figure_names(scenario)
    paths = []

    fig, ax = plt.subplots(figsize=(8, 4.5))
    for i, label in enumerate(("$s_1$", "$s_2$", "$s_3$")):
        ax.plot(t, vectors(data, "controller.s", 3)[:, i], label=label)
    ax.set(xlabel="time (s)", ylabel="s", title=f"Sliding variables ({title})")
    ax.legend()
    ax.grid(alpha=0.3)
    inset = ax.inset_axes([0.45, 0.3, 0.5, 0.4])
    inset.semilogy(t, np.linalg.norm(vectors(data, "controller.s", 3), axis=1), "k", lw=0.8)
    inset.set_title("$\\|s\\|$", fontsize=8)
    inset.tick_params(labelsize=7)
    paths.append(_save(fig, out / names[0]))

    fig, axes = plt.subplots(3, 1, figsize=(8, 7), sharex=True)
    q, qd = vectors(data, "robot.q", 3), vectors(data, "reference.qd", 3)
    for i, (ax, name, unit) in enumerate(zip(axes, ("x", "y", "\\theta"), ("m", "m", "rad"))):
        ax.plot(t, q[:, i], label=f"${name}$")
        ax.plot(t, qd[:, i], "--", label=f"${name}_d$")
        ax.set_ylabel(f"${name}$ ({unit})")
        ax.legend(loc="lower right")
        ax.grid(alpha=0.3)
    axes[0].set_title(f"Configuration variables ({title})")
    axes[-1].set_xlabel("time (s)")
    paths.append(_save(fig, out / names[1]))

    fig, ax = plt.subplots(figsize=(8, 4.5))
    nu = vectors(data, "controller.nu", 4)
    for j in range(4):
        ax.plot(t, nu[:, j], label=f"$\\nu_{j + 1}$")
    ax.set(xlabel="time (s)", ylabel="voltage (V)", title=f"Armature voltages ({title})")
    ax.legend()
    ax.grid(alpha=0.3)
    paths.append(_save(fig, out / names[2]))
    return paths


def _save(fig, path: Path) -> Path:
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    _pyplot().close(fig)
    return path
