"""`mgsta-cosim design academic|robot`: constants, (eq:FeasibCond), Algorithm 1
and the Q check as a table or JSON, the progress on stderr."""
from __future__ import annotations

import argparse
import json
import math
import os
import sys

from dataclasses import replace

from .. import campaign, design, study
from ..design.options import DISTURBED, NOMINALS, STRUCTURES, RobotBox
from .argparser import Parser
from .argtypes import (at_least_two, coupling_bound, fraction, mgsta_power, non_negative,
                       positive, theta_bound, wheel_factors)
from .progress import StageProgress

__all__ = ["cmd_academic", "cmd_certify", "cmd_robot", "register", "render", "render_box",
           "run_design"]


def run_design(model, sampling: design.Sampling, q_sampling: design.Sampling,
               progress: design.bounds.Progress | None = None):
    """Constants, (eq:FeasibCond), Algorithm 1 and the Q check for one model.

    Parameters
    ----------
    model : the UncertaintyModel
    sampling : Sampling of the constants
    q_sampling : fresh Sampling of the Q check
    progress : a bounds.Progress callback (stages "estimating constants",
        "Q check") or None

    Returns
    -------
    (dict of the results, Constants)
    """
    c = design.estimate_constants(model, sampling, progress=progress)
    refused = design.algorithm.assumption_1_2_problem(model)
    d = design.Design(False, refused, failed_step=1) if refused else design.design_gains(c, model.b)
    out = {"model": model.name, "parameters": dict(alpha=model.alpha, beta=model.beta,
                                                   p=model.p, b=model.b, **model.notes),
           "samples": {"pairs": c.pairs, "contexts": c.contexts, "states": c.states,
                       "decades": list(sampling.decades), "directions": sampling.directions},
           "constants": c.values, "feasib_margin": design.feasibility_margin(c),
           "feasib_cond": design.feasibility_margin(c) > 0,
           "algorithm1": d.as_dict(), "refused": refused or None}
    if d.feasible:
        q = design.check_q(model, d, q_sampling, progress)
        out["q_check"] = {"min_eig_exact": q.min_eig_exact, "min_eig_paper": q.min_eig_paper,
                          "pairs": q.pairs}
    return out, c


def _fmt(v):
    return "-" if v is None or (isinstance(v, float) and math.isnan(v)) else f"{v + 0.0:.6g}"


def render(out: dict, paper: dict | None = None) -> str:
    """Human-readable table of `run_design`'s dict.

    Parameters
    ----------
    out : `run_design`'s dict
    paper : the paper's values, name -> value: a column of them if given

    Returns
    -------
    the text
    """
    s = out["samples"]
    lines = [f"model: {out['model']}   parameters: {out['parameters']}",
             f"samples: {s['pairs']} (context, x) pairs = {s['contexts']} contexts x "
             f"{s['states']} states (||x|| in 1e{s['decades'][0]}..1e{s['decades'][1]})", "",
             f"{'constant':<10}{'estimate':>14}" + (f"{'paper':>14}" if paper else "")]
    for name in design.bounds.TERMS:
        row = f"{name:<10}{_fmt(out['constants'][name]):>14}"
        if paper:
            row += f"{_fmt(paper.get(name)):>14}"
        lines.append(row)
    lines += ["", f"(eq:FeasibCond) gamma1 g_m - gamma4 - 2 sqrt(gamma3 gamma5) = "
              f"{out['feasib_margin']:.6g} -> {'holds' if out['feasib_cond'] else 'FAILS'}"]
    d = out["algorithm1"]
    if out.get("refused"):
        lines.append(out["refused"])
    elif d["feasible"]:
        lines += [f"Algorithm 1: p2* = {d['p2']:.6g}, p1* = {d['p1_star']:.6g}, "
                  f"p1# = {d['p1_sharp']:.6g}, p1 = {d['p1']:.6g}",
                  f"  k2 = b p1/p2 = {d['k2']:.6g}, k1 in ({d['k1_low']:.6g}, {d['k1_high']:.6g}),"
                  f" k1 = {d['k1']:.6g}"]
        q = out["q_check"]
        lines.append(f"Q check on {q['pairs']} fresh pairs: min eig 2Q (exact V') = "
                     f"{q['min_eig_exact']:.6g}, (eq:DefQ) as printed = {q['min_eig_paper']:.6g}")
    else:
        lines.append(d["message"])
    return "\n".join(lines)


def _emit(out, args, extra, paper=None):
    """Print `out` as JSON (--json) or as the table with the `extra` lines.

    Parameters
    ----------
    out : `run_design`'s dict
    args : the parsed args
    extra : lines printed after the table
    paper : see `render`
    """
    if args.json:
        print(json.dumps(out, indent=2, default=float))
    else:
        print("\n".join([render(out, paper)] + extra))


def _sampling(args, seed=0):
    """The Sampling of the parsed args (--directions).

    Parameters
    ----------
    args : the parsed args
    seed : the Sampling's seed, default 0
    """
    return design.Sampling(directions=args.directions, seed=seed)


def cmd_academic(args) -> int:
    """`design academic`: run the design for the parsed args, with its
    progress on stderr.

    Returns
    -------
    the exit code
    """
    with StageProgress() as progress:
        return _academic(args, progress)


def _academic(args, progress: design.bounds.Progress) -> int:
    """`design academic` for the parsed args.

    Parameters
    ----------
    args : the parsed args
    progress : reported to
    """
    if args.figure and not os.path.isdir(os.path.dirname(os.path.abspath(args.figure))):
        print(f"error: --figure: no directory {os.path.dirname(args.figure)}", file=sys.stderr)
        return 2
    plant = design.AcademicPlant(gbar=args.gbar, d1=args.d1, h0=args.h0, b=args.b)
    extra = []
    out, _ = run_design(design.academic_model(plant), _sampling(args), _sampling(args, seed=1),
                        progress)
    if args.max_gbar:
        g = design.bisect_feasible(
            lambda u: design.academic_model(design.AcademicPlant(gbar=u), n_t=1), 0.0, 0.99,
            _sampling(args), progress=progress)
        out["max_gbar"] = g
        extra.append(f"largest gbar with (eq:FeasibCond) (bisection, tol 1e-4): {g:.4f}")
    if args.simulate:
        d = out["algorithm1"]
        if not d["feasible"]:
            print(f"error: cannot simulate: {d['message']}", file=sys.stderr)
            return 2
        progress.close()
        sim = design.academic_sim
        r = sim.simulate(plant, d["k1"], d["k2"], sim.initial_ring(), T=args.T, h=args.h)
        t_reach, floor = sim.reaching(r)
        out["simulation"] = {"h": args.h, "T": args.T, "reaching_time": t_reach, "floor": floor,
                             "initial_norm": 2.0, "initial_states": 8}
        extra.append(f"simulation (Euler h={args.h:g}, g = gbar sign(sin 5t), 8 states "
                             f"with ||x0|| = 2): reaching time {t_reach:.4g} s, floor {floor:.3g}")
    if args.simulated_boundary or args.figure:
        code = _boundary(args, plant, out, extra, progress)
        if code:
            return code
    progress.close()
    _emit(out, args, extra)
    return 0


def _boundary(args, plant, out, extra, progress) -> int:
    """`--simulated-boundary` / `--figure`: Theorem 1's bracket of the largest
    gbar beside the simulated one for the designed gains, into `out` and `extra`.

    Parameters
    ----------
    args : the parsed args
    plant : the AcademicPlant (--d1, --h0, --b; its gbar is replaced)
    out : `run_design`'s dict, gets "boundary"
    extra : the lines printed after the table, get two more
    progress : reported to

    Returns
    -------
    the exit code, 0 if it went through
    """
    bd = design.boundary
    d = out["algorithm1"]
    if not d["feasible"]:
        print(f"error: cannot simulate: {d['message']}", file=sys.stderr)
        return 2
    th = bd.theorem_bracket(_sampling(args), progress=progress)
    sim, verdicts = bd.simulated_bracket(d["k1"], d["k2"], plant=plant, progress=progress)
    failing = [v.worst for v in verdicts if not v.converged]
    exact = math.sqrt(5.0) - 2.0
    ratio = sim.lo / th.lo
    r = bd.RUN
    out["boundary"] = {
        "sqrt5_minus_2": exact, "theorem": th.as_dict(),
        "simulated": {**sim.as_dict(), "k1": d["k1"], "k2": d["k2"], **bd.RUN,
                      "initial_states": 8, "initial_norm": 2.0,
                      "switchings": [s.name for s in bd.SWITCHINGS],
                      "failing_switchings": sorted(set(failing))},
        "ratio": ratio}
    hi = "none below 0.999" if math.isnan(sim.hi) else f"{sim.hi:.4f}"
    extra += [f"largest gbar, Theorem 1 (eq:FeasibCond): [{th.lo:.5f}, {th.hi:.5f}] "
              f"(sqrt(5) - 2 = {exact:.5f})",
              f"largest gbar, simulation with k1 = {d['k1']:.4g}, k2 = {d['k2']:.4g} "
              f"({len(bd.SWITCHINGS)} switchings incl. greedy, 8 states ||x0|| = 2, Euler "
              f"h = {r['h']:g} s, ||x|| <= {r['threshold']:g} over the last {r['hold']:g} s of "
              f"{r['T']:g} s): [{sim.lo:.4f}, {hi}], {ratio:.2f}x the theorem's"]
    if args.figure:
        grid = [round(0.1 * i, 2) for i in range(9)] + [round(0.9 + 0.01 * i, 2) for i in range(10)]
        sweep = bd.sweep(d["k1"], d["k2"], grid, plant=plant, progress=progress)
        bd.plot_boundary(args.figure, sweep, th, sim)
        out["boundary"]["figure"] = str(args.figure)
        out["boundary"]["sweep"] = [{"gbar": v.gbar, "tail_sup": v.tail_sup,
                                     "converged": v.converged} for v in sweep]
        extra.append(f"figure: {args.figure}")
    return 0


def cmd_robot(args) -> int:
    """`design robot`: run the design for the parsed args, with its progress
    on stderr (a bar on a terminal, else a line per stage).

    Returns
    -------
    the exit code
    """
    with StageProgress() as progress:
        return _robot(args, progress)


def _robot(args, progress: design.bounds.Progress) -> int:
    """`design robot` for the parsed args.

    Parameters
    ----------
    args : the parsed args
    progress : reported to
    """
    box = RobotBox(theta_max=args.theta_max, omega_max=args.omega_max, err_max=args.err_max,
                   speed_max=args.speed_max, grid=args.grid,
                   w_amp=DISTURBED if args.disturbed else (0.0, 0.0, 0.0))
    ctrl = replace(design.examples.robot_controller(args.nominal), p=args.p)
    plant = design.examples.loaded_plant(args.payload_mass, args.payload_inertia)
    kappa = design.kappa.channel_gain_ratios(plant, ctrl, args.effectiveness)
    ok = design.kappa.admitted(kappa)
    effects = ""
    if args.payload_mass or args.payload_inertia or args.effectiveness != (1.0,) * 4:
        effects = (f" with payload {args.payload_mass:g} kg, {args.payload_inertia:g} kg m^2 and "
                   f"wheel effectiveness {','.join(f'{e:g}' for e in args.effectiveness)}")
    print(f"nominal '{args.nominal}'{effects}: true/nominal input gain kappa per channel "
          "(x, y, theta) = " + ", ".join(f"{k:.4g}" for k in kappa) + "; admits " + ", ".join(ok)
          + f" ({_ranges()})", file=sys.stderr if args.json else sys.stdout)
    model = design.robot_model(box, plant=plant, ctrl=ctrl, effectiveness=args.effectiveness,
                               structure=args.structure)
    out, c = run_design(model, _sampling(args), _sampling(args, seed=1), progress)
    out["nominal"] = args.nominal
    out["structure"] = args.structure
    out["kappa"] = [float(k) for k in kappa]
    out["discretizations_admitted"] = ok
    if out["refused"]:
        progress.close()
        _emit(out, args, [], design.examples.PAPER_ROBOT)
        return 0
    inside = design.gains_inside(c, model.b, 42.0, 13.0)
    out["paper_gains_42_13_inside"] = inside is not None
    out["paper_gains_design"] = inside.as_dict() if inside else None
    q, p2 = design.algorithm.best_q_for_gains(model, 42.0, 13.0,
                                              design.Sampling(directions=16, per_decade=1, seed=1),
                             progress=progress)
    progress.close()
    out["paper_gains_best_q"] = {"min_eig_exact": q, "p2": p2}
    extra = ["paper gains k1 = 42, k2 = 13: " + (
        f"inside the Algorithm-1 interval for p2 = {inside.p2:.4g}, p1 = {inside.p1:.4g}"
        if inside else "not inside the Algorithm-1 interval for any p2 (p1 = 13 p2 / b)"),
             f"  best min eig of 2Q for k1 = 42, k2 = 13 over p2 (p1 = 13 p2 / b): {q:.4g} "
             f"at p2 = {p2:.4g} ({'certified' if q > 0 else 'not certified'} on the samples)"]
    _emit(out, args, extra, design.examples.PAPER_ROBOT)
    return 0


def _spec_ranges(spec, base: dict) -> dict:
    """Each sampled parameter's range (low, high): a uniform's ends, a normal's
    clip (else mean -+ 3 sd), the smallest and largest of numeric choices.

    Parameters
    ----------
    spec : the campaign Spec
    base : the values the percent parameters are centred on
    """
    out = {}
    for d in campaign.spec.distributions(spec, base):
        if d.kind == "uniform":
            out[d.name] = (float(d.low), float(d.high))
        elif d.kind == "normal":
            low = d.low if math.isfinite(d.low) else d.mean - 3 * d.sd
            high = d.high if math.isfinite(d.high) else d.mean + 3 * d.sd
            out[d.name] = (float(low), float(high))
        elif all(isinstance(c, (int, float)) and not isinstance(c, bool) for c in d.choices):
            out[d.name] = (float(min(d.choices)), float(max(d.choices)))
    return out


def cmd_certify(args) -> int:
    """`design certify SPEC.toml`: the largest certified box of the spec's
    parameter box for each structure asked, progress on stderr.

    Parameters
    ----------
    args : the parsed args (spec, json, structure, nominal, tol, corners, samples)

    Returns
    -------
    the exit code
    """
    spec = campaign.load_spec(args.spec)
    if spec.system is not None:
        raise campaign.SpecError(f"{args.spec}: design certify takes a campaign of the closed "
                                 f"loop (a scenario), not one over a system")
    if spec.events is not None or spec.event_tables:
        raise campaign.SpecError(f"{args.spec}: design certify: the certificate (Theorem 1) is of "
                                 f"the plant's fixed values, it does not cover timed events")
    base = {**design.certificate.default_values(),
            **study.closed_loop.SCENARIOS[spec.scenario], **spec.start_values}
    ranges = _spec_ranges(spec, base)
    structures = STRUCTURES if args.structure == "both" else (args.structure,)
    out = {"spec": str(args.spec), "nominal": args.nominal, "tol": args.tol, "structures": {}}
    with StageProgress() as progress:
        for structure in structures:
            r = design.box.largest_box(base, ranges, structure, args.nominal, tol=args.tol,
                                       corners=args.corners, samples=args.samples,
                                       progress=progress)
            out["structures"][structure] = r.as_dict()
    centre = design.box.centre_values(base, ranges)
    case = design.certificate.case_from_values({**base, **centre})
    out["assumption_1_2"] = design.certificate.certify(case, q_check=False).assumption or None
    if args.json:
        print(json.dumps(out, indent=2, default=float))
    else:
        print(render_box(out))
    return 0


def render_box(out: dict) -> str:
    """Human-readable text of `cmd_certify`'s dict.

    Parameters
    ----------
    out : the dict (spec, nominal, structures, assumption_1_2)

    Returns
    -------
    the text
    """
    lines = [f"spec: {out['spec']}   nominal model: {out['nominal']}   "
             f"(eq:FeasibCond) over the spec's box scaled about its centre by eps"]
    for structure, r in out["structures"].items():
        lines += ["", f"structure '{structure}': centre margin {r['centre_margin']:.6g}"]
        if r["outer"] == 0.0:
            lines.append(f"  not certified even at the centre (eps = 0): {r['binding']}")
            continue
        outer = "none up to eps = 1" if r["outer"] is None else f"{r['outer']:.6g}"
        lines += [f"  eps* = {r['epsilon']:.6g}: inner bound {r['inner']:.6g} (certified on the "
                  f"plants checked), outer bound {outer} (a plant with margin <= 0)",
                  "  checked at each eps: " + ", ".join(f"{k} {v}" for k, v in r["checked"].items()
                                                         if k != "total")
                  + f" ({r['checked']['total']} plants) and a greedy descent over the corners"]
        if r["outer"] is not None:
            lines += [f"  binding: {r['binding']}",
                      f"  breaking plant (margin {r['breaker_margin']:.4g}):"]
            for name, value in r["breaker"].items():
                low, c, high = r["parameters"][name]
                side = (value - c) / ((high - c) if value > c else (c - low)) if value != c else 0.0
                lines.append(f"    {name:<26}{value:>14.6g}   ({100 * side:+.2f} % of the way "
                             f"to the range's end)")
        if r["held"]:
            lines.append("  held at the centre (not in (eq:FeasibCond)): " + ", ".join(r["held"]))
    if out["assumption_1_2"]:
        lines += ["", "Theorem 1 still cannot certify the spec's loop: " + out["assumption_1_2"]]
    return "\n".join(lines)


def _ranges() -> str:
    """The kappa ranges as text, e.g. "implicit needs kappa in (0, 2)"."""
    return "; ".join(f"{name} needs kappa in ({low:g}, {high:.4g})"
                     for name, (low, high) in design.kappa.KAPPA_RANGES.items() if math.isfinite(high))


def register(subparsers) -> argparse.ArgumentParser:
    """Add `design` with `academic`, `robot` and `certify` to an argparse `subparsers` object.

    Returns
    -------
    the `design` parser
    """
    about = ("MGSTA gain design (Theorem 1, Algorithm 1) for the paper's two examples, and the "
             "certified box of a campaign")
    p = subparsers.add_parser("design", help=about, description=about)
    sub = p.add_subparsers(dest="design_command", required=True, metavar="EXAMPLE",
                           title="examples", parser_class=Parser)
    common = Parser(add_help=False)
    common.add_argument("--json", action="store_true",
                        help="print the results as JSON on stdout instead of a table "
                             "(progress and notes go to stderr)")
    common.add_argument("--directions", type=at_least_two, default=64,
                        help="state directions sampled at every radius, >= 2 (default: 64)")

    about = "section 'An Academic Example': n = 2, coupling |g| <= gbar"
    a = sub.add_parser("academic", parents=[common], help=about, description=about)
    a.add_argument("--gbar", type=coupling_bound, default=0.2,
                   help="coupling bound |g| <= gbar, in [0, 1) (default: 0.2)")
    a.add_argument("--max-gbar", action="store_true",
                   help="also bisect the largest gbar with (eq:FeasibCond)")
    a.add_argument("--simulate", action="store_true",
                   help="also simulate the loop with the designed gains (--h, --T)")
    a.add_argument("--simulated-boundary", action="store_true",
                   help="also bisect the largest gbar at which the loop with the designed gains "
                        "converges in simulation under worst-case switching, beside the theorem's "
                        "bracket (about a minute)")
    a.add_argument("--figure", metavar="PNG",
                   help="also sweep gbar and write the figure of --simulated-boundary to PNG "
                        "(implies it; a few minutes) (default: no figure)")
    a.add_argument("--d1", type=float, default=0.5,
                   help="||Delta_1|| of the perturbation (default: 0.5)")
    a.add_argument("--h0", type=float, default=0.25, help="amplitude of h(t) in f2 (default: 0.25)")
    a.add_argument("--b", type=positive, default=1.0, help="MGSTA gain b (default: 1)")
    a.add_argument("--h", type=positive, default=1e-4,
                   help="Euler step of --simulate, s (default: 1e-4)")
    a.add_argument("--T", type=positive, default=4.0,
                   help="simulated time of --simulate, s (default: 4)")
    a.set_defaults(func=cmd_academic)

    about = "section 'The Motivation Example': the omnidirectional robot over an operating box"
    r = sub.add_parser("robot", parents=[common], help=about, description=about)
    box = RobotBox()
    r.add_argument("--theta-max", type=theta_bound, default=box.theta_max,
                   help=f"|theta| bound, rad, < pi/2 (default: {box.theta_max:g})")
    r.add_argument("--omega-max", type=positive, default=box.omega_max,
                   help=f"|theta'| bound, rad/s (default: {box.omega_max:g})")
    r.add_argument("--err-max", type=positive, default=box.err_max,
                   help=f"|x~|, |y~| bound, m (default: {box.err_max:g})")
    r.add_argument("--speed-max", type=positive, default=box.speed_max,
                   help=f"|x'|, |y'| bound, m/s (default: {box.speed_max:g})")
    r.add_argument("--grid", type=at_least_two, default=box.grid,
                   help=f"grid points per box axis, >= 2 (default: {box.grid})")
    r.add_argument("--nominal", choices=NOMINALS, default="paper",
                   help="nominal model for G0: paper (M_n = 7.7341 I, r_en = 57), table "
                        "(M_n = Table-I M, r_en = 57) or matched (Delta_M = 0) (default: paper)")
    r.add_argument("--structure", choices=STRUCTURES, default="paper",
                   help="controller structure: paper (u = -k1 phi1 + b G0^-1 v) or normalised "
                        "(u = G0^-1 (-k1 phi1 + b v)) (default: paper)")
    r.add_argument("--p", type=mgsta_power, default=0.4,
                   help="MGSTA power p in (0, 1/2]; below 1/2 a perturbation whose derivative "
                        "does not vanish at s = 0 is refused (default: 0.4, the paper's)")
    r.add_argument("--disturbed", action="store_true",
                   help="include the disturbed scenario's w(t) = [0.5 sin t, 0.5 cos t, 0.05 sin 2t] "
                        "(default: no disturbance)")
    r.add_argument("--payload-mass", type=non_negative, default=0.0,
                   help="payload on the body, kg (in kappa and the constants) (default: 0)")
    r.add_argument("--payload-inertia", type=non_negative, default=0.0,
                   help="payload inertia on the body, kg m^2 (default: 0)")
    r.add_argument("--effectiveness", type=wheel_factors, default=(1.0, 1.0, 1.0, 1.0),
                   metavar="E1,E2,E3,E4",
                   help="wheel effectiveness factors, each in (0, 1] (default: 1,1,1,1)")
    r.set_defaults(func=cmd_robot)

    about = ("the largest box of a campaign spec's plants (scaled about its centre) that "
             "Theorem 1's (eq:FeasibCond) certifies, with inner and outer bounds")
    c = sub.add_parser("certify", help=about, description=about)
    c.add_argument("spec", metavar="SPEC.toml", help="campaign spec, e.g. campaigns/robustness.toml")
    c.add_argument("--json", action="store_true",
                   help="print the results as JSON on stdout instead of text (default: off)")
    c.add_argument("--structure", choices=(*STRUCTURES, "both"), default="both",
                   help="controller structure to certify: paper, normalised or both (default: both)")
    c.add_argument("--nominal", choices=("matched", "spec"), default="matched",
                   help="the controller's nominal model: matched to the box's centre plant, or "
                        "the spec's controller as it is (default: matched)")
    c.add_argument("--tol", type=fraction, default=0.01,
                   help="relative tolerance of eps*, in (0, 1] (default: 0.01)")
    c.add_argument("--corners", type=at_least_two, default=256,
                   help="random corners checked at each eps when there are more than 1024 "
                        "(default: 256)")
    c.add_argument("--samples", type=at_least_two, default=64,
                   help="uniform interior plants checked at each eps (default: 64)")
    c.set_defaults(func=cmd_certify)
    return p

