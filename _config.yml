# Jupyter Book 1 configuration. The book builds offline: no intersphinx, no remote
# theme, no live code (thebe); the Binder launch buttons are plain links that load
# nothing until a reader follows one. Every notebook is executed on every build and any
# cell error or Sphinx warning fails it (the Makefile passes -W -n --keep-going).
title: "Quantum kinematic optimization: a reproduction"
author: "The qkinlib authors"
copyright: "2026"
logo: ""
only_build_toc_files: true
exclude_patterns: [_build, .venv, "**.ipynb_checkpoints", tests, benchmarks, data, notes, .ci, .pytest_cache, "*.egg-info"]

execute:
  execute_notebooks: force
  raise_on_error: true
  allow_errors: false
  timeout: 600
  stderr_output: show
  run_in_temp: false

parse:
  myst_enable_extensions:
    - amsmath
    - colon_fence
    - dollarmath
    - substitution

bibtex_bibfiles:
  - book/references.bib

html:
  use_repository_button: false
  use_issues_button: false
  use_edit_page_button: false
  home_page_in_navbar: true

# The repository's address: used only for the launch buttons (use_repository_button is
# off). Binder builds the environment from binder/ (the lock, then qkinlib --no-deps).
repository:
  url: https://github.com/qkinlib/qkinlib
  path_to_book: ""
  branch: main

launch_buttons:
  notebook_interface: jupyterlab
  binderhub_url: "https://mybinder.org"
  colab_url: ""
  thebe: false

latex:
  latex_documents:
    targetname: book.tex

sphinx:
  extra_extensions:
    - sphinx.ext.autodoc
    - sphinx.ext.napoleon
    - sphinx-mathjax-offline   # MathJax 3 copied into _static/mathjax: equations render offline
  local_extensions:
    bibstyle: book/_ext         # author-year labels in the bibliography (Nigatu et al., 2025)
    offline: book/_ext          # no remote address left in any page (sphinx-thebe's CDN link)
  config:
    bibtex_reference_style: author_year
    bibtex_default_style: authoryear   # book/_ext/bibstyle.py: list labels match the citations
    nb_execution_show_tb: true
    html_context:
      default_mode: auto   # the theme's colour mode on a first visit (else "": a console error)
    html_static_path: [book/_static]   # the book's CSS (code wraps, figures full width)
    html_css_files: [book.css]
    numfig_format:                     # "Figure 18" in the book, "Fig. 5a" in the paper
      figure: "Figure %s"
    nb_render_markdown_format: myst   # Markdown outputs (the report's tables) as MyST: tables render
    autodoc_member_order: bysource
    autodoc_type_aliases:             # string annotations of the book's own types link to them
      Case: qkinlib.problem.Case
      PlanarArm: qkinlib.problem.PlanarArm
    autodoc_typehints: description          # types beside each parameter and return value
    autodoc_typehints_description_target: all
    napoleon_use_param: true
    # No intersphinx (offline build): references to numpy/qiskit types cannot resolve,
    # so unresolved Python class/object references are not treated as broken links.
    nitpick_ignore_regex:
      - ["py:class", ".*"]
      - ["py:obj", ".*"]
    suppress_warnings: ["mystnb.unknown_mime_type"]
    mathjax3_config:
      tex:
        macros:
          ket: ["\\left\\lvert #1 \\right\\rangle", 1]
          bra: ["\\left\\langle #1 \\right\\rvert", 1]
          braket: ["\\left\\langle #1 \\middle\\vert #2 \\right\\rangle", 2]
