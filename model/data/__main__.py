"""`python -m model.data`: the corpus command line (build, stats, export-svg)."""
import sys

from model.cli.data import main

sys.exit(main())
