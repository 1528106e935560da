"""The package's surface: every public name documented, and the type stubs naming exactly what
the extension module holds."""

from __future__ import annotations

import ast
import inspect
from pathlib import Path

import gaitopt
from gaitopt import _native


def test_every_public_name_has_a_docstring():
    undocumented = []
    for name in gaitopt.__all__:
        item = getattr(gaitopt, name)
        if not inspect.getdoc(item):
            undocumented.append(name)
        if inspect.isclass(item) and not issubclass(item, BaseException):
            for member, value in vars(item).items():
                if not member.startswith("_") and not inspect.getdoc(value):
                    undocumented.append(f"{name}.{member}")
    assert undocumented == []


def test_errors_share_one_base():
    errors = [getattr(gaitopt, n) for n in gaitopt.__all__ if n.endswith("Error")]
    assert len(errors) == 7
    assert all(issubclass(e, gaitopt.GaitoptError) for e in errors)
    assert issubclass(gaitopt.GaitoptError, Exception)


def test_stubs_name_what_the_module_holds():
    # The wheel carries the stubs beside the module.
    stub = Path(_native.__file__).with_name("_native.pyi")
    tree = ast.parse(stub.read_text())
    stubbed = set()
    for node in tree.body:
        if isinstance(node, (ast.ClassDef, ast.FunctionDef)):
            stubbed.add(node.name)
        elif isinstance(node, ast.AnnAssign) and isinstance(node.target, ast.Name):
            stubbed.add(node.target.id)
    held = {n for n in dir(_native) if not n.startswith("_")}
    assert stubbed - {n for n in stubbed if n.startswith("_")} == held
