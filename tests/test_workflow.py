"""The ci job runs what CI runs here (only ``bash .ci/run``) on the lock's Python (also the
Makefile's and pyproject's), uploads the ``_build/html`` it builds, deploys from the default
branch only. Binder (``binder/``, read by repo2docker) installs what ``make`` does: the lock's
Python, ``environment.lock`` (hashes, no deps), ``qkinlib`` (no deps); buttons are links."""

import re
import shlex
from pathlib import Path

import pytest
import yaml

ROOT = Path(__file__).resolve().parents[1]
BINDER = ROOT / "binder"
TEST_TOOLS = re.compile(r"\b(make|pytest|ruff|jupyter-book|nbmake|papermill|python\S*|tox|nox)\b")
IMAGE = re.compile(r"(?:docker\.io/)?(?:library/)?python:(3\.\d+)(?:[.-]\S*)?")


@pytest.fixture(scope="module")
def workflow():
    return yaml.safe_load((ROOT / ".github" / "workflows" / "book.yml").read_text())


def _lock_python() -> str:  # make lock's --python-version
    versions = set(re.findall(r"--python-version\s+(3\.\d+)", (ROOT / "Makefile").read_text()))
    assert len(versions) == 1, versions
    return versions.pop()


def _uses(step: dict, action: str) -> bool:
    return str(step.get("uses", "")).startswith(action)


def test_the_only_testing_step_is_ci_run_between_checkout_and_upload(workflow):
    steps = workflow["jobs"]["ci"]["steps"]
    runs = [s["run"].strip() for s in steps if "run" in s]
    assert runs.count("bash .ci/run") == 1, runs
    for run in (r for r in runs if r != "bash .ci/run"):
        assert not TEST_TOOLS.search(run), f"a step besides .ci/run tests or builds: {run!r}"
        assert ".ci/" not in run, run
    assert _uses(steps[0], "actions/checkout")
    ci_at = next(i for i, s in enumerate(steps) if s.get("run", "").strip() == "bash .ci/run")
    upload = [i for i, s in enumerate(steps) if _uses(s, "actions/upload-pages-artifact")]
    assert upload and upload[0] > ci_at and steps[upload[0]]["with"]["path"] == "_build/html"
    script = (ROOT / ".ci" / "run").read_text()  # which builds what is uploaded
    assert "make test" in script and "make book" in script
    assert "test -f _build/html/index.html" in script
    assert "check-book" in script or "check_book" in script


def test_python_and_pip_cache_follow_the_lock_and_chromium_is_installed(workflow):
    steps = workflow["jobs"]["ci"]["steps"]
    cache = [s["with"]["key"] for s in steps if _uses(s, "actions/cache")]
    setup = [s.get("with", {}) for s in steps if _uses(s, "actions/setup-python")]
    keyed = [k for k in cache if "hashFiles('environment.lock')" in k]
    keyed += [w for w in setup if w.get("cache-dependency-path") == "environment.lock"]
    assert keyed, "no pip cache keyed by environment.lock"
    runs = " ".join(s.get("run", "") for s in steps)  # for make check-book
    assert re.search(r"apt-get install .*\bchromium\b", runs), runs
    makefile, version = (ROOT / "Makefile").read_text(), _lock_python()
    job = workflow["jobs"]["ci"]  # its Python: setup-python's python-version or a python image
    found = [str(w["python-version"]) for w in setup]
    container = job.get("container")
    image = container.get("image") if isinstance(container, dict) else container
    if image:
        assert (m := IMAGE.fullmatch(image)), f"the job's image {image!r} does not name its Python"
        found.append(m.group(1))
    assert set(found) == {version}, f"the ci job sets up no Python, several or another: {found}"
    assert re.search(rf"^PYTHON \?= python{re.escape(version)}$", makefile, re.M)
    pyproject = (ROOT / "pyproject.toml").read_text()
    assert re.search(rf'requires-python = ">={re.escape(version)}"', pyproject)


def test_triggers_and_deploy_on_the_default_branch_only(workflow):
    on = workflow.get("on", workflow.get(True))  # YAML 1.1 reads a bare `on` as true
    assert {"push", "pull_request", "schedule", "workflow_dispatch"} <= set(on)
    assert on["schedule"] and all("cron" in s for s in on["schedule"])
    deploy = workflow["jobs"]["deploy"]
    assert deploy["needs"] == "ci"
    assert "default_branch" in deploy["if"] and "pull_request" in deploy["if"]
    assert deploy["permissions"] == {"pages": "write", "id-token": "write"}
    assert deploy["environment"]["name"] == "github-pages"
    assert any(_uses(s, "actions/deploy-pages") for s in deploy["steps"])


def test_binder_installs_the_lock_then_qkinlib_without_deps_and_buttons_are_links():
    assert (BINDER / "runtime.txt").read_text().strip() == f"python-{_lock_python()}"
    others = {"requirements.txt", "environment.yml", "Pipfile", "pyproject.toml", "setup.py"}
    assert not others & {p.name for p in BINDER.iterdir()}
    post_build = BINDER / "postBuild"
    assert post_build.stat().st_mode & 0o111, "postBuild must be executable"
    script = post_build.read_text()
    assert script.startswith("#!/bin/bash") and "set -euo pipefail" in script
    words = [shlex.split(line, comments=True) for line in script.splitlines()]
    lock, package = [w[w.index("install") + 1 :] for w in words if {"pip", "install"} <= set(w)]
    assert {"--require-hashes", "--no-deps"} <= set(lock)
    assert lock[lock.index("-r") + 1] == "environment.lock"
    assert "--no-deps" in package and package[-1] == "."
    config = yaml.safe_load((ROOT / "_config.yml").read_text())
    launch, repository = config["launch_buttons"], config["repository"]
    assert launch["binderhub_url"].startswith("https://")
    assert launch["thebe"] is False and not launch.get("colab_url")
    assert repository["url"].startswith("https://github.com/")
    assert repository["path_to_book"] == "" and repository["branch"]
