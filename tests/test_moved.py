"""The flat module paths of earlier versions import for one release: the same module, a DeprecationWarning
naming the new path (polevault/_moved.py)."""

import importlib
import sys
import warnings

import pytest

from polevault import _moved


@pytest.mark.parametrize("old", sorted(_moved.MOVED))
def test_an_old_module_path_is_the_new_module_with_a_warning(old):
    sys.modules.pop(f"polevault.{old}", None)
    new = importlib.import_module(f"polevault.{_moved.MOVED[old]}")
    with pytest.warns(DeprecationWarning, match=rf"^polevault\.{old} moved to polevault\.{_moved.MOVED[old]}: "):
        got = importlib.import_module(f"polevault.{old}")
    assert got is new
    assert got.__spec__.name == f"polevault.{_moved.MOVED[old]}"  # its own spec: relative imports inside work
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # e.g. ImportWarning: __package__ != __spec__.parent
        importlib.import_module(".study", "polevault.uncertainty")


def test_the_former_plots_module_names_are_forwarded_with_a_warning():
    from polevault.plots import figures

    with pytest.warns(DeprecationWarning, match=r"polevault\.plots\.save moved to polevault\.plots\.figures\.save"):
        from polevault.plots import save
    assert save is figures.save
    with pytest.raises(ImportError, match="cannot import name .nothing."):
        from polevault.plots import nothing  # noqa: F401


def test_the_kernels_door_stays_public_without_a_warning():
    sys.modules.pop("polevault.kernels", None)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        import polevault.kernels as kernels

        from polevault.model import kernels as model_kernels
    assert kernels is model_kernels


def test_a_name_that_never_was_a_module_is_not_found():
    with pytest.raises(ModuleNotFoundError):
        importlib.import_module("polevault.no_such_module")
