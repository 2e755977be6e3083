"""numpy's arithmetic as ``cell.numpy_rules`` reproduces it, rule by rule, against numpy
itself; the probe that decides whether the compiled air step may run; the cache's staleness
rule."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pytest

from dexlift.cell import numpy_rules as nr


def test_every_rule_reproduces_numpy_here():
    """On this machine the probe finds every rule exact (else the air step runs the numpy
    reference, correct but slower: this test then names the rule that moved)."""
    assert nr.NUMPY_RULES_MISSED == ()
    assert nr.NUMPY_RULES_EXACT


def test_the_probe_would_see_a_wrong_rule():
    """The probe's inputs tell the rules apart: the other product rule and the other |z|
    modes do not reproduce numpy on them, so a wrong choice cannot pass unseen."""
    a, b = nr.probe_factors(0)
    assert not np.array_equal(nr._cmul_row(a, b, not nr.NUMPY_FUSES_CMUL), a * b)
    for mode in {0, 1, 2} - {nr.NUMPY_CABS_MODE}:
        assert not np.array_equal(nr._cabs_row(a, mode), np.abs(a))


def test_the_probe_names_a_rule_that_misses(monkeypatch):
    """A rule whose compiled twin is off (here interp's, by one ulp) is named, and the rules
    are then not exact."""
    row = nr._interp_row
    monkeypatch.setattr(nr, "_interp_row", lambda *a: np.nextafter(row(*a), np.inf))
    assert nr.probe_numpy_rules()[2] == ("interp",)


@pytest.mark.parametrize("seed", [1, 2, 3])
def test_row_sums_are_numpys_for_every_length(seed):
    """Every length the kernel sums (0-128 real, 0-64 complex; magnitudes over 16 decades, so
    the order of additions shows), against np.add.reduce."""
    rng = np.random.default_rng(seed)
    r = rng.standard_normal(128) * 10.0 ** rng.integers(-8, 8, 128)
    z = (rng.standard_normal(64) + 1j * rng.standard_normal(64)) * 10.0 ** rng.integers(-8, 8, 64)
    for n in range(129):
        assert nr.pairwise_sum(r[:n]) == np.add.reduce(r[:n]), n
    for n in range(65):
        assert nr.pairwise_sum_complex(z[:n]) == np.add.reduce(z[:n]), n
    with pytest.raises(ValueError, match="more than 128"):
        nr.pairwise_sum(np.ones(129))


def test_interp_is_numpys_at_knots_flat_runs_and_outside():
    xp = np.array([-1.0, -0.5, 0.0, 0.0, 0.3, 0.3, 0.3, 0.8, 1.0])
    fp = np.array([2.0, 1.0, 1.0, 4.0, -2.0, -2.0, 5.0, 5.0, 0.5])
    x = np.concatenate([np.linspace(-1.5, 1.5, 301), xp, [np.nan, np.inf, -np.inf]])
    got = nr._interp_row(x, xp, fp, -9.0, 9.0)
    np.testing.assert_array_equal(got, np.interp(x, xp, fp, -9.0, 9.0))


def test_abs_product_and_unit_at_the_edges():
    """|z| of zeros, infinities, NaN, subnormals and huge parts; products of the same; exp(i
    phi) at the quarter turns and large angles."""
    edge = np.array([0.0, -0.0, 1e-310, -3e-320, 1e300, -1e308, np.inf, -np.inf, np.nan, 1.0])
    z = np.empty(edge.size ** 2, dtype=np.complex128)
    z.real = np.repeat(edge, edge.size)
    z.imag = np.tile(edge, edge.size)  # every pair, (finite, +-inf) among them
    np.testing.assert_array_equal(nr._cabs_row(z, nr.NUMPY_CABS_MODE), np.abs(z))
    w = z[::-1].copy()
    with np.errstate(all="ignore"):
        np.testing.assert_array_equal(nr._cmul_row(z, w, nr.NUMPY_FUSES_CMUL), z * w)
    phi = np.array([0.0, np.pi / 2, np.pi, -np.pi / 2, 1e6, -123.456, 2.0 ** 40])
    np.testing.assert_array_equal(nr._unit_row(phi), np.exp(1j * phi))


def _touch(path: Path, mtime: float) -> None:
    path.write_text("x")
    os.utime(path, (mtime, mtime))


def test_a_cache_older_than_the_rules_is_dropped(tmp_path):
    """numba's cache of a module that inlines the rules goes when the rules' source is newer,
    and stays when it is not; other modules' caches stay."""
    module, rules = tmp_path / "kernel.py", tmp_path / "rules.py"
    cache = tmp_path / "__pycache__"
    cache.mkdir()
    _touch(module, 1000.0)
    old = [cache / "kernel.step-40.py311.nbi", cache / "kernel.step-40.py311.1.nbc"]
    other = cache / "other.step-3.py311.nbi"
    for f in (*old, other):
        _touch(f, 2000.0)
    _touch(rules, 1500.0)
    assert nr.drop_stale_cache(module, [rules]) == 0
    assert all(f.exists() for f in old)
    _touch(rules, 3000.0)
    assert nr.drop_stale_cache(module, [rules]) == 2
    assert not any(f.exists() for f in old) and other.exists()
