"""Robustness campaigns: the closed loop over many sampled plants.

`spec`: the TOML campaign spec and its checks; `sampling`: distributions
and the sampling methods (Latin hypercube, random, grid); `runner`: the
runs on local processes or Dask; `results`: runs.csv, summary.txt, the
figures; `driver`: `campaign`, from the spec to the results.
"""
from .driver import WORST, campaign, sampled_values
from .sampling import METHODS, Distribution, run_seed, unit_points
from .spec import METRICS, Spec, SpecError, load_spec, parse_spec

__all__ = ["WORST", "campaign", "sampled_values", "METHODS", "Distribution", "run_seed",
           "unit_points", "METRICS", "Spec", "SpecError", "load_spec", "parse_spec"]
