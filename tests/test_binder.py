"""The Binder set-up installs what ``make`` installs, and the book links to it.

``binder/`` (read by repo2docker instead of the repository's root) picks the lock's
Python in ``runtime.txt`` and installs, in ``postBuild``, exactly ``environment.lock``
(``--require-hashes --no-deps``) and then ``qkinlib`` with ``--no-deps``; it holds no
file that repo2docker would install with dependency resolution. ``_config.yml`` has the
launch buttons as links only (no thebe, which would load code from a CDN).
"""

from __future__ import annotations

import re
import shlex
from pathlib import Path

import yaml

ROOT = Path(__file__).resolve().parents[1]
BINDER = ROOT / "binder"


def _lock_python() -> str:
    return re.search(r"--python-version\s+(3\.\d+)", (ROOT / "Makefile").read_text()).group(1)


def _pip_installs(script: str) -> list[list[str]]:
    out = []
    for line in script.splitlines():
        words = shlex.split(line, comments=True)
        if "pip" in words and "install" in words:
            out.append(words[words.index("install") + 1 :])
    return out


def test_runtime_is_the_locks_python():
    assert (BINDER / "runtime.txt").read_text().strip() == f"python-{_lock_python()}"


def test_post_build_installs_the_lock_then_qkinlib_without_dependencies():
    post_build = BINDER / "postBuild"
    assert post_build.stat().st_mode & 0o111, "postBuild must be executable"
    script = post_build.read_text()
    assert script.startswith("#!/bin/bash") and "set -euo pipefail" in script
    lock, package = _pip_installs(script)
    assert {"--require-hashes", "--no-deps"} <= set(lock)
    assert lock[lock.index("-r") + 1] == "environment.lock"
    assert "--no-deps" in package and package[-1] == "."


def test_nothing_else_installs_with_dependency_resolution():
    others = {"requirements.txt", "environment.yml", "Pipfile", "pyproject.toml", "setup.py"}
    assert not others & {p.name for p in BINDER.iterdir()}


def test_launch_buttons_are_links_only():
    config = yaml.safe_load((ROOT / "_config.yml").read_text())
    launch = config["launch_buttons"]
    assert launch["binderhub_url"].startswith("https://")
    assert launch["thebe"] is False and not launch.get("colab_url")
    repository = config["repository"]
    assert repository["url"].startswith("https://github.com/")
    assert repository["path_to_book"] == "" and repository["branch"]
