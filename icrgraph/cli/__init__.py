"""The ``icrgraph`` command line.

One module for each group of commands (files, centres, robots, plan), each declaring its own
options; :func:`main` builds the parser of the command asked for only, so that ``--help`` and
the light commands never import numpy.
"""

from icrgraph.cli._main import build_parser as build_parser
from icrgraph.cli._main import main as main
