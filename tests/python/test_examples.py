"""examples/python/*.py: each runs, and what it prints agrees with an independent value (a closed form or
the parameters the recording was generated with); 02 writes a PNG when matplotlib is installed."""
import os
import re
import subprocess
import sys

import numpy as np
import pytest

import scanbound as sb

EXAMPLES = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "examples", "python")


def run(name, *args):
    env = dict(os.environ, MPLBACKEND="Agg")
    out = subprocess.run([sys.executable, os.path.join(EXAMPLES, name), *args], capture_output=True, text=True, env=env,
                         timeout=120)
    assert out.returncode == 0, out.stderr
    return out.stdout


def value(text, key):
    return float(re.search(rf"^{key} = ([-+0-9.eE]+)", text, re.M).group(1))


def H(p, w):
    wn, xi = p.natural_frequency_rad_s, p.damping_ratio
    return wn**2 / (wn**2 - w**2 + 2j * xi * wn * w)


def test_every_example_is_tested():
    assert sorted(f for f in os.listdir(EXAMPLES) if f.endswith(".py")) == [
        "01_probes.py", "02_simulate.py", "03_curve.py", "04_accel.py", "05_spectrum.py", "06_identify.py", "07_plan.py",
        "08_x3p.py", "09_compare.py", "10_roundness.py", "11_compensate.py", "12_contact.py", "13_sphere.py",
        "14_bounds.py"]


def test_01_probes_gain_at_the_natural_frequency_is_one_over_two_xi():
    for line in run("01_probes.py").splitlines():
        xi = float(re.search(r"damping_ratio = ([0-9.e+-]+)", line).group(1))
        gain = float(re.search(r"gain_at_w_n = ([0-9.e+-]+)", line).group(1))
        assert gain == pytest.approx(1 / (2 * xi), rel=1e-5), line


def test_02_simulate_settles_to_the_closed_form_and_writes_a_png(tmp_path):
    out = run("02_simulate.py", str(tmp_path))
    p = sb.builtin_probe("paper-table1")
    exact = 40e-6 * abs(H(p, 2 * np.pi * 0.1 / 2e-3) - 1)
    assert value(out, "steady_form_deviation_m") == pytest.approx(exact, rel=1e-4)
    try:
        import matplotlib  # noqa: F401
    except ImportError:
        pytest.skip("matplotlib is not installed")
    png = tmp_path / "simulate.png"
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and png.stat().st_size > 5000


def test_03_curve_allowable_velocity_is_the_closed_form_root():
    out = run("03_curve.py")
    p = sb.builtin_probe("paper-table1")
    v = value(out, "allowable_velocity_m_s")
    assert 40e-6 * (abs(H(p, 2 * np.pi * v / 2e-3)) - 1) == pytest.approx(1e-6, rel=1e-6)
    fr = p.natural_frequency_rad_s * np.sqrt(1 - 2 * p.damping_ratio**2) / (2 * np.pi)
    assert value(out, "resonance_velocity_m_s") == pytest.approx(fr * 2e-3, rel=1e-9)


def test_04_accel_runs_and_reports_every_acceleration():
    out = run("04_accel.py")
    assert len(re.findall(r"^acceleration_m_s2 = ", out, re.M)) == 3
    # long after the start, the peak is near the steady amplitude at the final velocity
    p = sb.builtin_probe("paper-table1")
    assert value(out, r"periods = \d+, last_peak_m") == pytest.approx(40e-6 * abs(H(p, 2 * np.pi * 0.06 / 2e-3)), rel=5e-3)


def test_05_spectrum_reads_the_steady_amplitude_at_the_excitation():
    out = run("05_spectrum.py")
    p = sb.builtin_probe("paper-table1")
    assert value(out, "dominant_frequency_hz") == pytest.approx(50.0, rel=1e-6)
    assert value(out, "dominant_amplitude_m") == pytest.approx(40e-6 * abs(H(p, 2 * np.pi * 50)), rel=1e-3)
    assert value(out, "rms_from_psd_m") == pytest.approx(40e-6 * abs(H(p, 2 * np.pi * 50)) / np.sqrt(2), rel=1e-2)


def test_06_identify_finds_the_generated_parameters():
    # examples/data/make_decay.py generated the recording with f_n = 144 Hz, xi = 0.0225.
    out = run("06_identify.py")
    assert "status = ok" in out
    assert value(out, "natural_frequency_hz") == pytest.approx(144.0, rel=2e-3)
    assert value(out, "damping_ratio") == pytest.approx(0.0225, rel=3e-2)


def test_07_plan_is_within_the_tolerance():
    out = run("07_plan.py")
    assert "status = ok" in out
    assert value(out, "max_deviation_m") <= 1e-6
    assert value(out, "replayed_max_abs_deviation_m") <= 1e-6 * 1.01


def test_08_x3p_reads_back_bit_for_bit_and_bridges_linearly(tmp_path):
    out = run("08_x3p.py", str(tmp_path))
    assert re.search(r"^feature = profile, points = \d+, missing_points = 1$", out, re.M)
    assert value(out, "bridged_points") == 1 and value(out, "max_abs_readback_error_m") == 0
    # on a uniform grid the linear bridge of one point is the mean of its neighbours
    assert value(out, "bridged_value_m") == pytest.approx(value(out, "neighbour_mean_m"), rel=1e-12)
    assert (tmp_path / "scan.x3p").read_bytes()[:2] == b"PK"


def test_09_compare_finds_the_shift_the_line_and_the_noise():
    out = run("09_compare.py")
    assert value(out, "shift_m") == pytest.approx(0.3e-3, abs=2e-6)
    assert value(out, "line_slope") == pytest.approx(2e-5, rel=1e-2)
    assert value(out, "rms_m") == pytest.approx(value(out, "noise_rms_m"), rel=0.1)


def test_10_roundness_against_the_harmonics_through_h():
    out = run("10_roundness.py")
    p = sb.probe_from_modal(160, 0.02)
    omega = 2 * np.pi * 4.0
    # the example's profile's own grid (the input), where RONt is the peak-to-valley of the closed forms
    theta = sb.harmonic_profile(10e-3, [sb.Harmonic(15, 1e-6), sb.Harmonic(2, 2e-6)]).theta_rad
    a = lambda k: np.exp(-np.pi * (np.sqrt(np.log(2) / np.pi) * k / 50) ** 2)  # noqa: E731
    def ront(gain):
        r = sum(amp * a(k) * np.real(gain(k) * np.exp(1j * k * theta)) for k, amp in ((15, 1e-6), (2, 2e-6)))
        return r.max() - r.min()
    true, ind = ront(lambda k: 1.0), ront(lambda k: H(p, k * omega))
    assert value(out, "ront_true_m") == pytest.approx(true, rel=1e-8)
    assert value(out, "ront_indicated_m") == pytest.approx(ind, rel=1e-5)
    assert value(out, "ront_simulated_m") == pytest.approx(ind, rel=5e-3)
    assert value(out, "dynamic_error_m") == pytest.approx(ind - true, rel=1e-4)
    assert "plan_status = ok" in out and abs(value(out, "plan_dynamic_error_m")) <= 50e-9


def test_11_compensation_reduces_the_dynamic_error_tenfold():
    out = run("11_compensate.py")
    before = value(out, "uncompensated_max_abs_m")
    for method in ("wiener", "rts"):
        err = float(re.search(rf"^{method}: .*max_abs_error_m = ([-+0-9.eE]+)", out, re.M).group(1))
        assert err < before / 10, (method, err, before)


def test_12_contact_liftoff_is_the_closed_form_root():
    import scipy.optimize
    out = run("12_contact.py")
    p = sb.probe_from_modal(160, 0.02)
    F = lambda v: 1 - 40e-6 * abs(H(p, 2 * np.pi * v / 2e-3) - 1) / 10e-6  # noqa: E731
    assert value(out, "liftoff_velocity_m_s") == pytest.approx(scipy.optimize.brentq(F, 1e-6, 1.0, xtol=1e-14), rel=1e-9)
    assert "status = lifted_off" in out and value(out, "max_gap_m") > 0


def test_13_sphere_offset_is_the_closed_form_and_the_plan_meets_the_mpe():
    out = run("13_sphere.py")
    p = sb.builtin_probe("paper-table1")
    r_c = 12.5e-3 + (p.tip_radius_m or 0.0)
    assert value(out, "inertial_offset_m") == pytest.approx(0.1**2 / (r_c * p.natural_frequency_rad_s**2), rel=1e-9)
    assert value(out, "form_range_m") > 0
    plan = re.search(r"plan_velocity_m_s = ([-+0-9.eE]+), plan_form_range_m = ([-+0-9.eE]+)", out)
    assert "plan_status = ok" in out and float(plan.group(2)) <= 1e-6


def test_14_bounds_are_the_worst_case_over_the_box():
    out = run("14_bounds.py")
    f = np.linspace(154, 166, 601)[:, None]
    xi = np.linspace(0.012, 0.028, 601)[None, :]
    wn, w = 2 * np.pi * f, 2 * np.pi * 0.03 / 2e-3
    grid = np.abs(40e-6 * (np.abs(wn**2 / (wn**2 - w**2 + 2j * xi * wn * w)) - 1))
    bound = float(re.search(r"bound_deviation_m = ([-+0-9.eE]+)", out).group(1))
    assert bound == pytest.approx(grid.max(), rel=1e-6) and bound >= value(out, "nominal_deviation_m")
    assert value(out, "allowable_velocity_bound_m_s") < value(out, "allowable_velocity_m_s")
