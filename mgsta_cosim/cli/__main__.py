"""`python -m mgsta_cosim.cli ...`: the same as `mgsta-cosim ...`."""
import sys

from . import main

__all__: list[str] = []

if __name__ == "__main__":
    sys.exit(main())
