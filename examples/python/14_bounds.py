"""14: bounds under model uncertainty (bounds.hpp): a probe identified as f_n = 160 +- 3 Hz, xi = 0.02 +- 0.004
(standard uncertainties); at coverage k = 2 the worst-case deviation on a 40 um, 2 mm sine at 30 mm/s and the
allowable velocity every model in the box meets."""
import numpy as np

import scanbound as sb

probe = sb.probe_from_modal(160, 0.02)
u = sb.ProbeUncertainty()
u.natural_frequency_hz, u.damping_ratio = 3.0, 0.004
probe.uncertainty = u
box = sb.uncertainty_box(probe, 2.0)
print(f"box_hz = {box.natural_frequency_lo_hz:.6g} .. {box.natural_frequency_hi_hz:.6g}")
omega = 2 * np.pi * 0.03 / 2e-3
nominal = float(sb.steady_deviation(probe, "amplitude", 40e-6, omega))
bound, f_n, xi = sb.steady_deviation_bound(probe, box, "amplitude", 40e-6, omega)
print(f"nominal_deviation_m = {nominal:.9e}")
print(f"bound_deviation_m = {bound:.9e} at f_n = {f_n:.6g} Hz, xi = {xi:.6g}")
v_nominal = sb.allowable_velocity(probe, "amplitude", 40e-6, 2e-3, 1e-6).velocity_m_s
v_bound = sb.allowable_velocity_bound(probe, box, "amplitude", 40e-6, 2e-3, 1e-6).velocity_m_s
print(f"allowable_velocity_m_s = {v_nominal:.9e}")
print(f"allowable_velocity_bound_m_s = {v_bound:.9e}")
