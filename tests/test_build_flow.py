"""The CI build flow: the book reuses an nbmake execution only while nothing it depends on
changed; build_times reads the execution records."""

import importlib.util
import json
import shutil
from pathlib import Path

import pytest
import yaml

from qkinlib import cache

ROOT = Path(__file__).resolve().parents[1]


def _load(path: Path):
    spec = importlib.util.spec_from_file_location(path.stem, path)
    spec.loader.exec_module(module := importlib.util.module_from_spec(spec))
    return module


executed = _load(ROOT / ".ci" / "executed.py")
build_times = _load(ROOT / "benchmarks" / "build_times.py")
LIBRARY_CHANGED = "qkinlib or the lock changed since it ran"


def _notebook(text: str) -> str:
    cell = dict(cell_type="code", execution_count=None, metadata={}, source=[text], outputs=[])
    return json.dumps({"cells": [cell], "metadata": {}, "nbformat": 4, "nbformat_minor": 5})


def _junit(cases: dict[str, bool]) -> str:
    body = "".join(
        f'<testcase name="{n}" time="{i + 1.5}">{"" if ok else "<failure/>"}</testcase>'
        for i, (n, ok) in enumerate(cases.items())
    )
    return f'<?xml version="1.0"?><testsuites><testsuite name="p">{body}</testsuite></testsuites>'


@pytest.fixture
def repo(tmp_path):
    """A miniature repository: two notebooks, a library, a lock, a book and its config."""
    root = tmp_path / "repo"
    for path, text in {
        "notebooks/01_a.ipynb": _notebook("1 + 1"),
        "notebooks/02_b.ipynb": _notebook("2 + 2"),
        "qkinlib/mod.py": "X = 1\n",
        "environment.lock": "numpy==2.4.6\n",
        "book/_toc.yml": "root: book/intro\n",
        "_config.yml": "title: t\nexecute:\n  execute_notebooks: force\n",
    }.items():
        (root / path).parent.mkdir(parents=True, exist_ok=True)
        (root / path).write_text(text)
    return root


def _executed(repo: Path, out: Path, b_passes: bool) -> Path:
    """Prepare, then what nbmake --overwrite leaves (outputs in what passed, its report)."""
    cache._fingerprint_of.cache_clear()
    executed.prepare(out, repo)
    passed = {"01_a.ipynb": True, "02_b.ipynb": b_passes}
    for name in passed:
        nb = json.loads((out / "notebooks" / name).read_text())
        nb["cells"][0]["outputs"] = [{"output_type": "stream", "name": "stdout", "text": "ran"}]
        (out / "notebooks" / name).write_text(json.dumps(nb))
    (out / "nbmake.xml").write_text(_junit(passed))
    executed.record(out)
    return out


@pytest.mark.parametrize("changed", ["qkinlib/mod.py", "qkinlib/params.json", "environment.lock"])
def test_a_changed_library_or_lock_re_executes_everything(repo, tmp_path, changed):
    out = _executed(repo, tmp_path / "executed", b_passes=True)
    assert set(executed.reusable(out, repo).values()) == {"reused"}
    (repo / changed).write_text("changed\n")
    cache._fingerprint_of.cache_clear()
    assert set(executed.reusable(out, repo).values()) == {LIBRARY_CHANGED}


def test_the_stage_renders_current_copies_and_executes_anything_changed(repo, tmp_path):
    out, staged = _executed(repo, tmp_path / "executed", b_passes=False), tmp_path / "stage"
    reasons = executed.reusable(out, repo)
    assert reasons == {"01_a.ipynb": "reused", "02_b.ipynb": "nbmake did not pass it"}
    executed.stage(out, staged, repo)
    config = yaml.safe_load((staged / "_config.yml").read_text())
    assert config["execute"]["exclude_patterns"] == ["notebooks/01_a.ipynb"]
    assert config["execute"]["execute_notebooks"] == "force"
    a, b = (json.loads(p.read_text()) for p in sorted((staged / "notebooks").iterdir()))
    assert a["cells"][0]["outputs"] and not b["cells"][0]["outputs"]  # b runs from source
    assert (staged / "book" / "_toc.yml").is_file()
    (repo / "notebooks" / "01_a.ipynb").write_text(_notebook("1 + 2"))
    assert executed.reusable(out, repo)["01_a.ipynb"] == "its source changed since it ran"
    shutil.rmtree(out)  # no record at all: everything is executed
    assert set(executed.reusable(out, repo).values()) == {"no executed copy"}


def test_build_times_sums_and_checks_the_budget(tmp_path):
    names = {f"{i:02d}_x.ipynb": True for i in range(1, 11)} | {"07b_y.ipynb": True}
    (report := tmp_path / "nbmake.xml").write_text(_junit(names))
    times = build_times.nbmake_times(report)
    assert times["01_x"] == 1.5 and times["07b_y"] == 11.5 and len(times) == 11
    text, ok = build_times.report(None, times)
    assert "notebooks 01-10: 60.0 s" in text and ok  # 1.5 + 2.5 + ... + 10.5
    assert "| 01_x | 1.5 | - |" in text  # no book built: nothing said about rendering
    assert "| 01_x | 1.5 | rendered from nbmake |" in build_times.report({}, times)[0]
    text, ok = build_times.report({"03_x": 200.0}, times)  # the book's own time counts first
    assert not ok and "03_x: 200.0 s, OVER its 180 s budget" in text
    assert build_times.main(["--book", str(tmp_path), "--nbmake", str(report), "--strict"]) == 0
