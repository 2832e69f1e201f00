"""A tune's files: trials.csv (one row per candidate, appended as each
finishes, read back by --resume), and at the end best.json, design.json
(what `run --gains` takes), holdout.csv (the paper's design against the
tuned one on the held-out plants), summary.txt, pareto.png (training
reaching time against chattering) and envelopes.png (the held-out ||s||
envelopes side by side).
"""
from __future__ import annotations

import csv
import io
import json
import math
import os
from pathlib import Path

import numpy as np

from ..campaign.results import ENVELOPE_STEP, Table, agg_pyplot
from ..campaign.spec import Spec
from ..cosim import CoSimulationError
from ..design.certificate import case_from_values, certify
from ..study.gains import GAINS, SCENARIO_NOMINALS
from .objective import CONVERGED_FRACTION, statistic_names
from .optimiser import Trial, key

__all__ = ["TRIALS", "HOLDOUT", "DESIGNS", "FILES", "REPORTED", "trial_columns", "read_trials",
           "trial_appender", "pareto_front", "binding", "write_report"]

TRIALS = "trials.csv"
HOLDOUT = "holdout"
"""The folder (in the results folder) of the held-out campaigns, one per design."""
DESIGNS = ("paper", "tuned")
"""The designs the held-out campaign judges: the paper's, the tuned one."""
FILES = ("best.json", "design.json", "holdout.csv", "summary.txt", "pareto.png", "envelopes.png")
"""The files a tune writes at the end (beside trials.csv)."""
REPORTED = (CONVERGED_FRACTION, "reaching_time.p50", "reaching_time.p95", "reaching_time.max",
            "floor_s.p95", "chattering.p95", "max_nu.max", "steady_s.p95", "tracking_error.p95")
"""The statistics holdout.csv and summary.txt show (and every constrained one)."""
PARETO = ("chattering.p95", "reaching_time.p95")
"""The two statistics of the Pareto front (both made small)."""


def trial_columns(names: list[str]) -> list[str]:
    """The header of trials.csv.

    Parameters
    ----------
    names : the design variables
    """
    return ["trial", "campaign_seed", "runs", *names, *statistic_names(), "feasible", "objective"]


def read_trials(path: Path, names: list[str], training: Spec) -> dict:
    """The candidates of trials.csv (none if it is missing) as the search's
    cache, key(values) -> Trial, in the file's order; a torn last line is
    left out (and cut from the file).

    Parameters
    ----------
    path : trials.csv
    names : the design variables
    training : the training campaign (its seed and runs must be the file's)

    Raises
    ------
    CoSimulationError
        (one line) for a file of another tune (columns, seed or runs)
    """
    if not path.exists():
        return {}
    data = path.read_bytes()
    data = data[:data.rfind(b"\n") + 1]
    path.write_bytes(data)
    lines = list(csv.reader(io.StringIO(data.decode("utf-8", "replace"))))
    if not lines:
        return {}
    if lines[0] != trial_columns(names):
        raise CoSimulationError(f"{path}: its columns are not this tune's (another spec?); use "
                                f"another --out")
    cache = {}
    for number, cells in enumerate(lines[1:], 2):
        row = dict(zip(lines[0], cells))
        if len(cells) != len(lines[0]) or int(row["campaign_seed"]) != training.seed \
                or int(row["runs"]) != training.runs:
            raise CoSimulationError(f"{path}, line {number}: not a candidate of this tune's "
                                    f"training campaign (seed {training.seed}, {training.runs} "
                                    f"runs: another seed or --runs?); use another --out")
        values = {name: _number(row[name]) for name in names}
        cache[key(values)] = Trial(values=values,
                                   stats={s: float(row[s]) for s in statistic_names()},
                                   feasible=row["feasible"] == "True",
                                   objective=float(row["objective"]))
    return cache


def _number(text: str):
    """The number of a trials.csv cell: an int if it is written as one, else a float."""
    try:
        return int(text)
    except ValueError:
        return float(text)


def trial_appender(path: Path, names: list[str], training: Spec):
    """A function append(trial) that adds a Trial's row to trials.csv (the
    header first if the file is new), flushed to the disk at once.

    Parameters
    ----------
    path : trials.csv
    names : the design variables
    training : the training campaign (its seed and runs go into each row)
    """
    header = trial_columns(names)
    count = max(len(path.read_text().splitlines()) - 1, 0) if path.exists() else 0

    def append(trial: Trial) -> None:
        """Add `trial`'s row.

        Parameters
        ----------
        trial : the Trial
        """
        nonlocal count
        cells = [count, training.seed, training.runs,
                 *[_cell(trial["values"][n]) for n in names],
                 *[_cell(trial["stats"][s]) for s in statistic_names()],
                 trial["feasible"], _cell(trial["objective"])]
        text = io.StringIO()
        writer = csv.writer(text, lineterminator="\n")
        if not path.exists() or path.stat().st_size == 0:
            writer.writerow(header)
        writer.writerow(cells)
        with open(path, "a", encoding="utf-8") as f:
            f.write(text.getvalue())
            f.flush()
            os.fsync(f.fileno())
        count += 1
    return append


def _cell(value) -> str:
    """A number as trials.csv writes it: repr, which reads back exactly."""
    return repr(value) if isinstance(value, float) else str(value)


def pareto_front(trials: list[Trial], x: str = PARETO[0], y: str = PARETO[1]) -> list[Trial]:
    """The trials no other beats in both statistics `x` and `y` (both made
    small; trials with a non-finite one left out), sorted by `x`.

    Parameters
    ----------
    trials : the trials
    x, y : the two statistics
    """
    finite = [t for t in trials if math.isfinite(t["stats"][x]) and math.isfinite(t["stats"][y])]
    front = [t for t in finite
             if not any(o["stats"][x] <= t["stats"][x] and o["stats"][y] <= t["stats"][y]
                        and (o["stats"][x] < t["stats"][x] or o["stats"][y] < t["stats"][y])
                        for o in finite)]
    return sorted(front, key=lambda t: (t["stats"][x], t["stats"][y]))


def binding(stats: dict, constraints: dict) -> tuple[str, float] | None:
    """The constraint closest to breaking (or most broken) at `stats`:
    (description, relative slack; negative if broken), None without constraints.

    Parameters
    ----------
    stats : statistic -> value
    constraints : statistic -> {"max": bound, "min": bound}
    """
    found = []
    for name, bounds in constraints.items():
        for side, bound in bounds.items():
            value = stats[name]
            slack = (bound - value) if side == "max" else (value - bound)
            relative = slack / max(abs(bound), 1e-12) if math.isfinite(value) else -math.inf
            found.append((f"{name} {'<=' if side == 'max' else '>='} {bound:g} "
                          f"(held-out {value:.4g})", relative))
    return min(found, key=lambda f: f[1], default=None)


def write_report(out: Path, spec, training: Spec, trials: list[Trial], chosen: Trial,
                 holdout: dict, holdout_spec: Spec) -> None:
    """Write FILES into `out`.

    Parameters
    ----------
    out : the results folder
    spec : the TuneSpec
    training : the training campaign (its runs, --runs included)
    trials : every candidate, in the search's order
    chosen : the best one
    holdout : design (DESIGNS) -> its held-out statistics
    holdout_spec : the held-out campaign
    """
    out = Path(out)
    values = chosen["values"]
    fixed = {n: v for n, v in spec.campaign.start_values.items() if n.startswith("controller.")}
    ctrl = case_from_values({**fixed, **values}).ctrl
    design = {"model": "robot", "nominal": SCENARIO_NOMINALS.get(spec.campaign.scenario),
              "algorithm1": {"feasible": True,
                             "message": f"tuned by mgsta-cosim tune {spec.source} (trial "
                                        f"{trials.index(chosen)} of {len(trials)})",
                             "k1": float(values.get(GAINS["k1"], ctrl.k1)),
                             "k2": float(values.get(GAINS["k2"], ctrl.k2))},
              "values": {n: v for n, v in {**fixed, **values}.items() if n not in GAINS.values()}}
    (out / "design.json").write_text(json.dumps(design, indent=2) + "\n")
    certificates = {name: certify(case_from_values({**fixed, **v}))
                    for name, v in zip(DESIGNS, ({}, values))}
    (out / "best.json").write_text(json.dumps({
        "trial": trials.index(chosen), "candidates": len(trials), "values": values,
        "objective": spec.objective, "training": chosen["stats"],
        "training_feasible": chosen["feasible"], "holdout": holdout[DESIGNS[1]],
        "holdout_paper": holdout[DESIGNS[0]],
        "certificate": {"margin": certificates[DESIGNS[1]].margin,
                        "certified": certificates[DESIGNS[1]].certified}},
        indent=2, default=float) + "\n")
    shown = list(dict.fromkeys([*REPORTED, spec.objective, *spec.constraints]))
    with open(out / "holdout.csv", "w", newline="") as f:
        writer = csv.writer(f, lineterminator="\n")
        writer.writerow(["design", "seed", "runs", *shown, "feasible"])
        for name in DESIGNS:
            stats = holdout[name]
            ok = all(_holds(stats[s], b) for s, b in spec.constraints.items())
            writer.writerow([name, holdout_spec.seed, holdout_spec.runs,
                             *[_cell(stats[s]) for s in shown], ok])
    (out / "summary.txt").write_text(_summary(spec, training, trials, chosen, holdout,
                                              holdout_spec, shown, certificates))
    _pareto_figure(out / "pareto.png", trials, chosen)
    _envelopes_figure(out / "envelopes.png", out / HOLDOUT, holdout_spec)


def _holds(value: float, bounds: dict) -> bool:
    """Whether `value` is within `bounds` ({"max": .., "min": ..}).

    Parameters
    ----------
    value : the statistic
    bounds : its bounds
    """
    return ("max" not in bounds or value <= bounds["max"]) and \
        ("min" not in bounds or value >= bounds["min"])


def _summary(spec, training, trials, chosen, holdout, holdout_spec, shown, certificates) -> str:
    """summary.txt: the best design, the held-out table, what binds, the certificates.

    Parameters
    ----------
    spec : the TuneSpec
    training : the training campaign
    trials : every candidate
    chosen : the best
    holdout : design -> held-out statistics
    holdout_spec : the held-out campaign
    shown : the statistics in the table
    certificates : design -> its Theorem-1 Certificate
    """
    feasible = sum(t["feasible"] for t in trials)
    lines = [f"tune {spec.source}: {len(trials)} candidate campaigns of {training.runs} runs "
             f"(training seed {training.seed}), {feasible} feasible on the training plants",
             f"objective: minimise {spec.objective}; constraints: " + (", ".join(
                 f"{n} {'<=' if s == 'max' else '>='} {b:g}" for n, bs in spec.constraints.items()
                 for s, b in bs.items()) or "none"),
             f"best: trial {trials.index(chosen)} "
             f"({'feasible' if chosen['feasible'] else 'INFEASIBLE'} on the training plants)"]
    lines += [f"  {n} = {v:.6g}" if isinstance(v, float) else f"  {n} = {v}"
              for n, v in chosen["values"].items()]
    lines += ["", f"held-out campaign (seed {holdout_spec.seed}, {holdout_spec.runs} runs, never "
                  f"seen by the search):", f"  {'statistic':<22}{DESIGNS[0]:>14}{DESIGNS[1]:>14}"]
    lines += [f"  {s:<22}{holdout[DESIGNS[0]][s]:>14.4g}{holdout[DESIGNS[1]][s]:>14.4g}"
              for s in shown]
    for name in DESIGNS:
        bind = binding(holdout[name], spec.constraints)
        if bind:
            state = "broken" if bind[1] < 0 else "binds"
            lines.append(f"  {name}: {state}: {bind[0]}")
    lines += ["", "Theorem 1 (the continuous-time law on the nominal plant, Table I; not the "
                  "discretization):"]
    lines += [f"  {name}: margin {c.margin:.4g}, "
              f"{'certified' if c.certified else 'not certified'}"
              + (f" ({c.assumption})" if c.assumption else "")
              for name, c in certificates.items()]
    return "\n".join(lines) + "\n"


def _pareto_figure(path: Path, trials: list[Trial], chosen: Trial) -> None:
    """pareto.png: every candidate's training p95 reaching time against its
    p95 chattering, feasible ones filled, the Pareto front joined, the best
    starred.

    Parameters
    ----------
    path : the figure's file
    trials : the candidates
    chosen : the best
    """
    plt = agg_pyplot()
    x, y = PARETO
    fig, ax = plt.subplots(figsize=(7, 4.5))
    for ok, style in ((True, dict(c="tab:blue", marker="o", label="feasible")),
                      (False, dict(c="0.6", marker="x", label="infeasible"))):
        points = [t for t in trials if t["feasible"] == ok
                  and math.isfinite(t["stats"][x]) and math.isfinite(t["stats"][y])]
        ax.scatter([t["stats"][x] for t in points], [t["stats"][y] for t in points], s=18,
                   **style)
    front = pareto_front(trials)
    ax.plot([t["stats"][x] for t in front], [t["stats"][y] for t in front], "k-", lw=0.8,
            label=f"Pareto front ({len(front)})")
    if math.isfinite(chosen["stats"][x]) and math.isfinite(chosen["stats"][y]):
        ax.scatter([chosen["stats"][x]], [chosen["stats"][y]], marker="*", s=160, c="tab:red",
                   label="best (objective)", zorder=3)
    if front:
        ax.set_xscale("log")
    else:
        ax.text(0.5, 0.5, "no candidate with a finite reaching time and chattering",
                ha="center", transform=ax.transAxes)
    ax.set(xlabel="chattering p95 (V/s), training", ylabel="reaching time p95 (s), training",
           title=f"{len(trials)} candidates: reaching time against chattering")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def _envelopes_figure(path: Path, folder: Path, holdout_spec: Spec) -> None:
    """envelopes.png: the held-out ||s||(t) envelopes (median, 5-95 %) of
    the paper's design and the tuned one side by side, on the same axes.

    Parameters
    ----------
    path : the figure's file
    folder : the held-out campaigns' folder (one per design, with envelope.csv)
    holdout_spec : the held-out campaign
    """
    plt = agg_pyplot()
    fig, axes = plt.subplots(1, len(DESIGNS), figsize=(12, 4.5), sharey=True)
    for ax, name in zip(axes, DESIGNS):
        table = Table(folder / name, list(holdout_spec.sampled))
        rows, envelope = table.rows(holdout_spec.runs)
        runs = [s for i, s in envelope.items() if i >= 0 and len(s)]
        if runs:
            n = min(map(len, runs))
            stack = np.array([s[:n] for s in runs])
            t = np.arange(n) * ENVELOPE_STEP
            with np.errstate(all="ignore"):
                low, mid, high = np.nanpercentile(stack, (5, 50, 95), axis=0)
            ax.fill_between(t, low, high, alpha=0.3, label=f"5-95 % of {len(runs)} runs")
            ax.plot(t, mid, label="median")
            ax.legend(fontsize=8)
        converged = sum(r["status"] == "converged" for r in rows.values())
        ax.set(yscale="log", xlabel="time (s)", title=f"{name} design: {converged}/{len(rows)} "
                                                      f"converged (held-out)")
        ax.grid(alpha=0.3)
    axes[0].set_ylabel("‖s‖")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)

