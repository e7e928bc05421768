"""``make rerun``: papermill reruns a notebook with other parameters (tools/rerun.py).

A small notebook written here, with a cell tagged ``parameters``, is rerun with another
value and the result it computes follows the parameter; a request papermill would
silently ignore (no ``parameters`` cell, a name the cell does not assign) is refused.
"""

from __future__ import annotations

import importlib.util
import json
import subprocess
import sys
from pathlib import Path

import nbformat
import pytest

pytest.importorskip("papermill")

ROOT = Path(__file__).resolve().parents[1]
RERUN = ROOT / "tools" / "rerun.py"


def _load():
    spec = importlib.util.spec_from_file_location("rerun", RERUN)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def _notebook(path: Path, tagged: bool = True) -> None:
    nb = nbformat.v4.new_notebook()
    params = nbformat.v4.new_code_cell("QUBITS = 3\nSEED = 7")
    if tagged:
        params.metadata["tags"] = ["parameters"]
    nb.cells = [
        nbformat.v4.new_markdown_cell("# A chapter"),
        params,
        nbformat.v4.new_code_cell(
            "import json, pathlib\nsize = 2 ** (2 * QUBITS)\n"
            "pathlib.Path('result.json').write_text(json.dumps({'size': size}))\nsize"
        ),
    ]
    nb.metadata["kernelspec"] = {
        "name": "python3",
        "display_name": "Python 3",
        "language": "python",
    }
    nbformat.write(nb, path)


def _run(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, str(RERUN), *args], capture_output=True, text=True, timeout=300
    )


def _size(executed: Path) -> int:
    nb = nbformat.read(executed, as_version=4)
    last = nb.cells[-1]
    return int(last.outputs[-1]["data"]["text/plain"])


def test_a_rerun_follows_the_parameter(tmp_path):
    notebooks, out = tmp_path / "notebooks", tmp_path / "rerun"
    notebooks.mkdir()
    _notebook(notebooks / "chapter.ipynb")
    done = _run("chapter", "-p", "QUBITS", "5", "--notebooks", str(notebooks), "--out", str(out))
    assert done.returncode == 0, done.stdout + done.stderr
    assert _size(out / "chapter.ipynb") == 2**10
    # the kernel ran in the notebooks' folder, as nbmake and the book run a chapter
    assert json.loads((notebooks / "result.json").read_text()) == {"size": 2**10}
    # papermill injected the value after the tagged cell; the source is untouched
    cells = nbformat.read(out / "chapter.ipynb", as_version=4).cells
    assert "injected-parameters" in cells[2].metadata.get("tags", [])
    assert "parameters" in parameter_tags(nbformat.read(notebooks / "chapter.ipynb", 4).cells)
    assert not (notebooks / "chapter.ipynb").read_text().count("injected-parameters")


def parameter_tags(cells) -> list[str]:
    return [t for c in cells for t in c.metadata.get("tags", [])]


def test_refused_without_a_parameters_cell_or_with_an_unknown_name(tmp_path):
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


def test_given_names():
    rerun = _load()
    args = ["-p", "QUBITS", "6", "-r", "TOL", "1e-3", "-y", "SEED: 1"]
    assert rerun.given_names(args) == ["QUBITS", "TOL"]
