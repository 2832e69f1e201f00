"""The README and docs/*.md stay true to the repository: every relative
link reaches a file (and its #anchor a heading, GitHub style), the README
stays a front page (at most 200 lines), the cheap command examples of
their ```bash blocks run and exit 0, and every file path that
docs/architecture.md names in backticks exists."""
import re
import shlex
from pathlib import Path

import pytest

from mgsta_cosim.cli import main

ROOT = Path(__file__).resolve().parent.parent
README = ROOT / "README.md"
PAGES = [README, *sorted((ROOT / "docs").glob("*.md"))]
MAX_README_LINES = 200

FENCE = re.compile(r"^\s*(```|~~~)")
LINK = re.compile(r"!?\[(?:[^\[\]]|\[[^\]]*\])*\]\(\s*<?([^)\s>]+)>?(?:\s+\"[^\"]*\")?\s*\)")
CODE_SPAN = re.compile(r"(`+)(?:(?!\1).)+?\1")
HEADING = re.compile(r"^(#{1,6})\s+(.*?)\s*#*\s*$")
CHEAP = ("--help", "--version")
"""A command example runs in the test when it ends with one of these."""
PATH_PREFIXES = ("mgsta_cosim/", "tests/", "fmu_sources/", "docs/", "examples/", "benchmarks/",
                 "campaigns/")


def prose_lines(path: Path):
    """(line number, line) of `path` outside fenced code blocks."""
    fenced = False
    for number, line in enumerate(path.read_text(encoding="utf-8").splitlines(), 1):
        if FENCE.match(line):
            fenced = not fenced
            continue
        if not fenced:
            yield number, line


def code_blocks(path: Path, language: str):
    """The lines of each fenced block of `language` in `path`."""
    blocks, current = [], None
    for line in path.read_text(encoding="utf-8").splitlines():
        if FENCE.match(line):
            if current is None:
                current = [] if line.strip().strip("`~").strip() == language else False
            else:
                if current is not False:
                    blocks.append(current)
                current = None
        elif isinstance(current, list):
            current.append(line)
    return blocks


def slug(heading: str) -> str:
    """GitHub's anchor of a heading: link text kept, lower case, every
    character but letters, digits, '_', '-' and spaces dropped, spaces as '-'."""
    text = re.sub(r"!?\[([^\]]*)\]\([^)]*\)", r"\1", heading)
    text = re.sub(r"<[^>]+>", "", text).strip().lower()
    text = re.sub(r"[^\w\- ]", "", text)
    return text.replace(" ", "-")


def anchors(path: Path) -> set[str]:
    """The anchors of the headings of `path` (repeats get -1, -2, ...)."""
    seen, found = {}, set()
    for _, line in prose_lines(path):
        match = HEADING.match(line)
        if match:
            base = slug(match.group(2))
            n = seen.get(base, 0)
            seen[base] = n + 1
            found.add(base if n == 0 else f"{base}-{n}")
    return found


def links(path: Path):
    """(line number, target) of every link and image in the prose of `path`."""
    for number, line in prose_lines(path):
        for match in LINK.finditer(CODE_SPAN.sub("", line)):
            yield number, match.group(1)


def test_slug_is_github_style():
    assert slug("How a run ends (exit codes)") == "how-a-run-ends-exit-codes"
    assert slug("A run from a file (`--config`)") == "a-run-from-a-file---config"
    assert slug("4. Independent Q check and a factor in (DefQ)") == \
        "4-independent-q-check-and-a-factor-in-defq"
    assert slug("The FMUs' units and DefaultExperiment") == "the-fmus-units-and-defaultexperiment"


@pytest.mark.parametrize("page", PAGES, ids=lambda p: str(p.relative_to(ROOT)))
def test_every_relative_link_reaches_a_file_and_heading(page):
    broken = []
    for number, target in links(page):
        if re.match(r"^[a-z][a-z0-9+.-]*:", target):  # https:, mailto:, ...
            continue
        file_part, _, anchor = target.partition("#")
        file = (page.parent / file_part).resolve() if file_part else page
        if not file.exists():
            broken.append(f"{page.name}:{number}: {target} (no such file)")
        elif anchor and file.suffix == ".md" and anchor not in anchors(file):
            broken.append(f"{page.name}:{number}: {target} (no heading #{anchor} in {file.name})")
    assert not broken, "\n".join(broken)


def test_every_docs_page_is_linked_from_the_readme():
    linked = {(README.parent / target.partition("#")[0]).resolve()
              for _, target in links(README) if not target.startswith("#")}
    missing = [p.name for p in PAGES[1:] if p.resolve() not in linked]
    assert not missing, f"docs pages the README does not link: {missing}"


def test_the_readme_is_a_front_page():
    lines = README.read_text(encoding="utf-8").splitlines()
    assert len(lines) <= MAX_README_LINES, f"README.md has {len(lines)} lines"


def test_the_readme_keeps_the_commands_ci_runs():
    text = README.read_text(encoding="utf-8")
    assert 'pip install -e ".[test]" && pytest' in text  # .ci/run runs this command
    assert "pip install -e . && mgsta-cosim run" in text


def command_examples():
    """(page, argv) of each `mgsta-cosim` line of the ```bash blocks that
    ends with one of CHEAP (continuation lines joined, comments dropped)."""
    found = []
    for page in PAGES:
        for block in code_blocks(page, "bash"):
            text = "\n".join(block).replace("\\\n", " ")
            for line in text.splitlines():
                words = shlex.split(line, comments=True)
                if words[:1] == ["mgsta-cosim"] and words[-1] in CHEAP:
                    found.append((page.relative_to(ROOT), words[1:]))
    return found


COMMANDS = command_examples()


def test_the_readme_shows_cheap_examples():
    assert any(page == Path("README.md") for page, _ in COMMANDS)


@pytest.mark.parametrize("page, argv", COMMANDS, ids=[" ".join(["mgsta-cosim", *a])
                                                      for _, a in COMMANDS])
def test_cheap_command_examples_exit_0(page, argv, capsys, monkeypatch, tmp_path):
    monkeypatch.chdir(tmp_path)
    try:
        code = main(argv)
    except SystemExit as exc:  # --help and --version exit through argparse
        code = exc.code
    out, err = capsys.readouterr()
    assert code in (0, None), f"{page}: mgsta-cosim {' '.join(argv)} exited {code}: {err}"
    assert out.strip(), f"{page}: mgsta-cosim {' '.join(argv)} printed nothing"
    assert list(tmp_path.iterdir()) == [], "a cheap example wrote files"


def architecture_paths():
    """Every path in backticks in docs/architecture.md under a folder of
    the repository, without placeholders (<model>) or wildcards."""
    text = (ROOT / "docs" / "architecture.md").read_text(encoding="utf-8")
    paths = set()
    for span in re.findall(r"`([^`\n]+)`", text):
        if span.startswith(PATH_PREFIXES) and not re.search(r"[<>*\s(]", span):
            paths.add(span)
    return sorted(paths)


def test_architecture_names_paths_that_exist():
    paths = architecture_paths()
    assert len(paths) >= 20, paths
    missing = [p for p in paths if not (ROOT / p).exists()]
    assert not missing, f"docs/architecture.md names missing paths: {missing}"
