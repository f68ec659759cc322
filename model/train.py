"""`python -m model.train`: the training command line (``model.cli.train``) under its usual name."""
import sys

from model.cli.train import main

if __name__ == "__main__":
    sys.exit(main())
