"""The largest certified box of plants (issue 21, item 2).

A campaign's parameter box (each sampled parameter's range) is scaled
about its centre, the nominal plant (Table I: each parameter's value in
the scenario, clamped into its range), by eps in [0, 1]: the range
[low, high] with centre c becomes [c - eps (c - low), c + eps (high - c)].
A box is *certified* when every plant checked in it has a positive
(eq:FeasibCond) margin (`certificate.fast_constants`, the phases of its
payload and wheel fault jointly) for the controller's structure and
nominal model. The plants checked at each eps are the centre, every
one-at-a-time extreme, the corners (all of them for up to 10 parameters,
else `corners` seeded random ones) and `samples` seeded uniform points
(the same unit points at every eps, scaled), then a greedy descent over
the corners from the worst of them (flip one parameter to its other end
while the margin falls). Bisection on eps (first
halving from 1, then in log scale to a relative `tol`) gives the inner
bound (certified on those plants) and the outer bound (a plant found with
a margin <= 0: it breaks the certificate); it assumes that a box that
fails contains a larger one that fails, which nested boxes make true for
the checked plants only up to the sampling.

Only the parameters that enter (eq:FeasibCond) are scaled (`RELEVANT`:
the inertias, masses, geometry, motor constants, the payload, the wheels'
effectiveness, the controller's nominal model and p); the others (friction,
initial states, noise, the disturbance, the switching times) do not change
the margin and are held at the centre (they matter to Assumption 1.2 and
the Q check, which `certificate.certify` reports separately).
"""
from __future__ import annotations

import itertools
import math
from dataclasses import asdict, dataclass, field

import numpy as np

from ..equations.mgsta import matched_parameters
from .bounds import Progress
from .certificate import Case, case_from_values, default_values, fast_constants, margin_of

__all__ = ["BoxResult", "RELEVANT", "centre_values", "largest_box", "matched_nominal", "scaled"]

RELEVANT = {"robot": ("m1", "m2", "J1", "J2", "J3", "Jm", "L", "l1", "l2", "r", "ka", "ra", "re",
                      "payload_mass", "payload_inertia", "effectiveness"),
            "controller": ("Mn", "kan", "ran", "ren", "p")}
"""instance -> the variables that enter (eq:FeasibCond)."""


def _relevant(name: str) -> bool:
    """Whether the parameter "instance.variable[i]" enters (eq:FeasibCond)."""
    instance, _, variable = name.partition(".")
    return variable.split("[")[0] in RELEVANT.get(instance, ())


def centre_values(base: dict, ranges: dict) -> dict:
    """The centre of each range: the parameter's value in `base` (else its
    FMU default, `certificate.default_values`) clamped into the range.

    Parameters
    ----------
    base : "instance.variable[i]" -> value of the scenario and the spec's fixed values
    ranges : name -> (low, high)

    Returns
    -------
    name -> centre
    """
    defaults = default_values()
    out = {}
    for name, (low, high) in ranges.items():
        value = base.get(name, defaults.get(name, 0.5 * (low + high)))
        out[name] = float(min(max(value, low), high))
    return out


def matched_nominal(values: dict) -> dict:
    """`values` with the controller's nominal model set to its plant without
    payload (M_n = diag M, k_an, r_an, r_en = k_a, r_a, r_e).

    Parameters
    ----------
    values : "instance.variable[i]" -> value
    """
    case = case_from_values(values)
    m = matched_parameters(case.plant, case.ctrl)
    out = dict(values)
    out.update({f"controller.Mn[{i + 1}]": v for i, v in enumerate(m.Mn)})
    out.update({"controller.kan": m.kan, "controller.ran": m.ran, "controller.ren": m.ren})
    return out


def scaled(centre: dict, ranges: dict, eps: float, u) -> dict:
    """The parameter values at the unit point u in [-1, 1]^k of the box scaled by eps.

    Parameters
    ----------
    centre : name -> centre
    ranges : name -> (low, high), in the order of u
    eps : the scale, in [0, 1]
    u : the unit point, (k,)

    Returns
    -------
    name -> value
    """
    out = {}
    for (name, (low, high)), x in zip(ranges.items(), u):
        c = centre[name]
        out[name] = c + eps * x * ((high - c) if x > 0 else (c - low))
    return out


def _unit_points(k: int, corners: int, samples: int, seed: int) -> tuple[np.ndarray, dict]:
    """The unit points checked at every eps and their count by kind.

    Parameters
    ----------
    k : the number of parameters
    corners : the most corners (all of them if 2^k <= max(corners, 1024))
    samples : uniform interior points
    seed : of the random corners and samples
    """
    rng = np.random.default_rng(seed)
    axes = np.concatenate([np.eye(k), -np.eye(k)]) if k else np.zeros((0, 0))
    if 2 ** k <= max(corners, 1024):
        corner = np.array(list(itertools.product((-1.0, 1.0), repeat=k))).reshape(-1, k)
        kind = f"all {len(corner)} corners"
    else:
        corner = rng.choice([-1.0, 1.0], size=(corners, k))
        kind = f"{corners} random corners of {2 ** k}"
    inner = rng.uniform(-1.0, 1.0, size=(samples, k))
    points = np.concatenate([np.zeros((1, k)), axes, corner, inner])
    return points, {"centre": 1, "one-at-a-time extremes": len(axes), "corners": kind,
                    "uniform samples": samples, "total": len(points)}


@dataclass
class BoxResult:
    """Outcome of `largest_box`.

    Parameters
    ----------
    structure : "paper" or "normalised"
    nominal : "matched" (to the centre plant) or "spec"
    epsilon : the largest certified scale found (= inner), 0 if the centre is not certified
    inner : certified on every checked plant at this eps
    outer : a plant with margin <= 0 was found at this eps (None: none up to eps = 1)
    centre_margin : the centre plant's margin
    binding : the constraint that binds at the breaking plant
    breaker : the breaking plant's scaled values (name -> value)
    breaker_margin : its margin
    checked : the checked plants at each eps, by kind
    parameters : the scaled parameters, name -> (low, centre, high)
    held : the spec's parameters held at the centre (they do not enter (eq:FeasibCond))
    evaluations : (eps, certified, smallest margin found) in order
    """

    structure: str
    nominal: str
    epsilon: float
    inner: float
    outer: float | None
    centre_margin: float
    binding: str = ""
    breaker: dict = field(default_factory=dict)
    breaker_margin: float | None = None
    checked: dict = field(default_factory=dict)
    parameters: dict = field(default_factory=dict)
    held: list = field(default_factory=list)
    evaluations: list = field(default_factory=list)

    def as_dict(self):
        """Returns the fields as a plain dict (for JSON)."""
        return asdict(self)


def largest_box(base: dict, ranges: dict, structure: str = "paper", nominal: str = "matched",
                tol: float = 0.01, corners: int = 256, samples: int = 64, seed: int = 0,
                descent: int = 4, progress: Progress | None = None) -> BoxResult:
    """The largest eps whose scaled box is certified (module docstring).

    Parameters
    ----------
    base : the scenario's and the spec's fixed values, "instance.variable[i]" -> value
    ranges : each sampled parameter's (low, high); those not RELEVANT are held
    structure : "paper" or "normalised"
    nominal : "matched" (the controller's nominal set to the centre plant) or
        "spec" (the controller of `base`)
    tol : relative tolerance of eps
    corners : the most corners checked
    samples : uniform points checked
    seed : of the corners and samples
    descent : sweeps of the greedy descent over the corners from the worst
        plant checked (0: none)
    progress : a bounds.Progress callback (stage "certifying the box", one
        step per eps evaluated; the total is an estimate) or None

    Returns
    -------
    a BoxResult
    """
    scaled_ranges = {n: r for n, r in ranges.items() if _relevant(n)}
    held = [n for n in ranges if not _relevant(n)]
    centre = centre_values(base, scaled_ranges)
    fixed = {**base, **centre_values(base, {n: ranges[n] for n in held})}
    if nominal == "matched":
        fixed = matched_nominal({**fixed, **centre})
    points, checked = _unit_points(len(scaled_ranges), corners, samples, seed)
    stage = f"certifying the box of the {structure} structure"
    per_plant = 9 * 64      # headings x (directions x 2 lambdas) of fast_constants, per phase
    phases = len(case_from_values({**fixed, **centre}).phases()) or 1
    estimate = (2 + 2 * max(1, math.ceil(math.log2(1 / tol)))) * len(points) * phases * per_plant
    evaluations = []
    pairs = [0]

    def margin(values):
        case = Case(**{**case_from_values({**fixed, **values}).__dict__, "structure": structure})
        pairs[0] += len(case.phases()) * per_plant
        return margin_of(fast_constants(case))

    def check(eps):
        """(certified, (smallest margin, binding, values) of the first failing or the worst plant).

        Parameters
        ----------
        eps : the scale
        """
        worst, worst_u = (math.inf, "", {}), None
        for i, u in enumerate(points):
            values = scaled(centre, scaled_ranges, eps, u)
            m, why = margin(values)
            if m < worst[0]:
                worst, worst_u = (m, why, values), u
            if progress is not None and i % 32 == 0:
                progress(stage, pairs[0], max(estimate, pairs[0]))
            if m <= 0:
                break
        if worst[0] > 0 and eps > 0 and descent and len(scaled_ranges):
            worst = _descend(worst, np.where(worst_u >= 0, 1.0, -1.0), eps)
        evaluations.append((eps, worst[0] > 0, worst[0]))
        return worst[0] > 0, worst

    def _descend(worst, u, eps):
        """Greedy descent over the corners from u: flip one sign at a time while
        the margin falls, up to `descent` sweeps (stops at a margin <= 0).

        Parameters
        ----------
        worst : (margin, binding, values) so far
        u : the starting corner
        eps : the scale
        """
        best = margin(scaled(centre, scaled_ranges, eps, u)) + (scaled(centre, scaled_ranges, eps, u),)
        if best[0] < worst[0]:
            worst = best
        for _ in range(descent):
            improved = False
            for j in range(len(u)):
                v = u.copy()
                v[j] = -v[j]
                values = scaled(centre, scaled_ranges, eps, v)
                m, why = margin(values)
                if m < best[0]:
                    best, u, improved = (m, why, values), v, True
                    worst = min(worst, best, key=lambda w: w[0])
                    if m <= 0:
                        return worst
            if not improved:
                break
        return worst

    ok0, at0 = check(0.0)
    result = BoxResult(structure, nominal, 0.0, 0.0, 0.0, at0[0], checked=checked,
                       parameters={n: (lo, centre[n], hi) for n, (lo, hi) in scaled_ranges.items()},
                       held=held)
    if not ok0:
        result.binding, result.breaker_margin = at0[1], at0[0]
        result.breaker = dict(centre)
        result.evaluations = evaluations
        return result
    ok, worst = check(1.0)
    if ok:
        result.epsilon = result.inner = 1.0
        result.outer = None
        result.evaluations = evaluations
        return result
    lo, hi, breaking = 0.0, 1.0, worst
    while True:                       # halve from 1 to a certified eps
        mid = hi / 2
        ok, worst = check(mid)
        if ok:
            lo = mid
            break
        hi, breaking = mid, worst
        if hi < 1e-9:
            break
    while lo > 0 and hi / lo > 1 + tol:   # bisection in log scale
        mid = math.sqrt(lo * hi)
        ok, worst = check(mid)
        if ok:
            lo = mid
        else:
            hi, breaking = mid, worst
    result.epsilon = result.inner = lo
    result.outer = hi
    result.breaker_margin, result.binding, result.breaker = breaking
    result.evaluations = evaluations
    if progress is not None:
        progress(stage, pairs[0], pairs[0])
    return result
