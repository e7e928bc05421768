"""Every public function and class of ``qkinlib`` shows a runnable example.

"Public" is what a package's face (its ``__init__``) or a top-level module lists in
``__all__``, wherever the object is defined. Frozen result
dataclasses are exempt: the function that returns one shows it. The examples run as
doctests in ``make test`` (``pytest --doctest-modules qkinlib``), so this test only
checks they exist and are numpydoc ``Examples`` sections.
"""

import dataclasses
import importlib
import inspect
import pkgutil

import pytest

import qkinlib


def _public_objects():
    seen = set()
    for info in pkgutil.walk_packages(qkinlib.__path__, "qkinlib."):
        module = importlib.import_module(info.name)
        for name in getattr(module, "__all__", ()):
            obj = getattr(module, name, None)
            routine = inspect.isfunction(obj)
            plain_class = inspect.isclass(obj) and not dataclasses.is_dataclass(obj)
            if not (routine or plain_class) or id(obj) in seen:
                continue
            seen.add(id(obj))
            yield f"{info.name}.{name}", obj


PUBLIC = dict(_public_objects())


def test_the_walk_finds_the_library():
    assert len(PUBLIC) > 60
    assert "qkinlib.search.grover.grover" in PUBLIC or any(k.endswith(".grover") for k in PUBLIC)


@pytest.mark.parametrize("name", sorted(PUBLIC))
def test_public_object_has_an_example(name):
    doc = inspect.getdoc(PUBLIC[name]) or ""
    assert "\nExamples\n--------\n" in doc, f"{name}: no numpydoc 'Examples' section"
    section = doc.split("\nExamples\n--------\n", 1)[1]
    assert ">>> " in section, f"{name}: 'Examples' holds no '>>>' line"
