"""qkinlib.cache: computed once, keyed by the library; a stale entry is never read."""

import shutil
from pathlib import Path

import numpy as np
import pytest

from qkinlib import cache, cases


class Counter:
    def __init__(self, value):
        self.calls, self.value = 0, value

    def __call__(self):
        self.calls += 1
        return {"m": self.value, "levels": np.arange(self.value)}


def test_computed_once_keyed_by_the_library_never_from_a_foreign_entry(tmp_path, monkeypatch):
    f = Counter(5)
    a, b = (cache.cached("count", {"eps": 1e-3}, f, directory=tmp_path) for _ in range(2))
    assert f.calls == 1 and int(b["m"]) == 5
    np.testing.assert_array_equal(a["levels"], b["levels"])
    cache.cached("count", {"eps": 2e-3}, f, directory=tmp_path)  # other params, other entry
    assert f.calls == 2
    monkeypatch.setattr(cache, "library_fingerprint", lambda root=None: "a" * 64)
    cache.cached("count", {"eps": 1e-3}, Counter(5), directory=tmp_path)
    monkeypatch.setattr(cache, "library_fingerprint", lambda root=None: "b" * 64)
    fresh = Counter(7)
    assert int(cache.cached("count", {"eps": 1e-3}, fresh, directory=tmp_path)["m"]) == 7
    assert fresh.calls == 1
    # Back to the first library: its own entry is still valid and found.
    monkeypatch.setattr(cache, "library_fingerprint", lambda root=None: "a" * 64)
    old = Counter(9)
    assert int(cache.cached("count", {"eps": 1e-3}, old, directory=tmp_path)["m"]) == 5
    assert old.calls == 0
    monkeypatch.undo()  # the real fingerprint follows every file of the package
    root = Path(cache.__file__).parent
    copy = tmp_path / "qkinlib"
    shutil.copytree(root, copy, ignore=shutil.ignore_patterns("__pycache__"))
    base = cache.library_fingerprint(copy)
    assert base == cache.library_fingerprint(root)  # the same files, the same fingerprint
    cache._fingerprint_of.cache_clear()
    (copy / "__pycache__").mkdir(exist_ok=True)
    (copy / "__pycache__" / "x.pyc").write_bytes(b"compiled")
    assert cache.library_fingerprint(copy) == base  # byte code does not count
    for name in ("search/arcs.py", "surrogate/params/new.json"):
        cache._fingerprint_of.cache_clear()
        target = copy / name
        target.write_text(target.read_text() + "\n# edited\n" if target.exists() else "{}")
        changed = cache.library_fingerprint(copy)
        assert changed != base
        base = changed
    d = tmp_path / "other"
    cache.cached("count", {"eps": 1e-3}, Counter(5), directory=d)
    cache.cached("count", {"eps": 2e-3}, Counter(6), directory=d)
    first, second = (
        d / f"count-{cache.cache_key('count', {'eps': e})[:32]}.npz" for e in (1e-3, 2e-3)
    )
    shutil.copy(second, first)  # a foreign entry where eps=1e-3 is looked up
    for _ in range(2):  # a foreign, then a damaged entry: recomputed
        f = Counter(5)
        assert int(cache.cached("count", {"eps": 1e-3}, f, directory=d)["m"]) == 5
        assert f.calls == 1
        first.write_bytes(b"not a numpy archive")
    a = cache.case_params(cases.two_dof(3))
    b = cache.case_params(cases.two_dof(3, target=(1.0, 0.5)))
    assert cache.cache_key("m", a) != cache.cache_key("m", b)
    assert cache.cache_key("m", a) == cache.cache_key("m", cache.case_params(cases.two_dof(3)))
    with pytest.raises(ValueError, match="JSON"):
        cache.cache_key("m", {"eps": object()})
    with pytest.raises(ValueError, match="no Python objects"):
        cache.cached("m", {}, lambda: {"x": np.array([{}, 1], dtype=object)}, directory=d)
