"""Rerun one chapter with other parameters: ``make rerun NB=... PARAMS="-p NAME VALUE"``.

Papermill executes ``notebooks/NB.ipynb`` with the given parameters injected after the
chapter's cell tagged ``parameters`` and writes the executed copy to
``_build/rerun/NB.ipynb`` (the source is never touched). The kernel runs in
``notebooks/``, as nbmake and the book run the chapter. ``PARAMS`` are papermill's own
options (``-p NAME VALUE``, ``-r NAME RAW``, ``-y YAML``, ``-f FILE``, ...).

Refused before anything runs: a notebook that does not exist, a parameter given to a
notebook with no ``parameters`` cell (papermill would put it at the top, where the
chapter's own assignment overwrites it), and a ``-p``/``-r`` name the cell does not
assign (a typo would rerun the defaults).

Usage: ``python tools/rerun.py NB [papermill options...] [--notebooks DIR] [--out DIR]``.
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import nbformat

ROOT = Path(__file__).resolve().parents[1]
NAMED = ("-p", "--parameters", "-r", "--parameters_raw")


def parameter_cell(nb_path: Path) -> str | None:
    """Source of the first cell tagged ``parameters``, or ``None``."""
    nb = nbformat.read(nb_path, as_version=4)
    for cell in nb.cells:
        if "parameters" in cell.get("metadata", {}).get("tags", []):
            return cell.source
    return None


def given_names(args: list[str]) -> list[str]:
    """Names given with ``-p NAME VALUE`` or ``-r NAME VALUE``."""
    return [args[i + 1] for i, a in enumerate(args[:-1]) if a in NAMED]


def split_options(argv: list[str]) -> tuple[dict[str, str], list[str]]:
    """Our own ``--notebooks DIR`` / ``--out DIR`` apart from papermill's options."""
    ours, rest, i = {}, [], 0
    while i < len(argv):
        if argv[i] in ("--notebooks", "--out") and i + 1 < len(argv):
            ours[argv[i][2:]] = argv[i + 1]
            i += 2
        else:
            rest.append(argv[i])
            i += 1
    return ours, rest


def main(argv: list[str]) -> int:
    """Check the request, run papermill, say where the executed copy is."""
    ours, argv = split_options(argv)
    if not argv or argv[0].startswith("-"):
        print('usage: make rerun NB=05_case_two_dof PARAMS="-p QUBITS 6"', file=sys.stderr)
        return 2
    name, params = argv[0].removesuffix(".ipynb"), argv[1:]
    notebooks = Path(ours.get("notebooks", ROOT / "notebooks"))
    out_dir = Path(ours.get("out", ROOT / "_build" / "rerun"))
    source = notebooks / f"{name}.ipynb"
    if not source.is_file():
        known = ", ".join(sorted(p.stem for p in notebooks.glob("*.ipynb")))
        print(f"error: no notebook {source} (there are: {known})", file=sys.stderr)
        return 2
    cell = parameter_cell(source)
    if params and cell is None:
        why = "papermill could not change its parameters"
        print(f"error: {source.name} has no cell tagged 'parameters': {why}", file=sys.stderr)
        return 2
    if cell is not None:
        from papermill.inspection import inspect_notebook

        known = set(inspect_notebook(str(source)))
        unknown = [n for n in given_names(params) if n not in known]
        if unknown:
            has = ", ".join(sorted(known)) or "nothing"
            msg = f"{source.name}'s parameters cell assigns no {', '.join(unknown)} (it has: {has})"
            print(f"error: {msg}", file=sys.stderr)
            return 2
    out_dir.mkdir(parents=True, exist_ok=True)
    target = out_dir / f"{name}.ipynb"
    cmd = [sys.executable, "-m", "papermill", str(source), str(target)]
    cmd += ["--cwd", str(notebooks), "--no-progress-bar", *params]
    print("rerun:", " ".join(cmd[2:]), flush=True)
    done = subprocess.run(cmd)
    if done.returncode == 0:
        print(f"rerun: executed copy written to {target}")
    else:
        print(f"rerun: failed; the copy as far as it ran is {target}", file=sys.stderr)
    return done.returncode


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
