"""The docstring habit (issue 19): a function or method of two or more
parameters has a numpydoc Parameters section naming each parameter at the
start of its own line (`name : ...`, or `a, b : ...` for a group), not
run-on prose. SCOPE lists the directories (and files) held to it so far;
the rest of the package is added to it as it is converted. PENDING lists
files inside SCOPE left out until they are converted (none at present)."""
import ast
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent

SCOPE = ["mgsta_cosim/cosim", "mgsta_cosim/equations", "mgsta_cosim/fmus", "fmu_sources",
         "mgsta_cosim/study", "mgsta_cosim/campaign", "mgsta_cosim/cli", "mgsta_cosim/design",
         "mgsta_cosim/__init__.py"]

# Files of SCOPE not yet converted (e.g. one being rewritten in another
# change), each removed from this list once it follows the habit; none now.
PENDING = []

ENTRY = re.compile(r"^\s*([A-Za-z_]\w*(?:\s*,\s*[A-Za-z_]\w*)*)\s*:")


def parameters(function: ast.FunctionDef | ast.AsyncFunctionDef, method: bool) -> list[str]:
    """The parameters a docstring has to name: positional and keyword ones,
    not self or cls (of a method), not *args or **kwargs."""
    args = function.args
    names = [a.arg for a in args.posonlyargs + args.args + args.kwonlyargs]
    if method and names and names[0] in ("self", "cls"):
        names = names[1:]
    return names


def documented(docstring: str) -> set[str]:
    """The names a docstring's Parameters section gives a line of their own."""
    lines = docstring.expandtabs().splitlines()
    names: set[str] = set()
    inside = False
    for i, line in enumerate(lines):
        underline = i + 1 < len(lines) and set(lines[i + 1].strip()) == {"-"}
        if underline and line.strip():
            inside = line.strip() == "Parameters"
            continue
        if inside and (match := ENTRY.match(line)):
            names.update(name.strip() for name in match.group(1).split(","))
    return names


def violations(source: str, filename: str = "<source>") -> list[str]:
    """`file:line name(missing, ...)` for every function of two or more
    parameters whose docstring does not name each on its own line (dunders
    but __init__ are left out; __init__ may be documented in its class)."""
    found = []

    def visit(node: ast.AST, prefix: str, cls: ast.ClassDef | None) -> None:
        for child in ast.iter_child_nodes(node):
            if isinstance(child, ast.ClassDef):
                visit(child, f"{prefix}{child.name}.", child)
            elif isinstance(child, (ast.FunctionDef, ast.AsyncFunctionDef)):
                name = child.name
                dunder = name.startswith("__") and name.endswith("__")
                names = parameters(child, cls is not None)
                if len(names) >= 2 and (not dunder or name == "__init__"):
                    doc = ast.get_docstring(child) or ""
                    if name == "__init__" and cls is not None:
                        doc += "\n\n" + (ast.get_docstring(cls) or "")
                    missing = [n for n in names if n not in documented(doc)]
                    if missing:
                        found.append(f"{filename}:{child.lineno} {prefix}{name}"
                                     f"({', '.join(missing)})")
                visit(child, f"{prefix}{name}.", None)
            else:
                visit(child, prefix, cls)

    visit(ast.parse(source), "", None)
    return found


def files() -> list[Path]:
    """The .py files of SCOPE (a directory: every one under it), but PENDING."""
    found = set()
    for entry in SCOPE:
        path = ROOT / entry
        found.update(path.rglob("*.py") if path.is_dir() else [path])
    return sorted(p for p in found if p.relative_to(ROOT).as_posix() not in PENDING)


@pytest.mark.parametrize("path", files(), ids=lambda p: str(p.relative_to(ROOT)))
def test_parameters_one_line_each(path):
    found = violations(path.read_text(), str(path.relative_to(ROOT)))
    assert not found, "\n".join(found)


def test_scope_exists():
    for entry in SCOPE:
        path = ROOT / entry
        assert path.is_dir() or (path.suffix == ".py" and path.is_file()), entry


def test_pending_files_exist_in_scope():
    """A PENDING entry is a file inside SCOPE (a stale one, renamed or gone, fails)."""
    for name in PENDING:
        path = ROOT / name
        assert path.is_file(), name
        assert any(name == entry or name.startswith(entry.rstrip("/") + "/") for entry in SCOPE), name


RUN_ON = '''
def step(x, h, u):
    """One Euler step: x is the state, h the step in s and u the voltages."""

def good(x, h, u):
    """One Euler step.

    Parameters
    ----------
    x : the state
    h, u : the step, s; the voltages, V
    """

class Plant:
    """A plant.

    Parameters
    ----------
    mass : kg
    """
    def __init__(self, mass, drag):
        pass

    def one(self, a):
        """Trivial: one parameter."""

    def __call__(self, a, b):
        pass

    def _rate(self, a, b, *args, **kwargs):
        """Rate.

        Parameters
        ----------
        a : one
        b : two

        Returns
        -------
        c : not a parameter
        """

def names_in_returns(a, b):
    """Sum.

    Parameters
    ----------
    a : one

    Returns
    -------
    b : not where it counts
    """
'''


def test_check_reports_run_on_docstrings():
    found = violations(RUN_ON)
    assert all(v.startswith("<source>:") for v in found)
    assert [v.split(" ", 1)[1] for v in found] == [
        "step(x, h, u)",             # run-on prose
        "Plant.__init__(drag)",      # the class's Parameters misses one
        "names_in_returns(b)",       # named, but under Returns
    ]
    assert found[0].startswith("<source>:2 ")
