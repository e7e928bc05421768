"""Binder (``binder/``, read by repo2docker instead of the root) installs what ``make`` does:
the lock's Python, ``environment.lock`` with hashes and no deps, then ``qkinlib`` with no
deps, and nothing resolved; the launch buttons are links only (no thebe, from a CDN)."""

from __future__ import annotations

import re
import shlex
from pathlib import Path

import yaml

ROOT = Path(__file__).resolve().parents[1]
BINDER = ROOT / "binder"


def test_runtime_is_the_locks_python_and_nothing_installs_with_resolution():
    lock_python = re.search(r"--python-version\s+(3\.\d+)", (ROOT / "Makefile").read_text())[1]
    assert (BINDER / "runtime.txt").read_text().strip() == f"python-{lock_python}"
    others = {"requirements.txt", "environment.yml", "Pipfile", "pyproject.toml", "setup.py"}
    assert not others & {p.name for p in BINDER.iterdir()}


def test_post_build_installs_the_lock_then_qkinlib_without_dependencies():
    post_build = BINDER / "postBuild"
    assert post_build.stat().st_mode & 0o111, "postBuild must be executable"
    script = post_build.read_text()
    assert script.startswith("#!/bin/bash") and "set -euo pipefail" in script
    words = [shlex.split(line, comments=True) for line in script.splitlines()]
    lock, package = [w[w.index("install") + 1 :] for w in words if {"pip", "install"} <= set(w)]
    assert {"--require-hashes", "--no-deps"} <= set(lock)
    assert lock[lock.index("-r") + 1] == "environment.lock"
    assert "--no-deps" in package and package[-1] == "."


def test_launch_buttons_are_links_only():
    config = yaml.safe_load((ROOT / "_config.yml").read_text())
    launch, repository = config["launch_buttons"], config["repository"]
    assert launch["binderhub_url"].startswith("https://")
    assert launch["thebe"] is False and not launch.get("colab_url")
    assert repository["url"].startswith("https://github.com/")
    assert repository["path_to_book"] == "" and repository["branch"]
