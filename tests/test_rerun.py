"""``make rerun`` (tools/rerun.py): a small notebook and two real chapters at small sizes rerun
with papermill follow the parameters; requests papermill would silently ignore are refused."""

import ast
import importlib.util
import json
import os
import subprocess
import sys
import time
from pathlib import Path

import nbformat
import pytest

from qkinlib import cases, search

pytest.importorskip("papermill")
RERUN = Path(__file__).resolve().parents[1] / "tools" / "rerun.py"
RECORD = "application/papermill.record/text/plain"  # how papermill keeps a glued value


def _notebook(path: Path, tagged: bool = True) -> None:
    v4, kernel = nbformat.v4, {"name": "python3", "display_name": "Python 3", "language": "python"}
    params = v4.new_code_cell("QUBITS = 3\nSEED = 7", metadata={"tags": ["parameters"] * tagged})
    code = "import json, pathlib\nsize = 2 ** (2 * QUBITS)\n"
    code += "pathlib.Path('result.json').write_text(json.dumps({'size': size}))\nsize"
    cells = [v4.new_markdown_cell("# A chapter"), params, v4.new_code_cell(code)]
    nbformat.write(v4.new_notebook(cells=cells, metadata={"kernelspec": kernel}), path)


def _run(*args: str, env: dict | None = None) -> subprocess.CompletedProcess:
    cmd = [sys.executable, str(RERUN), *args]
    return subprocess.run(cmd, capture_output=True, text=True, timeout=300, env=env)


def test_a_rerun_follows_the_parameter_and_ignorable_requests_are_refused(tmp_path):
    notebooks, out = tmp_path / "notebooks", tmp_path / "rerun"
    notebooks.mkdir()
    _notebook(notebooks / "chapter.ipynb")
    done = _run("chapter", "-p", "QUBITS", "5", "--notebooks", str(notebooks), "--out", str(out))
    assert done.returncode == 0, done.stdout + done.stderr
    cells = nbformat.read(out / "chapter.ipynb", as_version=4).cells
    assert int(cells[-1].outputs[-1]["data"]["text/plain"]) == 2**10
    # the kernel ran in the notebooks' folder, as nbmake and the book run a chapter
    assert json.loads((notebooks / "result.json").read_text()) == {"size": 2**10}
    # papermill injected the value after the tagged cell; the source is untouched
    assert "injected-parameters" in cells[2].metadata.get("tags", [])
    source = nbformat.read(notebooks / "chapter.ipynb", 4).cells
    assert "parameters" in [t for c in source for t in c.metadata.get("tags", [])]
    assert not (notebooks / "chapter.ipynb").read_text().count("injected-parameters")
    # refused: no parameters cell, a name the cell does not assign, no such notebook
    _notebook(tmp_path / "untagged.ipynb", tagged=False)
    _notebook(tmp_path / "tagged.ipynb")
    common = ("--notebooks", str(tmp_path), "--out", str(tmp_path / "out"))
    done = _run("untagged", "-p", "QUBITS", "5", *common)
    assert done.returncode == 2 and "no cell tagged 'parameters'" in done.stderr
    done = _run("tagged", "-p", "QUBIT", "5", *common)
    assert done.returncode == 2 and "assigns no QUBIT" in done.stderr and "QUBITS" in done.stderr
    done = _run("missing", *common)
    assert done.returncode == 2 and "no notebook" in done.stderr
    assert not (tmp_path / "out").exists()
    spec = importlib.util.spec_from_file_location("rerun", RERUN)  # and the names it checks
    spec.loader.exec_module(rerun := importlib.util.module_from_spec(spec))
    args = ["-p", "QUBITS", "6", "-r", "TOL", "1e-3", "-y", "SEED: 1"]
    assert rerun.given_names(args) == ["QUBITS", "TOL"]


SMALL_TWO_DOF = "-p PAPER_QUBITS 5 -p SHOTS 100 -p DESCENT_RUNS 2 -p CLASSICAL_ITERATIONS 50"


def _two_dof() -> dict:
    case = cases.two_dof(5)  # chapter 05 counts m as marked_set(case, case.epsilon)
    return {"n_qubits": 20, "m": search.marked_set(case, case.epsilon).count}


def _introduction() -> dict:  # N = 4 parameters of 16 levels, m = 1: K = floor(pi/4 sqrt(M))
    return {"M_four": 16**4, "K_four": search.optimal_iterations(16**4, 1)}


@pytest.mark.timeout(300)  # own output and cache directories: safe on any pytest-xdist worker
@pytest.mark.parametrize(
    ("chapter", "params", "expected"),
    [
        # 11-28 s and 5-16 s on a 2-core machine, by its load (kernel start-up included)
        ("05_case_two_dof", SMALL_TWO_DOF, _two_dof),
        ("01_introduction", "-p LEVELS 16", _introduction),
    ],
    ids=["05_case_two_dof", "01_introduction"],
)
def test_a_chapter_reruns_at_small_parameters(tmp_path, chapter, params, expected):
    env = dict(os.environ, QKINLIB_CACHE_DIR=str(tmp_path / "cache"))
    start = time.perf_counter()
    done = _run(chapter, *params.split(), "--out", str(tmp_path), env=env)
    seconds = time.perf_counter() - start
    assert done.returncode == 0, done.stdout[-2000:] + done.stderr[-2000:]
    cells = nbformat.read(tmp_path / f"{chapter}.ipynb", 4).cells
    outputs = [o for c in cells for o in c.get("outputs", []) if RECORD in o.get("data", {})]
    glued = {o.metadata["scrapbook"]["name"]: o.data[RECORD] for o in outputs}
    got, want = {k: ast.literal_eval(glued[k]) for k in expected()}, expected()
    assert got == want, f"{chapter} ({seconds:.0f} s)"
