"""Sphinx configuration of the rq4-verify documentation.

Sphinx with numpydoc, because the docstrings are numpydoc (STYLE.md, convention 3) and the
anchors of the field (python-control, scipy, pvlib) build their references this way; MyST reads
the Markdown pages (the README's moved sections, ``architecture.md``, ``data-file.md``), and
sphinx-argparse generates the command-line reference from the parser itself
(``rq4verify.compare.cli.build_parser``). The API reference is generated from the same list of
public names the docstring test reads (``tests/public_api.py``).

Build (``.ci/run`` does it, warnings as errors, then the doctests)::

    .venv/bin/python -m sphinx -W --keep-going -b html docs docs/_build/html
    .venv/bin/python -m sphinx -W --keep-going -b doctest docs docs/_build/doctest
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

DOCS = Path(__file__).resolve().parent
ROOT = DOCS.parent
sys.path.insert(0, str(ROOT / "tests"))      # public_api.py: the definition of a public name
sys.path.insert(0, str(DOCS))                # _ext/
os.environ.setdefault("MPLBACKEND", "Agg")

import rq4verify  # noqa: E402

project = "rq4-verify"
author = "the rq4-verify developers"
copyright = "the rq4-verify developers, MIT licence"
release = rq4verify.__version__
version = ".".join(release.split(".")[:2])

extensions = [
    "myst_parser",
    "sphinx.ext.autodoc",
    "sphinx.ext.doctest",
    "sphinx.ext.mathjax",
    "numpydoc",
    "sphinxarg.ext",
    "_ext.api_pages",
    "_ext.plain_bars",
]

source_suffix = {".rst": "restructuredtext", ".md": "markdown"}
root_doc = "index"
exclude_patterns = ["_build", "Thumbs.db", ".DS_Store", "api/generated/README.md"]

# --- MyST: GitHub-style anchors for the moved README sections ---------------------------------
myst_heading_anchors = 4
myst_enable_extensions = ["dollarmath"]

# --- autodoc and numpydoc ---------------------------------------------------------------------
autodoc_member_order = "bysource"
autodoc_typehints = "none"               # the types are in the numpydoc sections
autodoc_default_options = {"undoc-members": False}
numpydoc_show_class_members = False      # the API pages list the public methods themselves
numpydoc_class_members_toctree = False
numpydoc_xref_param_type = False
# numpydoc checks the same sections the test does (tests/test_docstrings.py), on every object the
# API pages document: a missing or unknown parameter, or a missing Returns, is a warning (-W: an error)
numpydoc_validation_checks = {"PR01", "PR02", "RT01"}

# --- doctest: every ``>>>`` of the pages and of the documented docstrings -----------------------
doctest_global_setup = """
import os
os.environ.setdefault("MPLBACKEND", "Agg")
import rq4verify as rq
"""

# --- HTML -------------------------------------------------------------------------------------
html_theme = "alabaster"
html_title = f"rq4-verify {release}"
html_theme_options = {"description": "JSBSim-backed verification of aircraft linear models",
                      "fixed_sidebar": True}
