"""Lazy package exports (PEP 562): a package's names and submodules are
imported when first used, so importing the package itself costs nothing."""
from __future__ import annotations

import importlib
from typing import Callable

__all__ = ["exports"]


def exports(package: str, names: dict[str, list[str]]) -> tuple[list[str], Callable]:
    """(`__all__`, `__getattr__`) of a package whose names are imported on first use.

    Any submodule is an attribute too, each imported on first use.

    Parameters
    ----------
    package : the package's name
    names : each submodule -> the names it exports
    """
    where = {name: module for module, listed in names.items() for name in listed}

    def __getattr__(name: str):
        module = where.get(name, name)
        full = f"{package}.{module}"
        if not name.startswith("_"):  # dunders probed by tools are no submodules
            try:
                found = importlib.import_module(full)
            except ModuleNotFoundError as exc:
                if exc.name != full:
                    raise
            else:
                return found if module == name else getattr(found, name)
        raise AttributeError(f"module {package!r} has no attribute {name!r}")

    return list(where), __getattr__
