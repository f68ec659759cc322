"""`python -m model.bench`: the command line of `model.report.bench` under its usual name."""
import sys

from model.report.bench import main

if __name__ == "__main__":
    sys.exit(main())
