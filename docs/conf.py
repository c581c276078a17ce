"""Sphinx configuration of the crosswind documentation (``make docs``).

Pages are MyST Markdown; the tutorials and every page that shows a command are MyST notebooks (``file_format:
mystnb``) executed on every build, so a failing cell fails the build and no sample output can go stale.
"""

import os
import sys
from pathlib import Path

DOCS = Path(__file__).resolve().parent
sys.path.insert(0, str(DOCS / "_tools"))  # docs_tools: the helpers the executed pages import
# ... and the notebooks' kernels, which run in their own processes (and in temporary folders)
os.environ["PYTHONPATH"] = os.pathsep.join(filter(None, [str(DOCS / "_tools"), os.environ.get("PYTHONPATH")]))

project = "crosswind"
author = "the crosswind authors"
copyright = "2026, the crosswind authors"
try:
    from importlib.metadata import version as _version

    release = _version("crosswind")
except Exception:  # pragma: no cover - building without the package installed fails later anyway
    release = "unknown"

extensions = ["myst_nb", "sphinx.ext.autodoc", "sphinx.ext.napoleon", "sphinx.ext.mathjax", "sphinx.ext.viewcode"]
exclude_patterns = ["_build", "Thumbs.db", ".DS_Store", "**/.ipynb_checkpoints", "_tools"]
source_suffix = {".md": "myst-nb", ".rst": "restructuredtext"}

myst_enable_extensions = ["dollarmath", "amsmath", "colon_fence", "deflist"]
myst_heading_anchors = 3

# every notebook runs on every build (no cache: a changed model must change the pages), in its own temporary folder
nb_execution_mode = os.environ.get("CROSSWIND_DOCS_EXECUTION", "force")
nb_execution_in_temp = True
nb_execution_timeout = 900
nb_execution_raise_on_error = True
nb_execution_show_tb = True
nb_merge_streams = True
nb_render_markdown_format = "myst"

autodoc_typehints = "description"
autodoc_member_order = "bysource"
autodoc_default_options = {"members": False}

html_theme = "pydata_sphinx_theme"
html_title = f"crosswind {release}"
html_static_path = ["_static"]
html_theme_options = {"navigation_depth": 2, "show_toc_level": 2, "navbar_align": "left"}
html_last_updated_fmt = None
