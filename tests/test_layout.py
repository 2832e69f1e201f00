"""The package's layout is its architecture. Each rule is a function of a
package folder that returns what breaks it, empty when it holds:

- `engine_imports_outside`: the engine (`cosim`) imports nothing of the
  rest of the package;
- `import_cycles`: no import cycle;
- `hidden_imports`: no import of the package hidden inside a function;
- `terminal_uses`: only `cli/` faces a terminal (no argparse, print,
  tqdm, sys.stderr/sys.stdout or isatty elsewhere);
- `loose_root_modules`: no module at the package root but `__init__.py`;
- `design_imports_of_cli`: the design imports nothing of the command line.

Each is checked on the package, and on a copy of it with one violation
injected, which the rule must report and nothing else."""
import ast
import shutil
from functools import lru_cache
from pathlib import Path

import pytest

import mgsta_cosim

PACKAGE = Path(mgsta_cosim.__file__).parent

TERMINAL_MODULES = {"argparse", "tqdm"}
"""Libraries only the command line imports."""
TERMINAL_STREAMS = {"stderr", "stdout"}
"""Attributes of sys only the command line touches."""


@lru_cache(maxsize=None)
def _nodes(text: str) -> tuple[list[ast.AST], set[int]]:
    """(every node of module source `text`, the ids of its top-level
    statements); kept, so that a copy of the package parses once."""
    tree = ast.parse(text)
    return list(ast.walk(tree)), set(map(id, tree.body))


def modules(root: Path) -> dict[str, Path]:
    """Module name -> file of every module of the package in folder `root`
    (the FMU sources shipped inside an installed package excluded)."""
    found = {}
    for path in sorted(root.rglob("*.py")):
        if "sources" in path.relative_to(root).parts:
            continue
        parts = path.relative_to(root.parent).with_suffix("").parts
        found[".".join(parts[:-1] if parts[-1] == "__init__" else parts)] = path
    return found


def imports(name: str, path: Path, names) -> list[tuple[str, bool]]:
    """(module of the package imported, at top level?) for every import of
    the package in module `name` at `path`; `names`: the package's module
    names (`from X import a` is X.a when that is a module, else X)."""
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    top_name = name.split(".")[0]
    nodes, top = _nodes(path.read_text())
    found = []
    for node in nodes:
        if isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")
                base = base[:len(base) - node.level + 1]
                target = ".".join(base + ([node.module] if node.module else []))
            else:
                target = node.module or ""
            targets = [f"{target}.{a.name}" if f"{target}.{a.name}" in names else target
                       for a in node.names]
        elif isinstance(node, ast.Import):
            targets = [a.name for a in node.names]
        else:
            continue
        found += [(t, id(node) in top) for t in dict.fromkeys(targets)
                  if t.split(".")[0] == top_name and t in names]
    return found


def graph(root: Path) -> dict[str, set[str]]:
    """Module -> modules of the package it imports (top level or not), for
    the package in folder `root`."""
    found = modules(root)
    return {name: {t for t, _ in imports(name, path, found)} for name, path in found.items()}


def engine_imports_outside(root: Path) -> list[str]:
    """"M imports T" for every import by the engine (ROOT.cosim) of a module
    of the package outside it."""
    engine = f"{root.name}.cosim"
    return [f"{module} imports {target}" for module, targets in graph(root).items()
            if module == engine or module.startswith(engine + ".")
            for target in sorted(targets) if not (target == engine or target.startswith(engine + "."))]


def import_cycles(root: Path) -> list[str]:
    """Every import cycle of the package in `root`, as its modules "A <-> B"
    (sorted); a package importing its own submodules is no cycle."""
    edges = {m: {t for t in ts if t != m and not m.startswith(t + ".")}
             for m, ts in graph(root).items()}
    index, low, stack, on_stack, cycles = {}, {}, [], set(), []

    def visit(v):   # Tarjan's strongly connected components
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in sorted(edges[v]):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = []
            while not component or component[-1] != v:
                component.append(stack.pop())
                on_stack.discard(component[-1])
            if len(component) > 1:
                cycles.append(" <-> ".join(sorted(component)))

    for v in sorted(edges):
        if v not in index:
            visit(v)
    return sorted(cycles)


def hidden_imports(root: Path) -> list[str]:
    """"M imports T" for every import of the package not at the top level of
    its module (inside a function, a class, a branch)."""
    found = modules(root)
    return [f"{name} imports {target}" for name, path in found.items()
            for target, at_top in imports(name, path, found) if not at_top]


def terminal_uses(root: Path) -> list[str]:
    """"M:LINE: what" for every use, outside ROOT/cli/, of what faces a
    terminal: an import of argparse or tqdm, a call of print,
    sys.stderr/sys.stdout (or imported from sys), an isatty."""
    cli = f"{root.name}.cli"
    found = []
    for name, path in modules(root).items():
        if name == cli or name.startswith(cli + "."):
            continue
        for node in _nodes(path.read_text())[0]:
            what = None
            if isinstance(node, ast.Import):
                used = [a.name for a in node.names if a.name.split(".")[0] in TERMINAL_MODULES]
                what = used and f"import {used[0]}"
            elif isinstance(node, ast.ImportFrom) and not node.level and node.module:
                if node.module.split(".")[0] in TERMINAL_MODULES:
                    what = f"import {node.module}"
                elif node.module == "sys":
                    used = [a.name for a in node.names if a.name in TERMINAL_STREAMS | {"*"}]
                    what = used and f"sys.{used[0]}"
            elif isinstance(node, ast.Call) and isinstance(node.func, ast.Name):
                what = node.func.id == "print" and "print"
            elif isinstance(node, ast.Attribute):
                if node.attr == "isatty":
                    what = "isatty"
                elif (node.attr in TERMINAL_STREAMS and isinstance(node.value, ast.Name)
                      and node.value.id == "sys"):
                    what = f"sys.{node.attr}"
            if what:
                found.append(f"{name}:{node.lineno}: {what}")
    return found


def loose_root_modules(root: Path) -> list[str]:
    """The modules at the top of the package folder `root` but __init__.py."""
    return sorted(p.name for p in root.glob("*.py") if p.name != "__init__.py")


def design_imports_of_cli(root: Path) -> list[str]:
    """"M imports T" for every import by ROOT.design of ROOT.cli."""
    design, cli = f"{root.name}.design", f"{root.name}.cli"
    return [f"{module} imports {target}" for module, targets in graph(root).items()
            if module == design or module.startswith(design + ".")
            for target in sorted(targets) if target == cli or target.startswith(cli + ".")]


RULES = [engine_imports_outside, import_cycles, hidden_imports, terminal_uses,
         loose_root_modules, design_imports_of_cli]


@pytest.mark.parametrize("rule", RULES, ids=lambda rule: rule.__name__)
def test_the_package_keeps_the_rule(rule):
    assert rule(PACKAGE) == []


@pytest.fixture
def copy(tmp_path) -> Path:
    """A copy of the package (its sources only) in tmp_path; returns its folder."""
    root = tmp_path / PACKAGE.name
    shutil.copytree(PACKAGE, root, ignore=shutil.ignore_patterns("__pycache__", "*.pyc"))
    return root


def inject(root: Path, module: str, code: str) -> int:
    """Append `code` to the file `module` (a path under `root`); returns the
    line number its last line gets."""
    path = root / module
    text = path.read_text() + "\n" + code
    path.write_text(text)
    return text.count("\n") + 1 - text.endswith("\n")


def clean(root: Path, but) -> None:
    """Every rule other than `but` still holds on the package in `root`."""
    for rule in RULES:
        if rule is not but:
            assert rule(root) == [], rule.__name__


def test_engine_importing_the_study_is_reported(copy):
    inject(copy, "cosim/clock.py", "from ..study import metrics\n")
    assert engine_imports_outside(copy) == ["mgsta_cosim.cosim.clock imports mgsta_cosim.study.metrics"]


def test_a_cycle_is_reported(copy):
    # robot.py imports nothing of the package and mgsta.py imports it
    inject(copy, "equations/robot.py", "from .mgsta import ControllerParameters\n")
    assert import_cycles(copy) == ["mgsta_cosim.equations.mgsta <-> mgsta_cosim.equations.robot"]


def test_an_import_inside_a_function_is_reported(copy):
    inject(copy, "design/kappa.py", "def late():\n    from ..equations import reference\n")
    assert hidden_imports(copy) == ["mgsta_cosim.design.kappa imports mgsta_cosim.equations.reference"]
    clean(copy, but=hidden_imports)


@pytest.mark.parametrize("code, what", [
    ("def shout():\n    print('x')\n", "print"),
    ("import argparse\n", "import argparse"),
    ("from tqdm import tqdm\n", "import tqdm"),
    ("import sys\nERR = sys.stderr\n", "sys.stderr"),
    ("from sys import stdout\n", "sys.stdout"),
    ("def on_terminal(stream):\n    return stream.isatty()\n", "isatty")])
def test_a_terminal_use_outside_cli_is_reported(copy, code, what):
    line = inject(copy, "design/bounds.py", code)
    assert terminal_uses(copy) == [f"mgsta_cosim.design.bounds:{line}: {what}"]
    clean(copy, but=terminal_uses)


def test_the_same_uses_inside_cli_are_allowed(copy):
    inject(copy, "cli/build.py", "import tqdm\nfrom sys import stdout\nprint(stdout.isatty())\n")
    assert terminal_uses(copy) == []


def test_a_loose_root_module_is_reported(copy):
    (copy / "helpers.py").write_text('"""A module at the root."""\n')
    assert loose_root_modules(copy) == ["helpers.py"]
    clean(copy, but=loose_root_modules)


def test_design_importing_cli_is_reported(copy):
    inject(copy, "design/kappa.py", "from ..cli import argtypes\n")
    assert design_imports_of_cli(copy) == ["mgsta_cosim.design.kappa imports mgsta_cosim.cli.argtypes"]
