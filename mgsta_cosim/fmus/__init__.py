"""Building the project's FMUs: the pythonfmu FMUs (`pythonfmu_build`),
their native C twins (`native_build`), the C toolchain (`toolchain`), and
their names (`catalog`), what a models folder was built from (`stamp`);
`build_all` builds them all. The sources are in
fmu_sources/ (the package `mgsta_cosim.fmus.sources`)."""
from ..cosim.lazy import exports

__all__, __getattr__ = exports(__name__, {
    "build": ["build_all"],
    "catalog": ["CONTROLLER", "CONTROLLER_FMI3", "CONTROLLER_NATIVE", "FMI3_FMUS", "NATIVE_FMUS",
                "PYTHON_FMUS", "REFERENCE", "REFERENCE_FMI3",
                "REFERENCE_NATIVE", "ROBOT", "ROBOT_FMI3", "ROBOT_NATIVE"],
    "toolchain": ["BuildError"],
})
