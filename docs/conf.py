"""Sphinx configuration of hybridgait's documentation site.

Built offline (no intersphinx, no downloads) with warnings as errors:
``sphinx-build -W --keep-going -b html docs docs/_build/html``. The gallery (``examples/``) is
executed by sphinx-gallery; the command-line and file-format pages are generated from the
argument parsers and the schemas by ``_ext/generated_pages.py``.
"""

import sys
from pathlib import Path

import hybridgait

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE / "_ext"))

project = "hybridgait"
author = "the hybridgait developers"
copyright = "2026, the hybridgait developers"
release = version = hybridgait.__version__

extensions = [
    "myst_parser",
    "sphinx.ext.autodoc",
    "sphinx.ext.napoleon",
    "sphinx.ext.viewcode",
    "sphinx_gallery.gen_gallery",
    "generated_pages",
]

source_suffix = {".rst": "restructuredtext", ".md": "markdown"}
exclude_patterns = ["_build", "auto_examples/*.ipynb", "auto_examples/*.py", "auto_examples/*.zip",
                    "auto_examples/*.md5", "auto_examples/*.codeobj.json"]
root_doc = "index"

myst_heading_anchors = 3

autodoc_member_order = "bysource"
autodoc_default_options = {"members": True, "undoc-members": True, "show-inheritance": True, "ignore-module-all": True}
napoleon_numpy_docstring = True
napoleon_google_docstring = False

sphinx_gallery_conf = {
    "examples_dirs": str(HERE.parent / "examples"),
    "gallery_dirs": str(HERE / "auto_examples"),
    "filename_pattern": r"/\d\d_",          # execute every numbered example
    "within_subsection_order": "FileNameSortKey",
    "download_all_examples": False,
    "remove_config_comments": True,
    "abort_on_example_error": False,        # every broken example is listed, then the build fails
    "only_warn_on_example_error": False,
    "matplotlib_animations": False,
    "show_memory": False,
    "write_computation_times": False,       # its page loads scripts from CDNs; each example shows its own time
}

html_theme = "alabaster"
html_title = f"hybridgait {release}"
# a wider page than alabaster's 940 px, and code that scrolls rather than being cut off
html_theme_options = {"page_width": "1180px", "sidebar_width": "220px"}
html_static_path = ["_static"]
html_css_files = ["wide-code.css"]
