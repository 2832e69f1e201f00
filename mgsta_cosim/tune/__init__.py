"""Robust tuning (`mgsta-cosim tune`): search the controller's design for
the best worst case over a campaign's box, judged on held-out plants.

`spec`: the TOML tuning spec and its checks; `objective`: a candidate's
campaign rows as statistics, its objective and constraint penalty;
`optimiser`: the search (SciPy's differential evolution, cached,
resumable); `report`: trials.csv, the held-out table, the Pareto front,
the figures, design.json; `driver`: `tune`, from the spec to the files.
"""
from ..cosim.lazy import exports

__all__, __getattr__ = exports(__name__, {
    "driver": ["TuneResult", "tune"],
    "optimiser": ["Trial", "search"],
    "report": ["FILES", "HOLDOUT"],
    "spec": ["TuneSpec", "TuneSpecError", "Variable", "load_tune_spec", "parse_tune_spec"],
})
