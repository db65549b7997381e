"""The on-disk store of level trims (models/ghv/trim_cache.py): a stored trim is the solved one
bit for bit, it is read instead of solved, and another model, flight condition or a damaged file
is solved again."""

from __future__ import annotations


import numpy as np
import pytest

from ghv_ros.models.ghv import trim as trim_module
from ghv_ros.models.ghv import trim_cache
from ghv_ros.models.ghv.six_dof import Ghv6Dof
from ghv_ros.models.ghv.trim import trim_level
from ghv_ros.models.ghv.vehicle import GhvVehicle


@pytest.fixture
def store(tmp_path, monkeypatch):
    """An empty store of this test's own."""
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    monkeypatch.delenv("GHV_ROS_NO_TRIM_CACHE", raising=False)
    return trim_cache.folder()


def _same(a, b) -> bool:
    return (all(np.array_equal(getattr(a, n), getattr(b, n)) for n in ("x", "u", "residual"))
            and (a.mach, a.h_ft) == (b.mach, b.h_ft))


def _solver_refused(monkeypatch):
    def refuse(*_args):
        raise AssertionError("the trim was solved, not read from the store")

    monkeypatch.setattr(trim_module, "_solve_level", refuse)


def test_a_stored_trim_is_the_solved_one_bit_for_bit_and_is_read_not_solved(store, monkeypatch):
    solved = trim_level(6.0, 80_000.0)
    files = sorted(store.glob("*.npz"))
    assert len(files) == 1, files
    monkeypatch.setenv("GHV_ROS_NO_TRIM_CACHE", "1")
    assert _same(trim_level(6.0, 80_000.0), solved)      # solved again, the store off
    monkeypatch.delenv("GHV_ROS_NO_TRIM_CACHE")
    _solver_refused(monkeypatch)
    read = trim_level(6.0, 80_000.0, Ghv6Dof())          # the same model's numbers: the same key
    assert _same(read, solved)
    read.x[0] = 0.0                                      # a caller's copy: the store is unchanged
    assert _same(trim_level(6.0, 80_000.0), solved)


def test_another_model_or_flight_condition_has_another_key():
    base = trim_cache.key(6.0, 80_000.0, Ghv6Dof())
    assert base == trim_cache.key(6.0, 80_000.0, Ghv6Dof())
    assert trim_cache.key(6.0, 80_000.5, Ghv6Dof()) != base
    heavier = Ghv6Dof(GhvVehicle(weight_lb=202_000.0))
    assert trim_cache.key(6.0, 80_000.0, heavier) != base
    pushed = Ghv6Dof()
    pushed.force_ext_lbf = np.array([0.0, 0.0, 10.0])     # an exogenous force at t = 0
    assert trim_cache.key(6.0, 80_000.0, pushed) != base
    unstarted = Ghv6Dof()
    unstarted.inlet_unstarted = True
    assert trim_cache.key(6.0, 80_000.0, unstarted) != base

    class Modified(Ghv6Dof):
        pass

    assert trim_cache.key(6.0, 80_000.0, Modified()) is None   # may change derivatives: solved


def test_a_damaged_file_is_solved_again_and_replaced(store):
    solved = trim_level(6.0, 80_000.0)
    (path,) = store.glob("*.npz")
    path.write_bytes(b"not an npz file")
    again = trim_level(6.0, 80_000.0)
    assert _same(again, solved)
    assert trim_cache.load(path.stem) is not None and _same(trim_cache.load(path.stem), solved)
    assert not list(store.glob("*.tmp"))
