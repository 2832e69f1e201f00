"""The package's layout is its architecture: the engine (`cosim`) imports
nothing of the robot, the study, the FMU build or the design tool; no
import cycle; no import of the package hidden inside a function."""
import ast
from pathlib import Path

import mgsta_cosim

PACKAGE = Path(mgsta_cosim.__file__).parent


def module_name(path: Path) -> str:
    parts = path.relative_to(PACKAGE.parent).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def imports(path: Path):
    """(module imported, at top level?) for every import of the package in `path`."""
    name = module_name(path)
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    tree = ast.parse(path.read_text())
    top = set(map(id, tree.body))
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")
                base = base[:len(base) - node.level + 1]
                target = ".".join(base + ([node.module] if node.module else []))
            else:
                target = node.module or ""
            targets = [target] + [f"{target}.{a.name}" for a in node.names]
        elif isinstance(node, ast.Import):
            targets = [a.name for a in node.names]
        else:
            continue
        for target in targets:
            if target.startswith("mgsta_cosim"):
                yield target, id(node) in top


def graph() -> dict:
    """module -> modules of the package it imports (top level or not)."""
    files = [p for p in PACKAGE.rglob("*.py") if "sources" not in p.relative_to(PACKAGE).parts]
    names = {module_name(p) for p in files}
    edges = {}
    for path in files:
        edges[module_name(path)] = {t for t, _ in imports(path) if t in names}
    return edges


def test_engine_imports_nothing_of_the_rest():
    for module, targets in graph().items():
        if module.startswith("mgsta_cosim.cosim"):
            outside = {t for t in targets if not t.startswith("mgsta_cosim.cosim")}
            assert not outside, f"{module} imports {sorted(outside)}"


def test_no_import_cycle():
    edges = graph()
    state = {}

    def visit(node, path):
        state[node] = "open"
        for nxt in sorted(edges.get(node, ())):
            if nxt == node or nxt not in edges:
                continue
            # a package importing its own submodules is no cycle
            if state.get(nxt) == "open" and not node.startswith(nxt + "."):
                raise AssertionError(" -> ".join(path + [nxt]))
            if nxt not in state:
                visit(nxt, path + [nxt])
        state[node] = "done"

    for node in sorted(edges):
        if node not in state:
            visit(node, [node])


def test_no_package_import_inside_a_function():
    hidden = [f"{module_name(p)} imports {t}" for p in PACKAGE.rglob("*.py")
              if "sources" not in p.relative_to(PACKAGE).parts
              for t, at_top in imports(p) if not at_top]
    assert not hidden, hidden
