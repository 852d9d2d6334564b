"""simulate and the FOH filter from Python: values against SciPy's lsim and the C++ program, zero-copy
outputs, input shapes, the GIL."""

import numpy as np
import pytest
import scipy.signal

import scanbound as sb
from gilutil import run_beside_python


def probe_tf(p):
    wn, xi = p.natural_frequency_rad_s, p.damping_ratio
    return scipy.signal.lti([wn**2], [1.0, 2 * xi * wn, wn**2])


@pytest.mark.parametrize("motion", [sb.uniform_motion(0.03), sb.accel_motion(0.2, 0.06)], ids=["uniform", "accel"])
def test_simulate_matches_scipy_lsim_foh(motion):
    # The library discretises exactly for input linear between samples (first-order hold); lsim with
    # interp=True does the same through its own matrix exponential. The sine starts at z = 0, so the
    # library's equilibrium start [u_0, 0] is SciPy's zero state.
    p = sb.builtin_probe("paper-table1")
    s = sb.parse_surface_spec("paper-sine")
    r = sb.simulate(p, s, motion)
    t, z_m = r
    _, y, _ = scipy.signal.lsim(probe_tf(p), r.z, t, interp=True)
    assert np.max(np.abs(z_m - y)) < 1e-9 * 40e-6
    assert np.max(np.abs(r.e - (y - r.z))) < 1e-9 * 40e-6
    assert r.max_abs_deviation_m == pytest.approx(np.max(np.abs(y - r.z)), rel=1e-6)


def test_simulate_equals_the_cpp_program(cli):
    r = sb.simulate(sb.builtin_probe("paper-table1"), sb.parse_surface_spec("paper-sine"), sb.uniform_motion(0.03))
    j = cli("--probe", "paper-table1", "simulate", "--surface", "paper-sine", "--motion", "uniform:velocity=30mm/s")
    assert r.samples == j["samples"]
    for key in ("duration_s", "time_step_s", "max_abs_deviation_m", "max_abs_deviation_position_m", "rms_deviation_m"):
        assert getattr(r, key) == pytest.approx(j[key], rel=1e-12, abs=0), key
    assert sb.to_json(r)["max_abs_deviation_m"] == j["max_abs_deviation_m"]


def test_simulate_against_the_closed_form_from_rest():
    # z = A sin(w t) from rest (z_m(0) = 0, dz_m/dt(0) = 0): the library's closed form; the simulation starts
    # at the equilibrium of z(0) = 0, i.e. from rest too.
    p = sb.probe_from_modal(160, 0.05)
    r = sb.simulate(p, sb.sine_surface(40e-6, 2e-3, length_m=4e-3), sb.uniform_motion(0.05), time_step_s=2e-6)
    w = 2 * np.pi * 0.05 / 2e-3
    exact = sb.sine_response_from_rest(p, 40e-6, w, r.t)
    assert np.max(np.abs(r.z_m - exact)) < 1e-4 * 40e-6


def test_result_arrays_are_views_of_the_result():
    r = sb.simulate(sb.builtin_probe("paper-table1"), sb.parse_surface_spec("paper-sine"), sb.uniform_motion(0.03))
    t = r.t
    assert t.base is r and not t.flags.owndata
    assert np.shares_memory(t, r.timepts) and np.shares_memory(r.z_m, r.outputs) and np.shares_memory(r.z, r.inputs)
    assert not np.shares_memory(r.t, r.x)
    del r
    assert t.size > 1000 and t[0] == 0.0  # the view keeps the result alive


def test_function_outputs_are_owned_by_a_capsule_and_not_copied():
    sys = sb.discretize_foh(sb.probe_from_modal(160, 0.02), 1e-5)
    y = sb.filter_foh(sys, np.linspace(0, 1, 1000))
    assert type(y.base).__name__ == "PyCapsule" and y.flags.c_contiguous and y.dtype == np.float64
    h = sb.sine_surface(1e-6, 1e-3).heights(np.linspace(0, 1e-3, 11))
    assert type(h.base).__name__ == "PyCapsule"


def test_outputs_written_in_place_alias_the_input():
    x = np.linspace(0, 2e-3, 101)
    expected = 40e-6 * np.sin(2 * np.pi * x / 2e-3)
    out = sb.sine_surface(40e-6, 2e-3).heights(x, out=x)
    assert out is x and np.shares_memory(out, x)
    np.testing.assert_allclose(x, expected, rtol=0, atol=1e-18)
    u = np.ones(50)
    y = sb.filter_foh(sb.discretize_foh(sb.probe_from_modal(160, 0.02), 1e-5), u, out=u)
    assert y is u
    np.testing.assert_allclose(u, 1.0, rtol=1e-12)  # the step response of the equilibrium: stays at 1


def test_input_shapes_and_non_contiguous_slices():
    s = sb.sine_surface(40e-6, 2e-3)
    x = np.linspace(0, 4e-3, 201)
    ref = s.heights(x)
    np.testing.assert_array_equal(s.heights(x.reshape(1, -1)), ref)
    np.testing.assert_array_equal(s.heights(x.reshape(-1, 1)), ref)
    np.testing.assert_array_equal(s.heights(x[::2]), ref[::2])  # a strided view, converted once
    np.testing.assert_array_equal(s.heights(list(x)), ref)
    np.testing.assert_array_equal(s.heights(x.astype(np.float32)), s.heights(x.astype(np.float32).astype(float)))
    with pytest.raises(sb.InputError, match=r"x 'shape \(2, 3\)' must be one-dimensional"):
        s.heights(np.zeros((2, 3)))
    with pytest.raises(sb.InputError, match="out"):
        s.heights(x, out=np.zeros(201, dtype=np.float32))
    with pytest.raises(sb.InputError, match="out"):
        s.heights(x, out=np.zeros(200))
    # slope and curvature keep the input's shape
    assert s.slope(x.reshape(1, -1)).shape == (1, 201)
    assert isinstance(s.slope(0.0), float)


def test_sampled_profile_from_numpy():
    x = np.linspace(0, 10e-3, 2001)
    z = 40e-6 * np.sin(2 * np.pi * x / 2e-3)
    s = sb.sampled_surface(x[None, :], z[None, :])
    xs, zs = s.sampled()
    np.testing.assert_array_equal(xs, x)
    assert not np.shares_memory(xs, x)  # the surface keeps its own copy (documented)
    r = sb.simulate(sb.builtin_probe("paper-table1"), s, sb.uniform_motion(0.03))
    r_sine = sb.simulate(sb.builtin_probe("paper-table1"), sb.parse_surface_spec("paper-sine"), sb.uniform_motion(0.03))
    assert r.max_abs_deviation_m == pytest.approx(r_sine.max_abs_deviation_m, rel=2e-3)


def test_simulate_errors_name_the_field():
    p, s = sb.builtin_probe("paper-table1"), sb.parse_surface_spec("paper-sine")
    with pytest.raises(sb.InputError) as e:
        sb.simulate(p, s, sb.uniform_motion(0.03), time_step_s=-1.0)
    assert isinstance(e.value, ValueError) and "time_step" in e.value.parameter
    with pytest.raises(ValueError, match="velocity"):
        sb.uniform_motion(-0.03)


def test_function_surface_runs_inside_the_released_gil():
    f = sb.function_surface(lambda x: 40e-6 * np.sin(2 * np.pi * x / 2e-3),
                            lambda x: 40e-6 * 2 * np.pi / 2e-3 * np.cos(2 * np.pi * x / 2e-3),
                            lambda x: -40e-6 * (2 * np.pi / 2e-3) ** 2 * np.sin(2 * np.pi * x / 2e-3),
                            shortest_feature_m=2e-3, length_m=10e-3, period_m=2e-3)
    p = sb.builtin_probe("paper-table1")
    r = sb.simulate(p, f, sb.uniform_motion(0.03))
    r_sine = sb.simulate(p, sb.parse_surface_spec("paper-sine"), sb.uniform_motion(0.03))
    assert r.max_abs_deviation_m == pytest.approx(r_sine.max_abs_deviation_m, rel=1e-9)

    def bad(x):
        raise RuntimeError("from the height function")

    with pytest.raises(RuntimeError, match="from the height function"):
        sb.simulate(p, sb.function_surface(bad, bad, bad, shortest_feature_m=1e-3, length_m=1e-3), sb.uniform_motion(0.03))


def test_simulate_releases_the_gil():
    # While a long simulation runs in a thread, the main thread keeps executing Python: it could not if the
    # call held the GIL.
    p, s = sb.builtin_probe("paper-table1"), sb.sine_surface(40e-6, 2e-3)
    a, b, inside = run_beside_python(
        lambda: sb.simulate(p, s, sb.uniform_motion(0.03), length_m=0.2, time_step_s=1e-6, keep_series=False))
    assert b - a > 0.02
    assert len(inside) >= 3
