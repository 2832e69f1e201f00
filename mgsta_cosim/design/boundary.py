"""The academic example's stability boundary in gbar: Theorem 1's against
simulation (issue #21 item 5).

* `theorem_bracket`: the bracket [lo, hi] of the largest gbar with
  (eq:FeasibCond), by bisection on the sampled constants (closed form
  sqrt(5) - 2, docs/design.md section 5).
* `simulated_bracket`: for fixed gains k1, k2, the bracket of the largest gbar
  at which the closed loop x' = (I + g K)(u + h(t)) + Delta_1(t) phi1(x) of
  `academic_sim` still converges under every switching signal of a family
  (`SWITCHINGS`) from every initial state, by bisection with one verdict
  (`run`) per gbar.

The family: the greedy state feedback g = gbar sign(x^T K (u + h)), which at
every step takes the extreme of |g| <= gbar that maximises d||x||^2/dt (the
only g-dependent term of x^T x' is g x^T K (u + h), linear in g); the
periodic g = gbar sign(sin w t) for w = 1, 5, 25 rad/s; and the constants
g = +gbar, -gbar. The verdict "converged" means: no run left ||x|| <=
`blowup` and every run had ||x|| <= `threshold` over the whole hold window
[T - hold, T] (the floor of the Euler loop is ~1e-6 at h = 2e-4).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np

from ..equations.mgsta import phi1, phi2
from .academic_sim import initial_ring
from .algorithm import feasibility_margin
from .bounds import FEASIBILITY_TERMS, Progress, Sampling, estimate_constants, pair_count, part_of
from .examples import AcademicPlant, academic_model

__all__ = ["RUN", "SWITCHINGS", "Bracket", "Switching", "Verdict", "bisect_bracket", "converged",
           "plot_boundary", "run", "simulated_bracket", "sweep", "theorem_bracket"]


@dataclass(frozen=True)
class Switching:
    """A switching signal of the coupling, g(t) = gbar * sign(...).

    Parameters
    ----------
    name : its label
    omega : rate w, rad/s, of the open-loop g = gbar sign(sin(w t + phase))
    phase : phase of the open-loop signal, rad (pi/2 with w = 0: g = +gbar)
    greedy : if True, the state feedback g = gbar sign(x^T K (u + h)) instead
    """

    name: str
    omega: float = 0.0
    phase: float = 0.0
    greedy: bool = False


SWITCHINGS = (Switching("greedy", greedy=True), Switching("sign(sin t)", 1.0),
              Switching("sign(sin 5t)", 5.0), Switching("sign(sin 25t)", 25.0),
              Switching("+gbar", 0.0, math.pi / 2), Switching("-gbar", 0.0, -math.pi / 2))
"""The family of switching signals every verdict covers (module docstring)."""


@dataclass(frozen=True)
class Verdict:
    """Result of `run`.

    Parameters
    ----------
    gbar : the coupling bound of the run
    converged : every (switching, initial state) run converged
    diverged : some run left ||x|| <= blowup (or became non-finite)
    tail_sup : max ||x|| over the hold window, all runs (up to the stop if
        the run stopped early)
    worst : the switching name of the run with the largest ||x|| at the end
    t_stop : time the integration stopped, s (T unless it stopped early)
    """

    gbar: float
    converged: bool
    diverged: bool
    tail_sup: float
    worst: str
    t_stop: float


@dataclass(frozen=True)
class Bracket:
    """Result of `bisect_bracket`: ok(lo) is True, ok(hi) is False.

    Parameters
    ----------
    lo : largest value found with ok True
    hi : smallest value found with ok False (nan if ok held at the upper end)
    evaluations : the (value, ok) pairs in the order evaluated
    """

    lo: float
    hi: float
    evaluations: list = field(default_factory=list)

    def as_dict(self) -> dict:
        """The bracket as a JSON-ready dict (lo, hi, width, evaluations)."""
        return {"lo": self.lo, "hi": self.hi, "width": self.hi - self.lo,
                "evaluations": len(self.evaluations)}


def bisect_bracket(ok, lo: float, hi: float, tol: float) -> Bracket:
    """Bracket [lo, hi] of the largest u with ok(u), hi - lo <= tol, by
    bisection (assumes ok is True below a threshold and False above it).

    Parameters
    ----------
    ok : u -> bool
    lo, hi : the search interval; ok(lo) must be True
    tol : the bracket's width at most

    Returns
    -------
    a Bracket; hi is nan if ok(hi) is True (then lo is the upper end)

    Raises
    ------
    ValueError
        if ok(lo) is False
    """
    ev = []

    def check(u):
        r = bool(ok(u))
        ev.append((u, r))
        return r

    if not check(lo):
        raise ValueError(f"the condition already fails at the lower end {lo:g}")
    if check(hi):
        return Bracket(hi, math.nan, ev)
    while hi - lo > tol:
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if check(mid) else (lo, mid)
    return Bracket(lo, hi, ev)


def _steps(lo: float, hi: float, tol: float) -> int:
    """The evaluations `bisect_bracket` needs at most.

    Parameters
    ----------
    lo, hi : the search interval
    tol : the bracket's width at most
    """
    return 2 + max(0, math.ceil(math.log2((hi - lo) / tol)))


def theorem_bracket(s: Sampling = Sampling(), lo: float = 0.0, hi: float = 0.99,
                    tol: float = 1e-4, progress: Progress | None = None) -> Bracket:
    """Bracket of the largest gbar with (eq:FeasibCond) for the academic model
    (n_t = 1: the constants do not depend on t), as `algorithm.bisect_feasible`
    but with both ends.

    Parameters
    ----------
    s : the Sampling of the constants
    lo, hi : the search interval, default 0..0.99
    tol : the bracket's width at most, default 1e-4
    progress : a bounds.Progress callback (stage "bisecting (eq:FeasibCond)")
        or None

    Returns
    -------
    the Bracket
    """
    def model(u):
        return academic_model(AcademicPlant(gbar=u), n_t=1)

    per = pair_count(model(lo), s) if progress is not None else 0
    total = _steps(lo, hi, tol) * per
    done = []

    def ok(u):
        part = part_of(progress, "bisecting (eq:FeasibCond)", len(done) * per, total)
        done.append(u)
        return feasibility_margin(estimate_constants(model(u), s, FEASIBILITY_TERMS, part)) > 0

    return bisect_bracket(ok, lo, hi, tol)


def converged(xnorm: np.ndarray, t: np.ndarray, hold: float, threshold: float) -> bool:
    """The verdict on sampled norms: every ||x|| <= threshold over [t_end - hold, t_end].

    Parameters
    ----------
    xnorm : ||x|| per time (rows) and run (columns), (steps+1, runs) or (steps+1,)
    t : the times, (steps+1,)
    hold : the length of the hold window, s
    threshold : the bound ||x|| has to stay under

    Returns
    -------
    bool (False if any norm in the window is not finite)
    """
    tail = np.asarray(xnorm)[np.asarray(t) >= t[-1] - hold]
    return bool(np.all(np.isfinite(tail)) and np.all(tail <= threshold))


RUN = {"T": 6.0, "h": 2e-4, "hold": 1.0, "threshold": 1e-3, "blowup": 1e3}
"""`run`'s defaults: simulated time and Euler step, s; hold window, s; the
verdict's threshold on ||x||; the ||x|| of divergence."""


def run(plant: AcademicPlant, k1: float, k2: float, x0: np.ndarray | None = None,
        switchings=SWITCHINGS, T: float = RUN["T"], h: float = RUN["h"], hold: float = RUN["hold"],
        threshold: float = RUN["threshold"], blowup: float = RUN["blowup"],
        stop_early: bool = True) -> Verdict:
    """Euler integration of the academic loop (as `academic_sim.simulate`,
    v(0) = 0) for every (switching, initial state) pair at once, and its verdict.

    Parameters
    ----------
    plant : the AcademicPlant (its gbar is the bound of every switching)
    k1, k2 : MGSTA gains
    x0 : the initial states, (m, 2); default `initial_ring()` (8 states, ||x0|| = 2)
    switchings : the Switching signals, default SWITCHINGS
    T : simulated time, s, default 6
    h : Euler step, s, default 2e-4
    hold : the hold window [T - hold, T] of the verdict, s, default 1
    threshold : ||x|| bound over the hold window, default 1e-3
    blowup : ||x|| above which a run has diverged (stops), default 1e3
    stop_early : stop once the verdict is known (a run above the threshold
        inside the window); default True

    Returns
    -------
    the Verdict
    """
    x0 = initial_ring() if x0 is None else np.asarray(x0, float)
    sw = list(switchings)
    m = len(x0)
    x = np.tile(x0, (len(sw), 1))
    v = np.zeros_like(x)
    greedy = np.repeat([s.greedy for s in sw], m)
    omega = np.repeat([s.omega for s in sw], m)
    phase = np.repeat([s.phase for s in sw], m)
    names = np.repeat([s.name for s in sw], m)
    a, be, p, gbar = plant.alpha, plant.beta, plant.p, plant.gbar
    steps = int(round(T / h))
    j_hold = int(math.ceil((T - hold) / h - 1e-9))
    sup = 0.0
    diverged = False
    j = 0
    norm = np.linalg.norm(x, axis=-1)
    for j in range(steps):
        t = j * h
        f1 = phi1(x, a, be, p)
        w = -k1 * f1 + plant.b * v + plant.h(t)
        sg = np.where(x[:, 0] * w[:, 1] + x[:, 1] * w[:, 0] >= 0.0, 1.0, -1.0)
        g = gbar * np.where(greedy, sg, np.sign(np.sin(omega * t + phase)))
        c, s = math.cos(t), math.sin(t)
        d1 = plant.d1 * np.stack([c * f1[:, 0] - s * f1[:, 1], s * f1[:, 0] + c * f1[:, 1]], -1)
        dx = w + g[:, None] * w[:, ::-1] + d1
        v = v - h * k2 * phi2(x, a, be, p)
        x = x + h * dx
        norm = np.linalg.norm(x, axis=-1)
        if j + 1 >= j_hold:
            sup = max(sup, float(norm.max()))
            if stop_early and sup > threshold:
                break
        if not np.all(np.isfinite(norm)) or norm.max() > blowup:
            diverged = True
            sup = math.inf
            break
    t_stop = (j + 1) * h
    bad = np.where(np.isfinite(norm), norm, np.inf)
    return Verdict(gbar=gbar, converged=not diverged and t_stop >= T - 0.5 * h and sup <= threshold,
                   diverged=diverged, tail_sup=sup, worst=str(names[int(np.argmax(bad))]),
                   t_stop=t_stop)


def simulated_bracket(k1: float, k2: float, lo: float = 0.2, hi: float = 0.999,
                      tol: float = 1e-3, plant: AcademicPlant = AcademicPlant(),
                      progress: Progress | None = None, **kw) -> tuple[Bracket, list]:
    """Bracket of the largest gbar at which `run` converges with fixed gains,
    by bisection (the plant's other parameters as in `plant`).

    Parameters
    ----------
    k1, k2 : MGSTA gains
    lo, hi : the search interval; lo must converge (default 0.2..0.999:
        at gbar = 1 the input matrix I + g K is singular)
    tol : the bracket's width at most, default 1e-3
    plant : the AcademicPlant whose gbar is replaced, default AcademicPlant()
    progress : a bounds.Progress callback (stage "simulating the boundary",
        done and total in (switching, initial state) pairs) or None
    **kw : passed to `run` (x0, switchings, T, h, hold, threshold, blowup)

    Returns
    -------
    (the Bracket, the Verdicts in the order evaluated)
    """
    per = len(kw.get("switchings", SWITCHINGS)) * len(kw.get("x0", initial_ring()))
    total = _steps(lo, hi, tol) * per
    verdicts = []

    def ok(u):
        if progress is not None:
            progress("simulating the boundary", len(verdicts) * per, total)
        verdicts.append(run(replace(plant, gbar=u), k1, k2, **kw))
        return verdicts[-1].converged

    b = bisect_bracket(ok, lo, hi, tol)
    if progress is not None:
        progress("simulating the boundary", total, total)
    return b, verdicts


def sweep(k1: float, k2: float, gbars, plant: AcademicPlant = AcademicPlant(),
          progress: Progress | None = None, **kw) -> list:
    """`run` without stopping early at every gbar of `gbars` (for the figure).

    Parameters
    ----------
    k1, k2 : MGSTA gains
    gbars : the coupling bounds
    plant : the AcademicPlant whose gbar is replaced
    progress : a bounds.Progress callback (stage "sweeping gbar") or None
    **kw : passed to `run`

    Returns
    -------
    the Verdicts, one per gbar
    """
    gbars = list(gbars)
    per = len(kw.get("switchings", SWITCHINGS)) * len(kw.get("x0", initial_ring()))
    out = []
    for i, u in enumerate(gbars):
        if progress is not None:
            progress("sweeping gbar", i * per, len(gbars) * per)
        out.append(run(replace(plant, gbar=u), k1, k2, stop_early=False, **kw))
    if progress is not None:
        progress("sweeping gbar", len(gbars) * per, len(gbars) * per)
    return out


def plot_boundary(path, verdicts: list, theorem: Bracket, simulated: Bracket,
                  threshold: float = 1e-3):
    """The figure: sup ||x|| over the hold window against gbar, with the
    threshold and both boundaries marked.

    Parameters
    ----------
    path : the PNG to write
    verdicts : `sweep`'s Verdicts
    theorem : `theorem_bracket`'s Bracket
    simulated : `simulated_bracket`'s Bracket
    threshold : the verdict's threshold (a horizontal line)

    Returns
    -------
    the path
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    g = np.array([v.gbar for v in verdicts])
    sup = np.array([v.tail_sup for v in verdicts])
    cap = 1e4
    fig, ax = plt.subplots(figsize=(7, 4))
    ok = np.array([v.converged for v in verdicts])
    ax.semilogy(g, np.minimum(sup, cap), "-", color="0.6", lw=1)
    ax.semilogy(g[ok], sup[ok], "o", color="tab:green", label="converged")
    ax.semilogy(g[~ok], np.minimum(sup[~ok], cap), "x", color="tab:red",
                label=f"not converged (a diverged run drawn at {cap:g})")
    ax.axhline(threshold, color="k", ls=":", lw=1, label=f"threshold {threshold:g}")
    ax.axvline(theorem.lo, color="tab:blue", ls="--",
               label=f"Theorem 1 (FeasibCond): {theorem.lo:.4f} "
                     f"(sqrt(5)-2 = {math.sqrt(5) - 2:.4f})")
    sim = simulated.lo
    ax.axvline(sim, color="tab:orange", ls="--", label=f"simulated boundary {sim:.3f}")
    ax.set_xlabel("coupling bound gbar")
    ax.set_ylabel("max ||x|| over the last second")
    ax.set_title("Academic example, gains of Algorithm 1 for gbar = 0.2, worst of 6 switchings",
                 fontsize=9)
    ax.legend(fontsize=7, loc="upper left")
    ax.grid(True, which="both", alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
