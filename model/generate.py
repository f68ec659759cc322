"""`python -m model.generate`: the command line of `model.cli.generate` under its usual name."""
import sys

from model.cli.generate import main

if __name__ == "__main__":
    sys.exit(main())
