"""`python -m model.train`: the command line of `model.training.loop` under its usual name."""
import sys

from model.training.loop import main

if __name__ == "__main__":
    sys.exit(main())
