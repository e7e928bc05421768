"""The GitHub workflow runs what CI runs here (`bash .ci/run`) on the lock's Python.

``.github/workflows/book.yml`` must not drift from ``.ci/run``: its ci job has exactly one
step that tests, ``run: bash .ci/run``, and no other step runs a test tool; it publishes
the ``_build/html`` that ``.ci/run`` builds, and deploys it from the default branch only.
Its Python is the one ``environment.lock`` is compiled for (``make lock``'s
``--python-version``), which is also the Makefile's interpreter and pyproject's lower
bound.
"""

from __future__ import annotations

import re
from pathlib import Path

import pytest
import yaml

ROOT = Path(__file__).resolve().parents[1]
WORKFLOW = ROOT / ".github" / "workflows" / "book.yml"
TEST_TOOLS = re.compile(r"\b(make|pytest|ruff|jupyter-book|nbmake|papermill|python\S*|tox|nox)\b")


@pytest.fixture(scope="module")
def workflow():
    return yaml.safe_load(WORKFLOW.read_text())


def lock_python() -> str:
    """The Python version the lock is compiled for: ``make lock``'s ``--python-version``."""
    makefile = (ROOT / "Makefile").read_text()
    versions = set(re.findall(r"--python-version\s+(3\.\d+)", makefile))
    assert len(versions) == 1, versions
    return versions.pop()


def workflow_python(job: dict) -> str:
    """The job's Python: actions/setup-python's python-version or a python:X.Y image."""
    found = []
    for step in job["steps"]:
        if str(step.get("uses", "")).startswith("actions/setup-python"):
            found.append(str(step["with"]["python-version"]))
    container = job.get("container")
    image = container.get("image") if isinstance(container, dict) else container
    if image:
        m = re.fullmatch(r"(?:docker\.io/)?(?:library/)?python:(3\.\d+)(?:[.-]\S*)?", image)
        assert m, f"the job's image {image!r} does not name its Python"
        found.append(m.group(1))
    assert found, "the ci job sets up no Python"
    assert len(set(found)) == 1, found
    return found[0]


def test_triggers(workflow):
    on = workflow.get("on", workflow.get(True))  # YAML 1.1 reads a bare `on` as true
    assert {"push", "pull_request", "schedule", "workflow_dispatch"} <= set(on)
    assert on["schedule"] and all("cron" in s for s in on["schedule"])


def test_the_only_testing_step_is_ci_run(workflow):
    steps = workflow["jobs"]["ci"]["steps"]
    runs = [s["run"].strip() for s in steps if "run" in s]
    assert runs.count("bash .ci/run") == 1, runs
    others = [r for r in runs if r != "bash .ci/run"]
    for run in others:
        assert not TEST_TOOLS.search(run), f"a step besides .ci/run tests or builds: {run!r}"
        assert ".ci/" not in run, run
    # and the steps around it: check out first, upload after CI
    uses = [str(s.get("uses", "")) for s in steps]
    assert uses[0].startswith("actions/checkout")
    ci_at = next(i for i, s in enumerate(steps) if s.get("run", "").strip() == "bash .ci/run")
    upload = [i for i, u in enumerate(uses) if u.startswith("actions/upload-pages-artifact")]
    assert upload and upload[0] > ci_at
    assert steps[upload[0]]["with"]["path"] == "_build/html"


def test_ci_run_builds_what_the_workflow_uploads_and_checks_the_book():
    script = (ROOT / ".ci" / "run").read_text()
    assert "make test" in script and "make book" in script
    assert "test -f _build/html/index.html" in script
    assert "check-book" in script or "check_book" in script


def test_pip_cache_is_keyed_by_the_lock(workflow):
    steps = workflow["jobs"]["ci"]["steps"]
    caches = [s for s in steps if str(s.get("uses", "")).startswith("actions/cache")]
    setup = [s for s in steps if str(s.get("uses", "")).startswith("actions/setup-python")]
    keyed = [s for s in caches if "hashFiles('environment.lock')" in s["with"]["key"]]
    keyed += [
        s for s in setup if s.get("with", {}).get("cache-dependency-path") == "environment.lock"
    ]
    assert keyed, "no pip cache keyed by environment.lock"


def test_chromium_is_installed_for_the_browser_check(workflow):
    runs = " ".join(s.get("run", "") for s in workflow["jobs"]["ci"]["steps"])
    assert re.search(r"apt-get install .*\bchromium\b", runs), runs


def test_python_matches_the_lock(workflow):
    version = lock_python()
    assert workflow_python(workflow["jobs"]["ci"]) == version
    assert re.search(
        rf"^PYTHON \?= python{re.escape(version)}$", (ROOT / "Makefile").read_text(), re.M
    )
    pyproject = (ROOT / "pyproject.toml").read_text()
    assert re.search(rf'requires-python = ">={re.escape(version)}"', pyproject)


def test_deploy_on_the_default_branch_only(workflow):
    deploy = workflow["jobs"]["deploy"]
    assert deploy["needs"] == "ci"
    assert "default_branch" in deploy["if"] and "pull_request" in deploy["if"]
    assert deploy["permissions"] == {"pages": "write", "id-token": "write"}
    assert deploy["environment"]["name"] == "github-pages"
    assert any(str(s.get("uses", "")).startswith("actions/deploy-pages") for s in deploy["steps"])
