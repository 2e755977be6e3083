"""The compiled air step (``cell.air_kernel``) against its oracle, the numpy reference
(``AirField.step_reference``): the same forces bit for bit, on random states and over a
whole simulated lift; and the kernel runs where it should (counted), the reference where it
should not."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from dexlift.cell import air_field
from dexlift.cell.air_field import MAX_LINKS, AirField
from dexlift.cell.air_laws import jet_force_bound_N
from dexlift.cell.lift_sim import LiftOptions, simulate_lift
from dexlift.cell.scenario import Scenario, load_scenario
from dexlift.cell.scenario_settings import air_kernel_choice
from dexlift.cell.strip import Strip
from dexlift.cell.study_trials import nominal_path, placement_noise

C = Scenario().air()


@pytest.fixture
def kernel_calls(monkeypatch) -> list[bool]:
    """The compiled kernel's calls: one entry per call, whether it found the state finite
    (and so computed the forces the step returns)."""
    calls: list[bool] = []
    kernel = air_field.air_step

    def counted(*args):
        out = kernel(*args)
        calls.append(bool(out[5]))
        return out

    monkeypatch.setattr(air_field, "air_step", counted)
    return calls


class _Chain:
    """A strip's handles as the air field reads them (N links, thickness, width), with the
    strip's own planar kinematics."""

    planar_kinematics = Strip.planar_kinematics

    def __init__(self, n: int, thickness: float = 0.4e-3) -> None:
        self.num_links, self.thickness_m, self.width_m = n, thickness, 0.05
        self.lengths_m = np.full(n, 0.2 / n)


def _random_state(rng: np.random.Generator, K: int, N: int) -> tuple[np.ndarray, ...]:
    """K strips near K grippers, at random: each strip's root along its gripper's x_T, its
    joints bent a little (a few more, peeling), its gripped edge (last node) within about
    +-10 mm of the face centre along x_T and +-0.6 mm across; the grippers' axes at random
    angles, z_T = +-i x_T."""
    theta = rng.uniform(-np.pi, np.pi, K)
    x_T = np.exp(1j * theta)
    z_T = x_T * (1j if rng.random() < 0.5 else -1j)
    Q = np.zeros((K, N + 2))
    Q[:, :2] = rng.normal(0.0, 0.1, (K, 2))
    Q[:, 2] = theta + rng.normal(0.0, 0.05, K)
    Q[:, 3:] = rng.normal(0.0, 0.02, (K, N - 1)) + rng.normal(0.0, 0.3, (K, N - 1)) * (
        rng.random((K, N - 1)) < 0.1)
    _, nodes, _ = _Chain(N).planar_kinematics(Q)
    p_STc = nodes[:, -1] + rng.normal(0.0, 0.01, K) * x_T + rng.normal(0.0, 0.6e-3, K) * z_T
    p_SG = p_STc + 0.03 * z_T
    y_SG = rng.normal(0.0, 0.01, K)
    return Q, x_T, z_T, p_STc, p_SG, y_SG


def _field(N: int, K: int, *, porous: bool, redirect: bool, constants=C,
           release: tuple[float, float] | None = None) -> AirField:
    return AirField(constants=constants, strip=_Chain(N), pressure_kpa=120.0,  # type: ignore
                    porous=porous, redirect=redirect, t_air_on_s=0.1, duration_s=5.0,
                    seeds=list(range(K)), release=release)


def _same(a, b) -> None:
    assert (a is None) == (b is None)
    if a is None:
        return
    np.testing.assert_array_equal(a.total, b.total)
    np.testing.assert_array_equal(a.gen, b.gen)
    np.testing.assert_array_equal(a.moment, b.moment)
    assert (a.reaction_S is None) == (b.reaction_S is None)
    if a.reaction_S is not None:
        np.testing.assert_array_equal(a.reaction_S, b.reaction_S)


@pytest.mark.parametrize("N", [5, 20, 50, MAX_LINKS])
@pytest.mark.parametrize("porous", [False, True])
@pytest.mark.parametrize("redirect", [False, True])
def test_the_compiled_step_is_the_reference_bit_for_bit(N, porous, redirect, kernel_calls):
    """Random states of 3 strips at times in the valve's ramp, at full pressure and in a
    release: the same link forces, generalized forces and reactions, to the last bit, from the
    kernel (every step with the air on ran it)."""
    rng = np.random.default_rng(N + 2 * porous + 4 * redirect)
    field = _field(N, 3, porous=porous, redirect=redirect, release=(3.0, 4.0))
    sucked = 0
    for t in (0.05, 0.1 + 0.3 * C.valve_ramp_s, 1.0, 2.5, 3.7):
        for _ in range(25):
            state = _random_state(rng, 3, N)
            ref = field.step_reference(*state, t)
            _same(field.step(*state, t), ref)
            sucked += ref is not None and ref.reaction_S is not None
    assert sucked > 50  # the suction branch ran (not only the jet)
    assert kernel_calls == [True] * 100  # 4 of the 5 times have the air on, 25 states each


def test_the_clipped_jet_and_a_fully_redirected_one_match_too(kernel_calls):
    """The jet's momentum bound binding (a drag coefficient x 1000, no turbulence: the jet on
    a side sums to the bound) and no jet at all (G2 sending all of it away): the same forces."""
    rng = np.random.default_rng(7)
    strong = dataclasses.replace(C, drag_coefficient=1000.0 * C.drag_coefficient,
                                 turbulence_intensity=0.0)
    away = dataclasses.replace(C, g2_redirected_fraction=1.0)
    bound = jet_force_bound_N(120.0, strong)
    clipped = 0
    for constants, redirect in ((strong, False), (away, True)):
        field = _field(20, 3, porous=False, redirect=redirect, constants=constants)
        for _ in range(40):
            state = _random_state(rng, 3, 20)
            _same(field.step(*state, 1.0), field.step_reference(*state, 1.0))
            if constants is strong:
                e, nodes, centres = _Chain(20).planar_kinematics(state[0])
                out = field.link_forces(e, nodes, centres, *state[1:4], 1.0)
                assert out is not None
                s = ((centres - state[3][:, None]) * state[1].conjugate()[:, None]).real
                for side in (s > 0.0, s < 0.0):
                    side_total = np.abs(np.where(side, out[1], 0.0).sum(axis=1))
                    clipped += int(np.isclose(side_total, bound, rtol=1e-9).sum())
    assert clipped > 10  # the bound did bind
    assert kernel_calls == [True] * 80


def test_longer_strips_no_supply_flow_and_a_nan_state_run_the_reference(kernel_calls):
    """More than MAX_LINKS links and a porous leak with no supply flow: the reference's
    result, the kernel not called; a state with a NaN: the kernel finds it not finite, and
    the reference's result (NaN where it gives NaN) is returned."""
    rng = np.random.default_rng(3)
    field = _field(MAX_LINKS + 6, 2, porous=True, redirect=False)
    state = _random_state(rng, 2, MAX_LINKS + 6)
    _same(field.step(*state, 1.0), field.step_reference(*state, 1.0))
    no_flow = _field(20, 2, porous=True, redirect=False,
                     constants=dataclasses.replace(C, flow_scale=0.0))
    state = _random_state(rng, 2, 20)
    _same(no_flow.step(*state, 1.0), no_flow.step_reference(*state, 1.0))
    field = _field(20, 2, porous=False, redirect=False)
    assert kernel_calls == []
    for i, name in enumerate(("Q", "x_T", "z_T", "p_STc", "p_SG", "y_SG")):
        bad = [v.copy() for v in state]
        bad[i][1 if i else (1, 7)] = np.nan if i % 2 else np.inf
        with np.errstate(all="ignore"):  # the reference computes with the NaN / inf
            out = field.step(*bad, 1.0)
            ref = field.step_reference(*bad, 1.0)
        assert out is not None, name
        w = np.zeros((2, 6)) if out.reaction_S is None else out.reaction_S
        rows = [np.concatenate([out.total[k].view(np.float64), out.gen[k], w[k]])
                for k in (0, 1)]
        assert np.isfinite(rows[0]).all() and not np.isfinite(rows[1]).all(), name
        _same(out, ref)
    assert kernel_calls == [False] * 6  # the kernel saw each, and the reference answered


def test_the_reference_runs_where_the_rules_or_the_first_check_fail(monkeypatch, kernel_calls):
    """Where the probe found a rule that does not reproduce numpy, the kernel is not called;
    where a field's first compiled step differs from the reference (a stale cache, say), a
    warning, the reference's result, and the reference from then on."""
    rng = np.random.default_rng(5)
    state = _random_state(rng, 2, 20)
    monkeypatch.setattr(air_field, "NUMPY_RULES_EXACT", False)
    field = _field(20, 2, porous=False, redirect=False)
    _same(field.step(*state, 1.0), field.step_reference(*state, 1.0))
    assert kernel_calls == []
    monkeypatch.setattr(air_field, "NUMPY_RULES_EXACT", True)
    monkeypatch.setattr(air_field, "_kernel_trusted", True)
    kernel = air_field.air_step

    def off_by_one_ulp(*args):
        f, gen, w_S, moments, any_reaction, finite = kernel(*args)
        return f, np.nextafter(gen, np.inf), w_S, moments, any_reaction, finite

    monkeypatch.setattr(air_field, "air_step", off_by_one_ulp)
    field = _field(20, 2, porous=False, redirect=False)
    with pytest.warns(RuntimeWarning, match="differs from its numpy reference"):
        out = field.step(*state, 1.0)
    _same(out, field.step_reference(*state, 1.0))
    assert not air_field._kernel_trusted
    later = _field(20, 2, porous=False, redirect=False)
    state = _random_state(rng, 2, 20)
    _same(later.step(*state, 1.0), later.step_reference(*state, 1.0))


def test_a_state_of_the_wrong_shape_is_refused():
    """The kernel reads its arrays unchecked, so the step checks their shapes first."""
    field = _field(20, 2, porous=False, redirect=False)
    Q, *frames = _random_state(np.random.default_rng(4), 2, 20)
    with pytest.raises(ValueError, match=r"expected Q of shape \(2, 22\)"):
        field.step(Q[:, :-1], *frames, 1.0)
    with pytest.raises(ValueError, match="frames of shape"):
        field.step(Q, frames[0][:1], *frames[1:], 1.0)


def test_the_kernel_choice_is_checked(monkeypatch, tmp_path, capsys):
    """The argument or DEXLIFT_AIR_KERNEL, one of compiled and numpy; anything else is bad
    input naming which, and the command line refuses it before it runs (exit 2, one line)."""
    from dexlift.cell.cli.main import main
    from dexlift.planning.errors import InputError

    assert air_kernel_choice("numpy") == "numpy"
    monkeypatch.setenv("DEXLIFT_AIR_KERNEL", "numpy")
    assert air_kernel_choice() == "numpy"
    monkeypatch.delenv("DEXLIFT_AIR_KERNEL")
    assert air_kernel_choice() == "compiled"
    with pytest.raises(InputError,
                       match=r"^kernel: expected one of compiled, numpy, got 'fortran'$"):
        air_kernel_choice("fortran")
    monkeypatch.setenv("DEXLIFT_AIR_KERNEL", "fortran")
    with pytest.raises(InputError, match=r"^DEXLIFT_AIR_KERNEL: expected one of compiled, numpy"):
        air_kernel_choice()
    out = tmp_path / "path.csv"
    assert main(["path", "--material", "2", "--method", "T2", "-o", str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "DEXLIFT_AIR_KERNEL: expected one of compiled, numpy" in err[0]
    assert not out.exists()


def test_a_whole_lift_is_the_same_with_either_kernel(monkeypatch, kernel_calls):
    """A planar study lift (10 links, material 3, method A, 150 kPa: suction, the rim jet and
    the stiction's ties all act) gives the same samples, bit for bit, the numpy run without
    the kernel and the compiled one with it."""
    sc = load_scenario(name="study").with_simulation(num_links=10)
    dx = placement_noise(sc, 2)[0]
    samples = []
    for kernel in ("numpy", "compiled"):
        monkeypatch.setenv("DEXLIFT_AIR_KERNEL", kernel)
        r = simulate_lift(material=sc.material_of(3), method="A", pressure_kpa=150.0, seed=2,
                          scenario=sc, path=nominal_path(sc, 3, "A", dx),
                          options=LiftOptions(stop_when_dropped=True, visuals=False))
        samples.append(r.samples)
        calls, kernel_calls[:] = list(kernel_calls), []
        assert (len(calls) > 1000 and all(calls)) if kernel == "compiled" else calls == []
    assert len(samples[0]) > 100
    assert samples[0].equals(samples[1])
