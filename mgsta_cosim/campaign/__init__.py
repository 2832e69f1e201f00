"""Robustness campaigns: the closed loop over many sampled plants; and
campaigns over any SSP system with metrics of their own.

`spec`: the TOML campaign spec and its checks; `expressions`: a system
campaign's metrics and pass condition; `events`: timed events whose
times and values are sampled; `sampling`: distributions
and the sampling methods (Latin hypercube, random, grid); `runner`: the
runs on local processes or Dask; `results`: runs.csv, summary.txt, the
figures; `region`: the region of attraction over sampled initial states;
`driver`: `campaign`, from the spec to the results.
"""
from ..cosim.lazy import exports

__all__, __getattr__ = exports(__name__, {
    "driver": ["BAD", "WORST", "campaign", "sampled_values"],
    "sampling": ["METHODS", "Distribution", "run_seed", "unit_points"],
    "spec": ["MAX_RUNS", "METRICS", "Spec", "SpecError", "load_spec", "parse_spec"],
})
