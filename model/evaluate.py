"""`python -m model.evaluate`: the command line of `model.report.evaluate` under its usual name."""
import sys

from model.report.evaluate import main

if __name__ == "__main__":
    sys.exit(main())
