"""The GitHub workflow runs what CI runs here (``bash .ci/run``) on the lock's Python.

``book.yml``'s ci job has one testing step, ``run: bash .ci/run``, and publishes the
``_build/html`` it builds, deployed from the default branch only. Its Python is the one
``environment.lock`` is compiled for, the Makefile's and pyproject's lower bound.
"""

from __future__ import annotations

import re
from pathlib import Path

import pytest
import yaml

ROOT = Path(__file__).resolve().parents[1]
TEST_TOOLS = re.compile(r"\b(make|pytest|ruff|jupyter-book|nbmake|papermill|python\S*|tox|nox)\b")
IMAGE = re.compile(r"(?:docker\.io/)?(?:library/)?python:(3\.\d+)(?:[.-]\S*)?")


@pytest.fixture(scope="module")
def workflow():
    return yaml.safe_load((ROOT / ".github" / "workflows" / "book.yml").read_text())


def _uses(step: dict, action: str) -> bool:
    return str(step.get("uses", "")).startswith(action)


def workflow_python(job: dict) -> str:
    """The job's Python: actions/setup-python's python-version or a python:X.Y image."""
    setup = [s for s in job["steps"] if _uses(s, "actions/setup-python")]
    found = [str(s["with"]["python-version"]) for s in setup]
    container = job.get("container")
    image = container.get("image") if isinstance(container, dict) else container
    if image:
        m = IMAGE.fullmatch(image)
        assert m, f"the job's image {image!r} does not name its Python"
        found.append(m.group(1))
    assert len(set(found)) == 1, f"the ci job sets up no Python or several: {found}"
    return found[0]


def test_triggers(workflow):
    on = workflow.get("on", workflow.get(True))  # YAML 1.1 reads a bare `on` as true
    assert {"push", "pull_request", "schedule", "workflow_dispatch"} <= set(on)
    assert on["schedule"] and all("cron" in s for s in on["schedule"])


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


def test_pip_cache_keyed_by_the_lock_and_chromium_installed(workflow):
    steps = workflow["jobs"]["ci"]["steps"]
    cache = [s["with"]["key"] for s in steps if _uses(s, "actions/cache")]
    setup = [s.get("with", {}) for s in steps if _uses(s, "actions/setup-python")]
    keyed = [k for k in cache if "hashFiles('environment.lock')" in k]
    keyed += [w for w in setup if w.get("cache-dependency-path") == "environment.lock"]
    assert keyed, "no pip cache keyed by environment.lock"
    runs = " ".join(s.get("run", "") for s in steps)  # for make check-book
    assert re.search(r"apt-get install .*\bchromium\b", runs), runs


def test_python_matches_the_lock(workflow):
    makefile = (ROOT / "Makefile").read_text()
    versions = set(re.findall(r"--python-version\s+(3\.\d+)", makefile))  # make lock's
    assert len(versions) == 1, versions
    version = versions.pop()
    assert workflow_python(workflow["jobs"]["ci"]) == version
    assert re.search(rf"^PYTHON \?= python{re.escape(version)}$", makefile, re.M)
    pyproject = (ROOT / "pyproject.toml").read_text()
    assert re.search(rf'requires-python = ">={re.escape(version)}"', pyproject)


def test_deploy_on_the_default_branch_only(workflow):
    deploy = workflow["jobs"]["deploy"]
    assert deploy["needs"] == "ci"
    assert "default_branch" in deploy["if"] and "pull_request" in deploy["if"]
    assert deploy["permissions"] == {"pages": "write", "id-token": "write"}
    assert deploy["environment"]["name"] == "github-pages"
    assert any(_uses(s, "actions/deploy-pages") for s in deploy["steps"])
