"""The analyses from Python: curve and allowable velocity, acceleration curve, spectra, sweep, identification,
plan; each against a closed form, SciPy or the C++ program, and their error cases and statuses."""
import numpy as np
import pytest
import scipy.signal

import scanbound as sb


def H(p, w):
    wn, xi = p.natural_frequency_rad_s, p.damping_ratio
    return wn**2 / (wn**2 - w**2 + 2j * xi * wn * w)


def test_curve_against_the_closed_form():
    p = sb.builtin_probe("paper-table1")
    c = sb.velocity_amplitude_curve(p, amplitude_m=40e-6, spacing_m=2e-3, points=500)
    v, amp = c
    h = H(p, 2 * np.pi * v / 2e-3)
    np.testing.assert_allclose(amp, 40e-6 * np.abs(h), rtol=1e-12)
    np.testing.assert_allclose(c.form_deviation_m, 40e-6 * np.abs(h - 1), rtol=1e-10)
    np.testing.assert_allclose(c.phase_rad, np.angle(h), rtol=1e-10, atol=1e-14)
    assert np.shares_memory(c.points, c.velocity_m_s) and c.velocity_m_s.base is c
    assert c.points.dtype == sb.curve_point_dtype() and len(c) == 500
    np.testing.assert_array_equal(c.points["amplitude_m"], amp)


def test_allowable_velocity_is_the_root_and_matches_the_cpp_program(cli):
    p = sb.builtin_probe("paper-table1")
    a = sb.allowable_velocity(p, "amplitude", 40e-6, 2e-3, 1e-6)
    v, status = a
    assert status == sb.AllowableStatus.ok
    dev = lambda vel: 40e-6 * (np.abs(H(p, 2 * np.pi * vel / 2e-3)) - 1)  # noqa: E731
    assert dev(v) == pytest.approx(1e-6, rel=1e-9)
    assert dev(0.99 * v) < 1e-6
    j = cli("--probe", "paper-table1", "curve", "--amplitude", "40um", "--spacing", "2mm", "--tolerance", "1um")
    assert v == pytest.approx(j["allowable_velocity_m_s"], rel=1e-12)
    unbounded = sb.allowable_velocity(sb.probe_from_modal(160, 0.9), "amplitude", 40e-6, 2e-3, 50e-6)
    assert unbounded.status == sb.AllowableStatus.unbounded and np.isinf(unbounded.velocity_m_s)


def test_steady_deviation_is_vectorised():
    p = sb.probe_from_modal(160, 0.02)
    w = np.linspace(0, 2000, 7)
    np.testing.assert_allclose(sb.steady_deviation(p, sb.DeviationMeasure.form, 1e-6, w), 1e-6 * np.abs(H(p, w) - 1),
                               rtol=1e-12, atol=1e-24)
    with pytest.raises(sb.InputError, match="measure 'forms'"):
        sb.steady_deviation(p, "forms", 1e-6, 1.0)


def test_frequency_response_like_python_control():
    p = sb.probe_from_modal(160, 0.02)
    omega = np.logspace(1, 4, 50)
    mag, phase, w = sb.frequency_response(p, omega)
    np.testing.assert_allclose(mag, np.abs(H(p, omega)), rtol=1e-12)
    np.testing.assert_allclose(phase, np.angle(H(p, omega)), rtol=1e-12)
    _, h_scipy = scipy.signal.freqs([p.natural_frequency_rad_s**2],
                                    [1, 2 * p.damping_ratio * p.natural_frequency_rad_s, p.natural_frequency_rad_s**2],
                                    worN=omega)
    np.testing.assert_allclose(sb.frequency_response(p, omega).response, h_scipy, rtol=1e-12)


def test_acceleration_curve_matches_the_cpp_program(cli):
    p = sb.builtin_probe("paper-table1")
    c = sb.acceleration_amplitude_curve(p, [0.05, 0.2])
    a, d = c
    np.testing.assert_array_equal(a, [0.05, 0.2])
    j = cli("--probe", "paper-table1", "accel", "--amplitude", "40um", "--spacing", "2mm", "--velocity", "60mm/s",
            "--acceleration", "50mm/s^2", "--acceleration", "200mm/s^2")
    assert [pt["delta_amplitude_m"] for pt in j["points"]] == pytest.approx(list(d), rel=1e-12)
    peaks = c.points[0].all_peaks
    assert peaks.dtype.names == ("index", "position_m", "velocity_m_s", "indicated_height_m")
    assert np.all(np.diff(peaks["position_m"]) > 0)


def test_period_peaks_of_a_uniform_scan_approach_the_steady_amplitude():
    p = sb.builtin_probe("paper-table1")
    r = sb.simulate(p, sb.sine_surface(40e-6, 2e-3, length_m=40e-3), sb.uniform_motion(0.03))
    peaks = sb.period_peaks(r, 2e-3)
    assert type(peaks.base).__name__ == "PyCapsule"
    steady = 40e-6 * abs(H(p, 2 * np.pi * 0.03 / 2e-3))
    assert peaks["indicated_height_m"][-1] == pytest.approx(steady, rel=2e-3)


def test_amplitude_spectrum_psd_and_spectrogram():
    dt, f0, A = 1e-4, 123.4, 3e-6
    t = np.arange(20000) * dt
    x = A * np.sin(2 * np.pi * f0 * t)
    s = sb.amplitude_spectrum(x, dt, window="flat-top")
    f, amp = s
    assert f.shape == amp.shape and s.frequency_hz.base is s
    assert s.dominant.frequency_hz == pytest.approx(f0, rel=1e-6)
    assert s.dominant.amplitude == pytest.approx(A, rel=1e-4)
    # the same as SciPy's periodogram of the flat-top window, read as an amplitude at the peak bin
    fs, pxx = scipy.signal.periodogram(x, 1 / dt, window="flattop", scaling="spectrum")
    k = np.argmax(pxx)
    assert amp[np.argmin(np.abs(f - fs[k]))] == pytest.approx(np.sqrt(2 * pxx[k]), rel=1e-6)
    psd = sb.welch_psd(x, dt, segment_length=1024)
    fp, pp = psd
    assert np.sum(pp) * psd.bin_spacing_hz == pytest.approx(A**2 / 2, rel=1e-2)
    _, p_scipy = scipy.signal.welch(x, 1 / dt, window="hann", nperseg=1024, noverlap=512, detrend="constant")
    np.testing.assert_allclose(pp, p_scipy, rtol=1e-6, atol=1e-9 * np.max(p_scipy))
    g = sb.spectrogram(x, dt, segment_length=512)
    ts, fg, ag = g
    assert ag.shape == (g.frames, g.bins) == (ts.size, fg.size) and ag.base is g
    assert np.all(np.abs(fg[np.argmax(ag, axis=1)] - f0) <= 1 / (512 * dt))
    with pytest.raises(sb.InputError):
        sb.amplitude_spectrum(x[:1], dt)
    with pytest.raises(sb.InputError, match="window"):
        sb.amplitude_spectrum(x, dt, window="triangle")


def test_spectrum_sweep_against_the_closed_form():
    p = sb.builtin_probe("paper-table1")
    r = sb.spectrum_sweep(p, [0.05, 0.2], periods=16)
    v, a = r
    np.testing.assert_allclose(a, 40e-6 * np.abs(H(p, 2 * np.pi * v / 2e-3)), rtol=2e-3)
    assert r.points["samples"].dtype == np.uint64 and np.shares_memory(r.points, r.velocity_m_s)


def decay(fn=160.0, xi=0.02, fs=5000.0, n=4000, noise=2e-9, seed=1):
    t = np.arange(n) / fs
    wn = 2 * np.pi * fn
    z = 5e-6 * np.exp(-xi * wn * t) * np.cos(wn * np.sqrt(1 - xi**2) * t)
    return t, z + np.random.default_rng(seed).normal(0, noise, n)


def test_identify_free_decay_recovers_the_parameters():
    t, z = decay()
    r = sb.identify_free_decay(t, z)
    assert r.status == sb.IdentifyStatus.ok and r.has_estimate()
    f_n, xi = r
    assert abs(f_n - 160.0) < 5 * r.natural_frequency_uncertainty_hz + 1e-3
    assert abs(xi - 0.02) < 5 * r.damping_ratio_uncertainty + 1e-5
    np.testing.assert_allclose(r.model(t[r.segment.start_index:r.segment.end_index]),
                               z[r.segment.start_index:r.segment.end_index], atol=2e-8)
    probe = sb.identified_probe(r, "mine")
    assert probe.name == "mine" and probe.uncertainty is not None
    assert sb.to_json(r)["status"] == "ok"


def test_identify_statuses_are_not_exceptions():
    t = np.arange(4000) / 5000.0
    noise = np.random.default_rng(2).normal(0, 1e-6, t.size)
    r = sb.identify_free_decay(sb.make_uniform_signal(t, noise))
    assert r.status != sb.IdentifyStatus.ok and r.message
    with pytest.raises(sb.InputError, match="IdentifyResult.status"):
        sb.identified_probe(r)
    with pytest.raises(sb.InputError, match="IdentifyOptions.min_cycles"):
        sb.identify_free_decay(*decay(), min_cycles=-1)


def test_plan_is_verified_by_scipy_lsim_and_matches_the_cpp_program(cli):
    p = sb.builtin_probe("paper-table1")
    s = sb.parse_surface_spec("paper-sine")
    plan = sb.plan_scan(p, s, tolerance_m=1e-6, baselines=False)
    x, v = plan
    assert plan.status == sb.PlanStatus.ok and x.base is plan and v.shape == x.shape
    # Independent check: sample the plan's motion, the surface under it, and run it through SciPy.
    motion = plan.motion()
    t = np.arange(0, plan.scan_time_s, 2e-5)
    z = s.heights(motion.positions(t))
    wn, xi = p.natural_frequency_rad_s, p.damping_ratio
    _, y, _ = scipy.signal.lsim(([wn**2], [1, 2 * xi * wn, wn**2]), z, t, interp=True)
    assert np.max(np.abs(y - z)) <= 1e-6 * 1.01
    j = cli("--probe", "paper-table1", "plan", "--surface", "paper-sine", "--tolerance", "1um")
    assert plan.scan_time_s == pytest.approx(j["scan_time_s"], rel=1e-3)


def test_plan_infeasible_is_a_status_and_bad_input_an_input_error():
    p = sb.builtin_probe("paper-table1")
    s = sb.parse_surface_spec("paper-sine")
    plan = sb.plan_scan(p, s, tolerance_m=1e-9, min_velocity_m_s=0.1, max_velocity_m_s=0.2, baselines=False)
    assert plan.status == sb.PlanStatus.infeasible and plan.remedies and "PlanInput." in plan.message
    with pytest.raises(sb.InputError) as e:
        sb.plan_scan(p, s, tolerance_m=-1e-6)
    assert e.value.parameter == "PlanInput.tolerance_m" and str(e.value).startswith("PlanInput.tolerance_m")
    with pytest.raises(sb.InputError, match="verify_against"):
        sb.plan_scan(p, s, verify_against="nowhere")


def test_probes_from_every_source(source_dir, tmp_path):
    modal = sb.probe_from_modal(160, 0.02)
    tf = sb.probe_from_transfer_function(1.0, 1.0, 2 * 0.02 * modal.natural_frequency_rad_s,
                                         modal.natural_frequency_rad_s**2)
    assert tf.damping_ratio == pytest.approx(0.02, rel=1e-12)
    phys = sb.probe_from_physical(inertia_kg_m2=2e-6, stiffness_n_m_rad=2.0, stylus_length_m=0.05, sensor_arm_m=0.01,
                                  contact_stiffness_n_m=1e4, damping_ratio=0.05)
    assert phys.natural_frequency_rad_s == pytest.approx(np.sqrt(2.0 / 2e-6), rel=1e-12)
    assert phys.static_gain == pytest.approx(1e4 * 0.05 * 0.01 / 2.0, rel=1e-12)
    for name in sb.builtin_probe_names():
        assert sb.builtin_probe(name).natural_frequency_rad_s > 0
    f = sb.load_probe_file(f"{source_dir}/examples/data/probe-modal.toml")
    path = tmp_path / "p.toml"
    sb.save_probe_file(f, str(path))
    assert sb.load_probe_file(str(path)).natural_frequency_rad_s == pytest.approx(f.natural_frequency_rad_s, rel=1e-9)
    assert sb.parse_probe_toml(modal.to_toml()).damping_ratio == pytest.approx(0.02)
    with pytest.raises(sb.InputError, match="paper-table9"):
        sb.builtin_probe("paper-table9")
    with pytest.raises(sb.InputError):
        sb.load_probe_file(str(tmp_path / "missing.toml"))


def test_units():
    from scanbound import units
    assert units.length("80um") == pytest.approx(80e-6)
    assert units.velocity("30mm/s") == pytest.approx(0.03)
    assert units.frequency("1005 rad/s") == pytest.approx(1005 / (2 * np.pi))
    with pytest.raises(sb.InputError, match="tolerance"):
        units.length("80", "tolerance")
    with pytest.raises(ValueError):
        units.velocity("80um")
