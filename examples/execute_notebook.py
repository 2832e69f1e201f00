"""Re-execute examples/paper_study.ipynb in place, so that the outputs
stored in it (what GitHub shows) are those of the current code:

    python examples/execute_notebook.py

It runs in examples/ with the FMUs of ../models (or $MGSTA_COSIM_MODELS),
building any that is missing, and records no timing metadata, so that a
re-run changes only what the results change. tests/test_examples.py
checks that the stored outputs are not stale.
"""
from pathlib import Path

import nbformat
from nbclient import NotebookClient

NOTEBOOK = Path(__file__).resolve().with_name("paper_study.ipynb")


def main() -> None:
    """Execute NOTEBOOK in its folder and write it back with its outputs."""
    notebook = nbformat.read(NOTEBOOK, as_version=4)
    NotebookClient(notebook, timeout=600, kernel_name="python3", record_timing=False,
                   resources={"metadata": {"path": str(NOTEBOOK.parent)}}).execute()
    nbformat.write(notebook, NOTEBOOK)


if __name__ == "__main__":
    main()
