# The documentation site (scripts/docs): Sphinx with MyST (the pages are Markdown, as GitHub shows
# them), Debian's packages. Sphinx, because its search index is a script (searchindex.js) that a
# page opened from disk can load; mkdocs' search fetches JSON, which a browser refuses under
# file://. Its own theme, alabaster: Debian's furo imports /javascript/normalize.css (an absolute
# path, not there from disk) and a script as a module, both errors in a page opened from disk.
project = "Flotilla"
author = "the Flotilla developers"
extensions = ["myst_parser"]
source_suffix = {".md": "markdown"}
myst_heading_anchors = 3           # [text](page.md#a-heading) links resolve, and are checked
myst_enable_extensions = ["dollarmath"]
exclude_patterns = ["_build", "figures/README.md"]
html_theme = "alabaster"
html_theme_options = {"page_width": "1100px", "sidebar_width": "240px", "fixed_sidebar": True}
html_title = "Flotilla"
html_show_sourcelink = False
html_copy_source = False
html_last_updated_fmt = None       # the same sources give the same pages
html_show_search_summary = False  # a summary is fetched from each page: a browser refuses that under file://
