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
        "01_probes.py", "02_simulate.py", "03_curve.py", "04_accel.py", "05_spectrum.py", "06_identify.py", "07_plan.py"]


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
