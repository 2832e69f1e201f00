"""MGSTA robot study as an FMI 2.0 co-simulation, on a generic engine.

    from mgsta_cosim import simulate_system
    result = simulate_system("models/ClosedLoop.ssp", stop_time=10, step=1e-3)

Packages: `cosim` (the generic FMI 2.0 co-simulation engine), `equations`
(the pure equations), `fmus` (building the FMUs), `study` (the paper's
closed loop, metrics, figures), `design` (gain design); `cli` on top.
"""
from .cosim.lazy import exports

__all__, __getattr__ = exports(__name__, {
    "cosim": ["ALGORITHMS", "Component", "Connection", "CoSimulationError", "GaussSeidel",
              "InputTable", "Interrupted", "Jacobi", "RunOptions", "StoppedEarly", "System",
              "open_ssp", "read_csv", "read_ssp", "simulate", "simulate_system", "write_csv",
              "write_ssp"],
})
