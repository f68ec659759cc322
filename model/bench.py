"""`python -m model.bench`: the command line of `model.cli.bench` under its usual name."""
import sys

from model.cli.bench import main

if __name__ == "__main__":
    sys.exit(main())
