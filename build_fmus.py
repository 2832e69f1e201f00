"""Build every FMU of the project into models/ (same as `mgsta-cosim build`)."""
import sys

from mgsta_cosim.cli import main

if __name__ == "__main__":
    sys.exit(main(["build", *sys.argv[1:]]))
