"""Pages that name no remote resource: the build is read offline.

Jupyter Book always loads sphinx-thebe, which writes the address of Thebe on a CDN
(``https://unpkg.com/thebe@.../index.js``) into an inline script of every page, to be
fetched when a reader presses a "live code" button. This book has no such button
(``launch_buttons.thebe: false``) and is read offline, so the address is blanked;
nothing else in the page changes. MathJax, the other outside resource of a default
build, is served from ``_static`` by the ``sphinx-mathjax-offline`` extension.

The same hook drops a repeated inline script. Sphinx 7 adds every script registered after
the builder started twice to each page: once as registered (``filename=None``) and once
more from the registry as ``filename=""`` (``StandaloneHTMLBuilder.prepare_writing``), and
the two are not equal, so sphinx-thebe's ``const THEBE_JS_URL = ...`` ran twice and threw
``SyntaxError: Identifier 'THEBE_JS_URL' has already been declared`` on every page.
"""

from __future__ import annotations

import re

REMOTE_URL = re.compile(r"https?://[^\"' ]+")


def _blank_remote_addresses(app, pagename, templatename, context, doctree):
    """Inline scripts of the page once each, with remote addresses replaced by ""."""
    scripts = context.get("script_files")
    if not scripts:
        return
    out, inline_seen = [], set()
    for js in scripts:
        attributes = getattr(js, "attributes", None) or {}
        body = attributes.get("body")
        if getattr(js, "filename", None) or not body:
            out.append(js)
            continue
        key = tuple(sorted((k, str(v)) for k, v in attributes.items()))
        if key in inline_seen:
            continue  # the same inline script again (see the module's docstring)
        inline_seen.add(key)
        if REMOTE_URL.search(body):
            cleaned = {**attributes, "body": REMOTE_URL.sub("", body)}
            js = type(js)(None, priority=js.priority, **cleaned)
        out.append(js)
    # a new list: the builder's own list is the context's and is restored for each page
    context["script_files"] = out


def setup(app):
    """Connect the page hook."""
    app.connect("html-page-context", _blank_remote_addresses, priority=900)  # after the others
    return {"parallel_read_safe": True, "parallel_write_safe": True}
