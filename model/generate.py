"""`python -m model.generate`: the command line of `model.synthesis.studio` under its usual name."""
import sys

from model.synthesis.studio import main

if __name__ == "__main__":
    sys.exit(main())
