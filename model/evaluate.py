"""`python -m model.evaluate`: the command line of `model.cli.evaluate` under its usual name."""
import sys

from model.cli.evaluate import main

if __name__ == "__main__":
    sys.exit(main())
