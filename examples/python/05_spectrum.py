"""05: spectra: the amplitude spectrum of a simulated scan's indicated height (the excitation v/l stands
out at the steady amplitude A|H|), its Welch PSD, and the spectrum against velocity (paper Fig. 4c-d)."""
import numpy as np

import scanbound as sb

probe = sb.builtin_probe("paper-table1")
A, l, v = 40e-6, 2e-3, 0.1
r = sb.simulate(probe, sb.sine_surface(A, l, length_m=0.2), sb.uniform_motion(v), time_step_s=1e-5)
settled = r.t >= 1.0  # the transient (1/(xi w_n) = 50 ms) is gone
spectrum = sb.amplitude_spectrum(r.z_m[settled], r.time_step_s, window="flat-top")
f, amp = spectrum.dominant
print(f"dominant_frequency_hz = {f:.9e}")
print(f"dominant_amplitude_m = {amp:.9e}")
print(f"steady_amplitude_m = {A * abs(sb.frequency_response(probe, [2 * np.pi * v / l]).response[0]):.9e}")
psd = sb.welch_psd(r.z_m[settled], r.time_step_s, segment_length=4096)
print(f"rms_from_psd_m = {np.sqrt(np.sum(psd.psd) * psd.bin_spacing_hz):.9e}")
sweep = sb.spectrum_sweep(probe, np.array([0.05, 0.1, 0.2]), amplitude_m=A, spacing_m=l, periods=16)
for vel, a in zip(*sweep):
    print(f"velocity_m_s = {vel:.3g}: dominant_amplitude_m = {a:.9e}")
