"""The book built with a fake token (network cut by a refusing proxy, the runtime library
logging at DEBUG): notebook 08 completes on the emulation, no file written holds the token."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

from hardware_support import IBM_VARIABLES, SECRET, assert_no_secret

ROOT = Path(__file__).resolve().parents[1]
PROXY = "http://127.0.0.1:9"  # nothing listens: every request is refused
TOC = "format: jb-book\nroot: book/intro\nchapters:\n  - file: notebooks/08_hardware\n"


def test_book_with_a_fake_token_runs_notebook_08_on_the_emulation(monkeypatch, tmp_path):
    (tmp_path / "home").mkdir()
    log_file = tmp_path / "qiskit_ibm_runtime.log"
    for key in (*IBM_VARIABLES, "MPLBACKEND"):  # inline figures, as in the book
        monkeypatch.delenv(key, raising=False)
    env = {"QISKIT_IBM_TOKEN": SECRET, "HOME": str(tmp_path / "home"), "NO_PROXY": ""}
    env |= {"QKINLIB_DATA_DIR": str(tmp_path / "data"), "no_proxy": ""}
    env |= {"QISKIT_IBM_RUNTIME_LOG_LEVEL": "DEBUG", "QISKIT_IBM_RUNTIME_LOG_FILE": str(log_file)}
    env |= dict.fromkeys(("HTTPS_PROXY", "HTTP_PROXY", "https_proxy", "http_proxy"), PROXY)
    for key, value in env.items():
        monkeypatch.setenv(key, value)
    (tmp_path / "toc.yml").write_text(TOC)
    build_log = tmp_path / "build.log"
    command = [str(Path(sys.executable).parent / "jupyter-book"), "build", str(ROOT)]
    command += ["--toc", str(tmp_path / "toc.yml"), "--config", str(ROOT / "_config.yml")]
    command += ["--path-output", str(tmp_path / "book")]
    with open(build_log, "w") as log:
        done = subprocess.run(command, stdout=log, stderr=subprocess.STDOUT, timeout=900)
    assert done.returncode == 0, build_log.read_text()[-3000:]
    page = (tmp_path / "book/_build/html/notebooks/08_hardware.html").read_text()
    # The real service was tried with the token, refused, and the emulation ran.
    assert "IBM Quantum hardware not used: could not connect" in page
    assert "Device: fake_brisbane (emulation" in page and "Traceback" not in page
    assert "Skipped submitting" in page and "QISKIT_IBM_TOKEN" in page
    assert "Loading account with the given token" in log_file.read_text()
    written = [p for p in tmp_path.rglob("*") if p.is_file()]
    assert len(written) > 3
    assert_no_secret(p.read_bytes().decode("utf-8", errors="replace") for p in written)
