"""04: accelerated scans from rest over a 40 um sine (paper Fig. 6-7): the change of the indicated
amplitude between the first and the fifth period, for several accelerations."""
import scanbound as sb

probe = sb.builtin_probe("paper-table1")
curve = sb.acceleration_amplitude_curve(probe, [0.05, 0.1, 0.2], amplitude_m=40e-6, spacing_m=2e-3, velocity_m_s=0.06)
for a, d in zip(*curve):
    print(f"acceleration_m_s2 = {a:.3g}: delta_amplitude_m = {d:.9e}")
peaks = curve.points[-1].all_peaks  # a structured NumPy array
print(f"periods = {peaks.size}, last_peak_m = {peaks['indicated_height_m'][-1]:.9e}")
