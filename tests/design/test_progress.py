"""Progress of the design (issue #13, item 6): the design functions report
the pairs they evaluate to a `progress(stage, done, total)` callback and
print nothing; the numbers are the same with and without it (the display,
cli.progress.StageProgress: tests/cli/test_progress.py)."""
import math

from mgsta_cosim.design.algorithm import (best_q_for_gains, bisect_feasible, check_q,
                                          design_gains)
from mgsta_cosim.design.bounds import FEASIBILITY_TERMS, Sampling, estimate_constants
from mgsta_cosim.design.examples import AcademicPlant, academic_model

FAST = Sampling(directions=8, per_decade=1, max_pairs=1000)   # several batches
MODEL = academic_model(AcademicPlant(gbar=0.2), n_t=6)


class Recorder:
    """A progress callback that keeps its calls (stage, done, total)."""

    def __init__(self):
        self.calls = []

    def __call__(self, stage, done, total):
        self.calls.append((stage, done, total))

    def check(self, stage, total):
        """One stage, done rising from 0 to `total` pairs in several steps."""
        assert {c[0] for c in self.calls} == {stage}
        assert {c[2] for c in self.calls} == {total}
        done = [c[1] for c in self.calls]
        assert done[0] == 0 and done[-1] == total and done == sorted(done) and len(done) > 2


def test_constants_report_every_pair_and_stay_the_same(capsys):
    progress = Recorder()
    c = estimate_constants(MODEL, FAST, progress=progress)
    progress.check("estimating constants", c.contexts * c.states)
    assert c.pairs == c.contexts * c.states
    assert c.values == estimate_constants(MODEL, FAST).values  # bit-identical
    assert capsys.readouterr() == ("", "")   # the design code prints nothing


def test_q_check_reports_every_pair_and_stays_the_same(capsys):
    d = design_gains(estimate_constants(MODEL, FAST), MODEL.b)
    progress = Recorder()
    q = check_q(MODEL, d, FAST, progress)
    progress.check("Q check", q.pairs)
    assert q == check_q(MODEL, d, FAST)
    assert capsys.readouterr() == ("", "")


def test_best_q_reports_the_pairs_of_all_its_checks_as_one_stage():
    d = design_gains(estimate_constants(MODEL, FAST), MODEL.b)
    per_check = check_q(MODEL, d, FAST).pairs
    progress = Recorder()
    best = best_q_for_gains(MODEL, d.k1, d.k2, FAST, grid=3, progress=progress)
    progress.check("Q check of k1 = %g, k2 = %g over 3 values of p2" % (d.k1, d.k2), 3 * per_check)
    assert best == best_q_for_gains(MODEL, d.k1, d.k2, FAST, grid=3)


def test_bisection_reports_its_evaluations_as_one_stage():
    def make(u):
        return academic_model(AcademicPlant(gbar=u), n_t=1)

    per = estimate_constants(make(0.0), FAST, FEASIBILITY_TERMS).pairs
    progress = Recorder()
    g = bisect_feasible(make, 0.0, 0.99, FAST, tol=1e-2, progress=progress)
    # lo, hi, then halvings of 0.99 down to <= 1e-2: 7 of them
    evaluations = 2 + math.ceil(math.log2(0.99 / 1e-2))
    assert evaluations == 9
    progress.check("bisecting (eq:FeasibCond)", evaluations * per)
    assert g == bisect_feasible(make, 0.0, 0.99, FAST, tol=1e-2)
