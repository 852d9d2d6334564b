"""01: probes from every source (modal values, physical parameters, a transfer function, a TOML file, a
preset), their characteristics and frequency response (python-control's vocabulary: omega in rad/s)."""
import os

import numpy as np

import scanbound as sb

here = os.path.dirname(os.path.abspath(__file__))
probes = [
    sb.probe_from_modal(160, 0.02, name="modal"),
    sb.probe_from_physical(inertia_kg_m2=2e-6, stiffness_n_m_rad=2.0, stylus_length_m=0.05, sensor_arm_m=0.01,
                           contact_stiffness_n_m=1e4, damping_ratio=0.05, name="physical"),
    sb.probe_from_transfer_function(1.0, 1.0, 2 * 0.02 * 1005.3, 1005.3**2, name="transfer function"),
    sb.load_probe_file(os.path.join(here, "..", "data", "probe-modal.toml")),
    sb.builtin_probe("paper-table1"),
]
for p in probes:
    c = p.characteristics()
    mag, phase, omega = sb.frequency_response(p, np.array([p.natural_frequency_rad_s]))
    print(f"{p.name}: natural_frequency_hz = {c.natural_frequency_hz:.6g}, damping_ratio = {c.damping_ratio:.6g}, "
          f"peak_gain = {c.peak_gain:.6g}, gain_at_w_n = {mag[0]:.6g}")
