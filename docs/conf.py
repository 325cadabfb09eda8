"""Sphinx configuration of icrgraph's documentation site.

Build it with ``sphinx-build -W -b html docs build/site`` (the README's command); the site is
not committed. The Markdown pages are read by myst-parser, the API reference is generated
by autosummary from the numpydoc docstrings, and the gallery is made by sphinx-gallery,
which runs every script in ``docs/examples`` and keeps its figures.
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
os.environ.setdefault("ICRGRAPH_QUIET", "1")

import icrgraph

project = "icrgraph"
author = "the icrgraph developers"
copyright = "2026, the icrgraph developers"
release = icrgraph.__version__
version = release

extensions = [
    "myst_parser",
    "sphinx.ext.autodoc",
    "sphinx.ext.autosummary",
    "numpydoc",
    "sphinx_gallery.gen_gallery",
]
source_suffix = {".rst": "restructuredtext", ".md": "markdown"}
root_doc = "index"
exclude_patterns = ["_build", "gallery/*.ipynb", "gallery/*.py", "gallery/*.zip",
                    "gallery/*.md5", "gallery/*.json", "examples/README.txt"]
myst_heading_anchors = 3
autosummary_generate = True
autosummary_imported_members = False
autodoc_default_options = {"members": True, "inherited-members": False}
numpydoc_show_class_members = False
numpydoc_class_members_toctree = False
numpydoc_validation_checks: set[str] = set()
numpydoc_xref_param_type = False
sphinx_gallery_conf = {
    "examples_dirs": "examples",
    "gallery_dirs": "gallery",
    "filename_pattern": r"/plot_",
    "download_all_examples": False,
    "remove_config_comments": True,
    "within_subsection_order": "FileNameSortKey",
    "show_memory": False,
    "show_signature": False,
}
html_theme = "alabaster"
html_static_path: list[str] = []
html_title = f"icrgraph {release}"
suppress_warnings = ["myst.header"]
