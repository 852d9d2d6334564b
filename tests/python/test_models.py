"""The analyses later issues added, from Python (issue 13, "what later issues add"): roundness, lift-off,
the sphere test, bounds under model uncertainty and dynamic compensation. Each against an independent
reference: closed forms evaluated with numpy, SciPy (brentq, lsim), the numpy least squares of
tests/reference, or the C++ program's --json output."""
import os

import numpy as np
import pytest
import scipy.optimize
import scipy.signal

import scanbound as sb
from gilutil import run_beside_python


def H(wn, xi, w):
    return wn**2 / (wn**2 - w**2 + 2j * xi * wn * w)


def Hp(p, w):
    return H(p.natural_frequency_rad_s, p.damping_ratio, w)


# ---- roundness.hpp -----------------------------------------------------------------------------------------

def test_least_squares_circle_and_ront_against_numpy_lstsq(source_dir):
    ref = os.path.join(source_dir, "tests", "reference")
    prof = sb.load_closed_profile_csv(os.path.join(ref, "roundness_profile.csv"))
    row = np.loadtxt(os.path.join(ref, "roundness_lsc.csv"), delimiter=",", comments="#", skiprows=2, ndmin=2)[0]
    a, b, R = sb.least_squares_circle(prof)
    assert (a, b, R) == pytest.approx(tuple(row[1:4]), rel=1e-9, abs=1e-15)
    assert sb.ront(prof) == pytest.approx(row[4], rel=1e-9)
    theta, r = prof
    c = sb.least_squares_circle(theta, r)
    assert c.radius_m == pytest.approx(R, rel=1e-14)
    assert np.shares_memory(theta, prof.theta_rad)


def test_roundness_steady_state_and_filter_are_the_closed_forms():
    p = sb.probe_from_modal(160, 0.02)
    A, k, omega = 1e-6, 15, 2 * np.pi * 4.0
    prof = sb.harmonic_profile(10e-3, [sb.Harmonic(k, A)])
    r = sb.analyse_roundness(p, prof, speed_rad_s=omega, filter_upr=50, simulate=True)
    true, ind = r
    h = Hp(p, k * omega)
    a_k = np.exp(-np.pi * (np.sqrt(np.log(2) / np.pi) * k / 50) ** 2)
    # the profile's own uniform grid (the input, not the computation): peak-to-valley of the closed forms there
    theta = prof.theta_rad
    wave = lambda gain: np.ptp(A * np.real(gain * np.exp(1j * k * theta)))  # noqa: E731
    assert true.ront_m == pytest.approx(wave(1.0), rel=1e-9) and wave(1.0) == pytest.approx(2 * A, rel=1e-6)
    assert true.ront_filtered_m == pytest.approx(wave(a_k), rel=1e-9)
    assert ind.ront_m == pytest.approx(wave(h), rel=1e-9)
    assert r.dynamic_error_m == pytest.approx(wave(a_k * h) - wave(a_k), rel=1e-7)
    assert r.simulated.ront_filtered_m == pytest.approx(2 * A * a_k * abs(h), rel=2e-3)
    assert r.tangential_velocity_m_s == pytest.approx(omega * 10e-3, rel=1e-12)
    np.testing.assert_allclose(sb.roundness_transmission(np.array([15.0, 50.0]), 50.0),
                               np.exp(-np.log(2) * (np.array([15.0, 50.0]) / 50) ** 2), rtol=1e-14)
    with pytest.raises(sb.InputError, match="cutoff_upr|filter_upr"):
        sb.analyse_roundness(p, prof, speed_rad_s=omega, filter_upr=42)
    with pytest.raises(sb.InputError, match="speed_rad_s"):
        sb.analyse_roundness(p, prof, speed_rad_s=-1.0)


def test_plan_closed_profile_meets_the_closed_form_crossing():
    p = sb.probe_from_modal(160, 0.02)
    A, k, tol = 1e-6, 15, 0.05e-6
    prof = sb.harmonic_profile(10e-3, [sb.Harmonic(k, A)])
    plan = sb.plan_closed_profile(p, prof, tolerance_m=tol, max_speed_rad_s=200.0)
    speed, status = plan
    assert status == sb.ClosedPlanStatus.ok and not plan.limited_by_max_speed
    # the first crossing of 2 A (|H(j k Omega)| - 1) = tol, from SciPy
    f = lambda w: 2 * A * (abs(Hp(p, k * w)) - 1) - tol  # noqa: E731
    crossing = scipy.optimize.brentq(f, 1e-3, 0.7 * p.natural_frequency_rad_s / k, xtol=1e-12)
    assert speed == pytest.approx(crossing, rel=1.5e-2) and speed <= crossing * (1 + 1e-3)
    assert abs(plan.simulated_dynamic_error_m) <= tol


# ---- contact.hpp -------------------------------------------------------------------------------------------

def test_steady_contact_force_and_liftoff_velocity_against_scipy():
    p = sb.probe_from_modal(160, 0.02)
    c = sb.ContactModel(0.1, 10e-6)
    A, l = 40e-6, 2e-3
    v = np.linspace(0, 0.5, 11)
    F = lambda vel: 0.1 * (1 - A * np.abs(Hp(p, 2 * np.pi * vel / l) - 1) / 10e-6)  # noqa: E731
    np.testing.assert_allclose(sb.steady_min_contact_force(p, c, A, l, v), F(v), rtol=1e-12, atol=1e-15)
    lift, status = sb.liftoff_velocity(p, c, A, l)
    assert status == sb.LiftoffStatus.ok
    assert lift == pytest.approx(scipy.optimize.brentq(F, 1e-6, 0.5, xtol=1e-14), rel=1e-10)
    never = sb.liftoff_velocity(p, c, 0.1e-6, l)  # A |H - 1| <= A / (2 xi sqrt(1 - xi^2)) < delta0
    assert never.status == sb.LiftoffStatus.never and np.isinf(never.velocity_m_s)
    with pytest.raises(sb.InputError, match="probe.measuring_force"):
        sb.contact_model(p)


def test_simulate_contact_lifts_off_above_the_closed_form_velocity():
    p = sb.probe_from_modal(160, 0.02)
    c = sb.ContactModel(0.1, 10e-6)
    lift = sb.liftoff_velocity(p, c, 40e-6, 2e-3).velocity_m_s
    surface = sb.sine_surface(40e-6, 2e-3)
    fast = sb.simulate_contact(p, c, surface, sb.uniform_motion(2 * lift), length_m=20e-3)
    assert fast.status == sb.ContactStatus.lifted_off and fast.flights
    t, u = fast
    assert t.shape == u.shape == fast.force.shape and np.shares_memory(u, fast.u)
    assert fast.force.min() >= 0
    inside = (t > fast.flights[0].start_s + 1e-9) & (t < fast.flights[0].end_s - 1e-9)
    assert inside.any() and np.all(fast.force[inside] == 0)
    # in contact the indicated height is the probe's linear response: the contact force F0 (1 - (u - z)/delta0)
    contact = fast.force > 0
    np.testing.assert_allclose(fast.force[contact], 0.1 * (1 - (fast.u - fast.z)[contact] / 10e-6), rtol=1e-9, atol=1e-12)
    slow = sb.simulate_contact(p, c, surface, sb.accel_motion(0.05, 0.2 * lift), length_m=20e-3)
    assert slow.status == sb.ContactStatus.in_contact and slow.min_contact_force_n == pytest.approx(slow.force.min())
    with pytest.raises(sb.InputError, match="ContactOptions.time_step_s|time_step_s"):
        sb.simulate_contact(p, c, surface, sb.uniform_motion(0.1), length_m=1.0, time_step_s=1e-9)


# ---- sphere.hpp --------------------------------------------------------------------------------------------

def sphere_reference(source_dir):
    path = os.path.join(source_dir, "tests", "reference", "sphere_test.csv")
    with open(path) as f:
        rows = [l.strip().split(",") for l in f if l.strip() and not l.startswith("#")]
    return {r[0]: dict(zip(rows[0][1:], map(float, r[1:]))) for r in rows[1:]}


def test_sphere_test_against_the_scipy_prediction(source_dir):
    ref = sphere_reference(source_dir)["table1_300mm_s_uniform"]  # tests/reference/sphere_test.py (SciPy lsim)
    p = sb.probe_from_modal(160.0, 0.02)
    lobing = [sb.LobingHarmonic(3, 0.2e-6), sb.LobingHarmonic(5, 0.1e-6, 0.7)]
    r = sb.sphere_test(p, sb.SphereTestInput(velocity_m_s=0.3, lobing=lobing, keep_points=True))
    T, size = r
    assert T == pytest.approx(ref["form_range_m"], rel=2e-3)
    assert size == pytest.approx(ref["size_error_m"], rel=5e-4)
    assert r.inertial_offset_m == pytest.approx(0.3**2 / (12.5e-3 * p.natural_frequency_rad_s**2), rel=1e-12)
    pts = r.indicated_points_m
    assert pts.shape == (r.points, 3) and np.shares_memory(pts, r.indicated_points_m)
    radii = np.linalg.norm(pts - np.array(r.centre_m), axis=1)
    assert radii.max() - radii.min() == pytest.approx(T, rel=1e-9)
    assert [q.name for q in r.paths] == [q.name for q in sb.iso10360_5_paths()]
    with pytest.raises(sb.InputError, match="SphereTestInput.velocity_m_s"):
        sb.sphere_test(p, sb.SphereTestInput(velocity_m_s=-0.1))


def test_sphere_test_matches_the_cpp_program_and_plans(cli):
    p = sb.builtin_probe("paper-table1")
    r = sb.sphere_test(p, sb.SphereTestInput(velocity_m_s=0.1, lobing=[sb.LobingHarmonic(3, 0.2e-6)]))
    j = cli("--probe", "paper-table1", "sphere", "--velocity", "100mm/s", "--lobing", "3:0.2um")
    test = j.get("test", j)
    assert r.form_range_m == pytest.approx(test["form_range_m"], rel=1e-9)
    assert r.size_error_m == pytest.approx(test["size_error_m"], rel=1e-9)
    plan = sb.plan_sphere_test(p, sb.SphereTestInput(lobing=[sb.LobingHarmonic(3, 0.2e-6)]), mpe_m=1e-6,
                               max_velocity_m_s=0.5, grid_points=4, bisection_steps=4)
    v, status = plan
    assert status == sb.SpherePlanStatus.ok and plan.test.form_range_m <= 1e-6 and plan.test.velocity_m_s == v


# ---- bounds.hpp --------------------------------------------------------------------------------------------

def uncertain_probe():
    p = sb.probe_from_modal(160, 0.02)
    u = sb.ProbeUncertainty()
    u.natural_frequency_hz, u.damping_ratio = 3.0, 0.004
    p.uncertainty = u
    return p


@pytest.mark.parametrize("measure,kind", [("amplitude", lambda h: np.abs(h) - 1), ("form", lambda h: np.abs(h - 1))])
def test_deviation_bound_is_the_maximum_over_a_dense_grid(measure, kind):
    p = uncertain_probe()
    box = sb.uncertainty_box(p, 2.0)
    assert (box.natural_frequency_lo_hz, box.damping_ratio_hi) == pytest.approx((154.0, 0.028), rel=1e-12)
    f = np.linspace(box.natural_frequency_lo_hz, box.natural_frequency_hi_hz, 401)[:, None]
    xi = np.linspace(box.damping_ratio_lo, box.damping_ratio_hi, 401)[None, :]
    for omega in (0.5 * 2 * np.pi * 160, 0.98 * 2 * np.pi * 160, 1.5 * 2 * np.pi * 160):
        grid = np.abs(1e-6 * kind(H(2 * np.pi * f, xi, omega)))
        b, fb, xib = sb.steady_deviation_bound(p, box, measure, 1e-6, omega)
        assert b >= grid.max() * (1 - 1e-12) and b == pytest.approx(grid.max(), rel=1e-4)
        assert np.abs(1e-6 * kind(H(2 * np.pi * fb, xib, omega))) == pytest.approx(b, rel=1e-9)


def test_allowable_velocity_bound_is_the_least_over_the_box():
    p = uncertain_probe()
    box = sb.uncertainty_box(p, 2.0)
    v = sb.allowable_velocity_bound(p, box, "amplitude", 40e-6, 2e-3, 1e-6)
    models = [sb.allowable_velocity(sb.probe_at(p, f, xi), "amplitude", 40e-6, 2e-3, 1e-6).velocity_m_s
              for f in np.linspace(box.natural_frequency_lo_hz, box.natural_frequency_hi_hz, 9)
              for xi in np.linspace(box.damping_ratio_lo, box.damping_ratio_hi, 41)]
    assert v.status == sb.AllowableStatus.ok
    assert v.velocity_m_s <= min(models) * (1 + 1e-9) and v.velocity_m_s == pytest.approx(min(models), rel=1e-3)
    with pytest.raises(sb.InputError, match="Probe.uncertainty"):
        sb.uncertainty_box(sb.probe_from_modal(160, 0.02), 2.0)
    with pytest.raises(sb.InputError, match="coverage"):
        sb.uncertainty_box(p, 100.0)


# ---- compensate.hpp ----------------------------------------------------------------------------------------

def test_compensate_recovers_a_profile_scipy_lsim_filtered():
    p = sb.builtin_probe("paper-table1")
    wn, xi = p.natural_frequency_rad_s, p.damping_ratio
    dt = 1e-4
    t = np.arange(4096) * dt
    z = 5e-6 * np.sin(2 * np.pi * 60 * t) + 2e-6 * np.sin(2 * np.pi * 130 * t)
    # z(0) = 0: the zero state is the equilibrium; lsim's linear interpolation is the engine's FOH input
    _, y, _ = scipy.signal.lsim(([wn**2], [1, 2 * xi * wn, wn**2]), z, t, interp=True)
    y = y + np.random.default_rng(5).normal(0, 5e-9, t.size)
    before = np.max(np.abs(y - z)[300:-300])
    for method in ("wiener", "rts"):
        r = sb.compensate(p, t, y, method=method)
        z_hat, band = r
        e = max(r.edge_samples, 300)
        err = np.max(np.abs(z_hat - z)[e:-e])
        assert err < before / 20, (method, err, before)
        assert r.method == getattr(sb.CompensationMethod, method) and band.shape == z.shape
        assert np.shares_memory(z_hat, r.z_m) and r.noise_rms_m == pytest.approx(5e-9, rel=0.3)
    noise = np.random.default_rng(6).normal(0, 2e-8, 4096)
    assert sb.estimate_noise_rms(sb.make_uniform_signal(t, noise)) == pytest.approx(2e-8, rel=0.1)
    with pytest.raises(sb.InputError, match="CompensationInput.method"):
        sb.compensate(p, t, y, method="inverse")
    with pytest.raises(sb.InputError):
        sb.compensate(p, t[:10], y[:10])


@pytest.mark.parametrize("name", ["sphere_test", "analyse_roundness", "compensate"])
def test_long_analyses_release_the_gil(name):
    # While the analysis runs in a thread the main thread keeps executing Python: it could not if the call
    # held the GIL.
    p = sb.probe_from_modal(160, 0.02)
    calls = {
        "sphere_test": lambda: sb.sphere_test(p, sb.SphereTestInput(velocity_m_s=0.1, time_step_s=2e-5)),
        "analyse_roundness": lambda: sb.analyse_roundness(
            p, sb.harmonic_profile(10e-3, [sb.Harmonic(15, 1e-6)], 1 << 16), speed_rad_s=0.5),
        # 2^18 samples: about 70 ms on an idle machine (2^16 took 18.5 ms there, too short to observe)
        "compensate": lambda: sb.compensate(p, np.arange(1 << 18) * 1e-5, np.sin(np.arange(1 << 18) * 1e-3) * 1e-6,
                                            method="rts"),
    }
    a, b, inside = run_beside_python(calls[name])
    assert b - a > 0.02, b - a
    assert len(inside) >= 3
