"""The public API: the root one-call names, `__all__` in every module, and
every public function's parameters named in its docstring."""
import importlib
import inspect
import pkgutil
import re

import pytest

import mgsta_cosim

ROOT_NAMES = ["simulate_system", "simulate", "Component", "Connection", "System", "read_ssp",
              "write_ssp", "CoSimulationError", "InputTable", "read_csv"]


def modules():
    """Every module of the package (the FMU sources are no Python API)."""
    found = []
    for info in pkgutil.walk_packages(mgsta_cosim.__path__, "mgsta_cosim."):
        if not info.name.startswith("mgsta_cosim.fmus.sources"):
            found.append(importlib.import_module(info.name))
    return found


def public_functions(module):
    """(qualified name, function, docstring) of every public function and
    method the module exports in __all__ (methods: those its classes
    define; for __init__ the class's docstring counts too)."""
    for name in getattr(module, "__all__", []):
        obj = getattr(module, name)
        if getattr(obj, "__module__", None) != module.__name__:
            continue  # re-exported: checked where it is defined
        if inspect.isfunction(obj):
            yield name, obj, inspect.getdoc(obj) or ""
        elif inspect.isclass(obj):
            for attr, member in vars(obj).items():
                if inspect.isfunction(member) and (not attr.startswith("_") or attr == "__init__"):
                    doc = inspect.getdoc(member) or ""
                    if attr == "__init__":  # the class's docstring may name them
                        doc += "\n" + (inspect.getdoc(obj) or "")
                    yield f"{name}.{attr}", member, doc


def test_root_api():
    for name in ROOT_NAMES:
        assert name in mgsta_cosim.__all__ and hasattr(mgsta_cosim, name), name
    assert mgsta_cosim.simulate_system.__module__ == "mgsta_cosim.cosim.system"


@pytest.mark.parametrize("module", modules(), ids=lambda m: m.__name__)
def test_every_module_declares_all(module):
    assert isinstance(getattr(module, "__all__", None), list), f"{module.__name__} has no __all__"
    for name in module.__all__:
        assert hasattr(module, name), f"{module.__name__}.__all__ names missing {name}"


@pytest.mark.parametrize("module", modules(), ids=lambda m: m.__name__)
def test_public_functions_document_their_parameters(module):
    undocumented = []
    for name, function, doc in public_functions(module):
        if not doc.strip():
            undocumented.append(f"{name}: no docstring")
            continue
        words = set(re.findall(r"\w+", doc))
        for parameter in inspect.signature(function).parameters:
            if parameter in ("self", "cls"):
                continue
            if parameter not in words:
                undocumented.append(f"{name}({parameter})")
    assert not undocumented, f"{module.__name__}: " + ", ".join(undocumented)
