"""Every public function and class of ``qkinlib`` (listed in a module's ``__all__``, wherever
defined) has a numpydoc ``Examples`` section with ``>>>`` lines; they run as doctests in
``make test``. Frozen result dataclasses are exempt: the function returning one shows it."""

import dataclasses
import importlib
import inspect
import pkgutil

import pytest

import qkinlib

PUBLIC: dict = {}
for info in pkgutil.walk_packages(qkinlib.__path__, "qkinlib."):
    module = importlib.import_module(info.name)
    for name in getattr(module, "__all__", ()):
        obj = getattr(module, name, None)
        if inspect.isfunction(obj) or (inspect.isclass(obj) and not dataclasses.is_dataclass(obj)):
            if all(obj is not seen for seen in PUBLIC.values()):
                PUBLIC[f"{info.name}.{name}"] = obj


def test_the_walk_finds_the_library():
    assert len(PUBLIC) > 60 and any(k.endswith(".grover") for k in PUBLIC)


@pytest.mark.parametrize("name", sorted(PUBLIC))
def test_public_object_has_an_example(name):
    doc = inspect.getdoc(PUBLIC[name]) or ""
    assert "\nExamples\n--------\n" in doc, f"{name}: no numpydoc 'Examples' section"
    assert ">>> " in doc.split("\nExamples\n--------\n", 1)[1], f"{name}: no '>>>' in 'Examples'"
