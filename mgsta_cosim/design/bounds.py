"""Sampled estimates of the constants of Assumption 1, (eq:MainBounds2),
(eq:DefMus) and (eq:DefThetas).

A constant is the extreme, over a finite sample set, of an eigenvalue or a
norm of a matrix built from G0, Delta_G, Delta_1..3 (the uncertainty model)
and from J(x) = J(x)/c(x), A = Delta_3/c(x) (the MGSTA, paper section
"Main Result"). The sample set is the product of

* uncertainty contexts (time t, uncertain parameters and states) drawn by the
  model, and
* states x: many directions times ||x|| over decades (default 1e-12..1e12),
  so that the eigenvalues of J(x) sweep [1, 1/(1-p)) and 1/c(x) sweeps
  (0, 1/beta).

Every value is therefore an inner estimate of a supremum (it can only grow
with more samples); the number of (context, x) pairs is reported.

Sign convention: the proof uses each (eq:DefThetas)/(eq:DefMus) bound with
the sign the term has in the expansion of Q21^T Q21 or of 2 Q11 (see
docs/design.md). Where the term enters with a minus sign the constant is
lambda_max(-2Sym{X}); those are marked `-` in TERMS.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable, Iterator, NamedTuple

import numpy as np

from ..equations.mgsta import c_scalar, scaled_jacobian

__all__ = ["FEASIBILITY_TERMS", "TERMS", "Block", "Constants", "MatrixFn", "Progress", "Sampling",
           "UncertaintyModel", "eig_extremes", "estimate_constants", "gram", "pair_blocks",
           "pair_count", "part_of", "reduce_term", "sample_sets", "state_samples", "sym2",
           "unit_directions"]

MatrixFn = Callable[[np.ndarray, np.ndarray, dict], np.ndarray]
"""(t (N,), x (N, n), w dict of (N, ...) arrays) -> (N, n, n) or broadcastable."""

Progress = Callable[[str, int, int], None]
"""progress(stage, done, total): `done` of the `total` (context, x) pairs of
the stage named `stage` (e.g. "estimating constants") are evaluated; called
with done = 0 as a stage starts and after every batch. The design code only
calls it; what it shows (a bar, a line) is the caller's business."""


@dataclass(frozen=True)
class UncertaintyModel:
    """System (eq:sys) with G = (I + Delta_G) G0 (eq:GMatrix) and f as in
    (eq:f), (eq:df2), plus the designer's MGSTA parameters.

    Parameters
    ----------
    n : state dimension
    G0, DG, D1, D2, D3 : G0, Delta_G and Delta_1..3, each a MatrixFn
    contexts : rng -> (t (K,), w dict of (K, ...) arrays), the uncertainty contexts
    alpha, beta, p, b : MGSTA parameters (eq:GSTA)
    name : label for output
    notes : extra parameters to report
    df2_at_zero : what of d/dt[(I + Delta_G)^-1 f2] does not vanish at x = 0
        ("" if all of it does): for p < 1/2 Assumption 1.2 then fails
    """

    n: int
    G0: MatrixFn
    DG: MatrixFn
    D1: MatrixFn
    D2: MatrixFn
    D3: MatrixFn
    contexts: Callable[[np.random.Generator], tuple]  # rng -> (t (K,), w dict)
    alpha: float = 1.0
    beta: float = 1.0
    p: float = 0.5
    b: float = 1.0
    name: str = ""
    notes: dict = field(default_factory=dict)
    df2_at_zero: str = ""


@dataclass(frozen=True)
class Sampling:
    """State sampling: `directions` unit vectors times `per_decade` radii per
    decade over 10^decades[0] .. 10^decades[1].

    Parameters
    ----------
    directions : number of unit vectors, default 64
    decades : the exponent range of ||x||, default (-12, 12)
    per_decade : radii per decade, default 2
    seed : of the random generator (directions for n > 2, contexts)
    max_pairs : (context, x) pairs evaluated at once (memory bound)
    """

    directions: int = 64
    decades: tuple = (-12, 12)
    per_decade: int = 2
    seed: int = 0
    max_pairs: int = 200_000   # pairs evaluated at once (memory bound)


def unit_directions(n: int, count: int, rng: np.random.Generator) -> np.ndarray:
    """Unit vectors: a uniform angle grid on the circle for n = 2; otherwise
    the +-coordinate axes, the +-diagonals and random Gaussian directions.

    Parameters
    ----------
    n : dimension
    count : number wanted (at least 2n + 2 for n > 2)
    rng : the random generator

    Returns
    -------
    unit vectors, (count, n)
    """
    if n == 2:
        a = 2.0 * np.pi * np.arange(count) / count
        return np.stack([np.cos(a), np.sin(a)], -1)
    eye = np.eye(n)
    fixed = np.concatenate([eye, -eye, np.ones((1, n)) / np.sqrt(n), -np.ones((1, n)) / np.sqrt(n)])
    rand = rng.standard_normal((max(count - len(fixed), 0), n))
    d = np.concatenate([fixed, rand])[:max(count, len(fixed))]
    return d / np.linalg.norm(d, axis=-1, keepdims=True)


def state_samples(n: int, s: Sampling, rng: np.random.Generator) -> np.ndarray:
    """x samples: every direction at every radius of the Sampling.

    Parameters
    ----------
    n : dimension
    s : the Sampling
    rng : the random generator

    Returns
    -------
    x, (N, n)
    """
    lo, hi = s.decades
    r = np.logspace(lo, hi, (hi - lo) * s.per_decade + 1)
    d = unit_directions(n, s.directions, rng)
    return (r[:, None, None] * d[None, :, :]).reshape(-1, n)


class Block(NamedTuple):
    """Matrices of one batch of (context, x) pairs, each (N, n, n) except x, c.

    Parameters
    ----------
    x : states, (N, n)
    c : c(x) (eq:c), (N,)
    J : scaled Jacobian J/c (Remark 1)
    A : Delta_3 / c
    DG : Delta_G
    IG : I + Delta_G
    G : (I + Delta_G) G0 (eq:GMatrix)
    D1, D2, D3 : Delta_1..3
    """

    x: np.ndarray
    c: np.ndarray
    J: np.ndarray    # scaled Jacobian J/c (Remark 1)
    A: np.ndarray    # Delta_3 / c
    DG: np.ndarray
    IG: np.ndarray   # I + Delta_G
    G: np.ndarray    # (I + Delta_G) G0  (eq:GMatrix)
    D1: np.ndarray
    D2: np.ndarray
    D3: np.ndarray


def _take(w: dict, idx) -> dict:
    """The rows `idx` of every array of the context dict.

    Parameters
    ----------
    w : name -> (K, ...) array
    idx : the context indices
    """
    return {k: np.asarray(v)[idx] for k, v in w.items()}


def sample_sets(model: UncertaintyModel, s: Sampling):
    """The contexts and state samples, from seed s.seed.

    Parameters
    ----------
    model : the UncertaintyModel (its contexts (t, w))
    s : the Sampling (the state samples x)

    Returns
    -------
    (t, w, x)
    """
    rng = np.random.default_rng(s.seed)
    t, w = model.contexts(rng)
    return np.asarray(t, float), w, state_samples(model.n, s, rng)


def pair_count(model: UncertaintyModel, s: Sampling) -> int:
    """The number of (context, x) pairs `pair_blocks`(model, s) yields.

    Parameters
    ----------
    model : the UncertaintyModel
    s : the Sampling
    """
    t, _, xs = sample_sets(model, s)
    return len(t) * len(xs)


def part_of(progress: Progress | None, stage: str, offset: int, total: int) -> Progress | None:
    """`progress` for one part of the longer stage named `stage`: reports
    offset + done of `total` pairs.

    Parameters
    ----------
    progress : the Progress of the whole stage, or None
    stage : the stage's name
    offset : the pairs of the parts before
    total : the pairs of the whole stage

    Returns
    -------
    the Progress of the part; None if progress is None
    """
    if progress is None:
        return None
    return lambda _, done, __: progress(stage, offset + done, total)


def pair_blocks(model: UncertaintyModel, s: Sampling, progress: Progress | None = None,
                stage: str = "pairs") -> Iterator[Block]:
    """All (context, x) pairs of `sample_sets`(model, s), in batches of at most
    `s.max_pairs` pairs.

    Parameters
    ----------
    model : the UncertaintyModel
    s : the Sampling
    progress : if given, called as progress(stage, done, total) (see Progress)
        as the batches go
    stage : the stage name reported, default "pairs"

    Yields
    ------
    a Block per batch
    """
    t, w, xs = sample_sets(model, s)
    per = max(1, s.max_pairs // len(xs))
    n = model.n
    total, done = len(t) * len(xs), 0
    if progress is not None:
        progress(stage, 0, total)
    for start in range(0, len(t), per):
        ci = np.repeat(np.arange(start, min(start + per, len(t))), len(xs))
        x = np.tile(xs, (len(ci) // len(xs), 1))
        tt, ww = t[ci], _take(w, ci)
        shape = (len(ci), n, n)

        def ev(fn):
            return np.broadcast_to(np.asarray(fn(tt, x, ww), float), shape)

        c = c_scalar(x, model.alpha, model.beta, model.p)[:, 0]
        DG, D3 = ev(model.DG), ev(model.D3)
        IG = np.eye(n) + DG
        yield Block(x=x, c=c, J=scaled_jacobian(x, model.alpha, model.beta, model.p),
                    A=D3 / c[:, None, None], DG=DG, IG=IG, G=IG @ ev(model.G0),
                    D1=ev(model.D1), D2=ev(model.D2), D3=D3)
        done += len(ci)
        if progress is not None:
            progress(stage, done, total)


def sym2(X):
    """2 Sym{X} = X + X^T of the (batched) matrix X. Returns it, shaped like X."""
    return X + X.swapaxes(-1, -2)


def gram(X):
    """Gram{X} = X^T X of the (batched) matrix X. Returns it, (..., m, m)."""
    return X.swapaxes(-1, -2) @ X


def _T(X):
    return X.swapaxes(-1, -2)


def _Y(k: Block, b):
    """(I + Delta_G^T) A^T b + J Delta_1, the matrix of theta_12 (eq:DefThetas).

    Parameters
    ----------
    k : the Block
    b : MGSTA gain
    """
    return b * _T(k.IG) @ _T(k.A) + k.J @ k.D1


def _Z(k: Block):
    """Delta_2 + A Delta_1 (theta_11, eq:DefThetas)."""
    return k.D2 + k.A @ k.D1


# name -> (reduction, matrix of the block). Reductions: "min" lambda_min,
# "max" lambda_max, "-max" lambda_max of the negative, "norm" spectral norm.
TERMS: dict[str, tuple[str, Callable]] = {
    "g_m": ("min", lambda k, b: sym2(k.G)),                         # (eq:Gbounds)
    "g_M": ("max", lambda k, b: sym2(k.G)),
    "delta1": ("norm", lambda k, b: k.D1),                          # Assumption 1.2
    "delta2": ("norm", lambda k, b: k.D2),
    "delta3": ("norm", lambda k, b: k.D3),
    "gamma1": ("min", lambda k, b: sym2(k.J @ k.IG)),              # (eq:BoundDeltaG)
    "gamma2": ("max", lambda k, b: sym2(k.J @ k.IG)),
    "gamma3": ("max", lambda k, b: gram(k.J @ k.G)),               # (eq:MainBounds2)
    "gamma4": ("max", lambda k, b: sym2(k.DG @ k.J @ k.G)),
    "gamma5": ("max", lambda k, b: gram(_T(k.DG))),
    "mu1": ("max", lambda k, b: sym2(k.D1)),                        # (eq:DefMus)
    "mu2": ("max", lambda k, b: sym2(k.A @ k.G)),
    "mu3": ("-max", lambda k, b: sym2(_Z(k))),
    "mu4": ("max", lambda k, b: sym2(k.A @ k.IG)),
    "theta1": ("-max", lambda k, b: sym2(_T(k.G) @ k.J @ k.A @ k.G)),   # (eq:DefThetas)
    "theta2": ("max", lambda k, b: gram(k.A @ k.G)),
    "theta3": ("-max", lambda k, b: sym2(_T(_Y(k, b)) @ k.J @ k.G)),
    "theta4": ("max", lambda k, b: sym2(_T(_Z(k)) @ k.J @ k.G)),
    "theta5": ("max", lambda k, b: sym2(_T(_Y(k, b)) @ k.A @ k.G)),
    "theta6": ("-max", lambda k, b: sym2(k.DG @ k.A @ k.G)),
    "theta7": ("-max", lambda k, b: sym2(_T(_Z(k)) @ k.A @ k.G)),
    "theta8": ("-max", lambda k, b: sym2(k.DG @ _Y(k, b))),
    "theta9": ("max", lambda k, b: sym2(k.DG @ _Z(k))),
    "theta10": ("-max", lambda k, b: sym2(_T(_Z(k)) @ _Y(k, b))),
    "theta11": ("max", lambda k, b: gram(_Z(k))),
    "theta12": ("max", lambda k, b: gram(_Y(k, b))),
}


def eig_extremes(S: np.ndarray):
    """(lambda_min, lambda_max) of a batch of symmetric matrices; closed form
    for 2x2, numpy.linalg.eigvalsh otherwise.

    Parameters
    ----------
    S : symmetric matrices, (N, n, n)

    Returns
    -------
    two arrays, (N,)
    """
    if S.shape[-1] == 2:
        m = 0.5 * (S[:, 0, 0] + S[:, 1, 1])
        r = np.hypot(0.5 * (S[:, 0, 0] - S[:, 1, 1]), S[:, 0, 1])
        return m - r, m + r
    e = np.linalg.eigvalsh(S)
    return e[:, 0], e[:, -1]


def reduce_term(kind: str, X: np.ndarray) -> float:
    """Extreme over the batch of the eigenvalue/norm named by `kind`.

    Parameters
    ----------
    kind : "min", "max", "-max" or "norm", see TERMS
    X : the batch, (N, n, n)

    Returns
    -------
    a float
    """
    if kind == "norm":
        return float(np.sqrt(max(eig_extremes(gram(X))[1].max(), 0.0)))
    if kind == "min":
        return float(eig_extremes(X)[0].min())
    if kind == "max":
        return float(eig_extremes(X)[1].max())
    return float(-eig_extremes(X)[0].min())


@dataclass(frozen=True)
class Constants:
    """Estimated constants (same symbols as the paper) and the sample count.

    c["gamma1"] reads values.

    Parameters
    ----------
    values : name -> estimate
    pairs : number of (context, x) pairs
    contexts : number of contexts
    states : number of state samples
    """

    values: dict
    pairs: int
    contexts: int
    states: int

    def __getitem__(self, name):
        """The estimate of the constant `name`."""
        return self.values[name]


FEASIBILITY_TERMS = ("g_m", "gamma1", "gamma3", "gamma4", "gamma5")
"""The constants of (eq:FeasibCond)."""


def estimate_constants(model: UncertaintyModel, s: Sampling = Sampling(),
                       names=tuple(TERMS), progress: Progress | None = None) -> Constants:
    """Estimate the constants `names` of TERMS over the (context, x) pairs.

    Parameters
    ----------
    model : the UncertaintyModel
    s : the Sampling
    names : the TERMS to estimate, default all
    progress : a Progress callback (stage "estimating constants") or None

    Returns
    -------
    the Constants
    """
    best: dict[str, float] = {}
    pairs = 0
    for k in pair_blocks(model, s, progress, "estimating constants"):
        pairs += len(k.x)
        for name in names:
            kind, fn = TERMS[name]
            v = reduce_term(kind, fn(k, model.b))
            old = best.get(name, v)
            best[name] = min(old, v) if kind == "min" else max(old, v)
    t, _, xs = sample_sets(model, s)
    return Constants(values=best, pairs=pairs, contexts=len(t), states=len(xs))
