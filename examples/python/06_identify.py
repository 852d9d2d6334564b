"""06: identify the probe's natural frequency and damping from a free-decay recording (paper Sec. IV-A),
and keep the identified probe as a probe file."""
import os
import sys
import tempfile

import scanbound as sb

here = os.path.dirname(os.path.abspath(__file__))
recording = sb.load_signal_csv(os.path.join(here, "..", "data", "decay-prototype.csv"))
r = sb.identify_free_decay(recording)
f_n, xi = r
print(f"status = {r.status.name}")
print(f"natural_frequency_hz = {f_n:.9g} +- {r.natural_frequency_uncertainty_hz:.3g}")
print(f"damping_ratio = {xi:.9g} +- {r.damping_ratio_uncertainty:.3g}")
if r.status != sb.IdentifyStatus.ok:
    print(r.message)
    sys.exit(3)
with tempfile.TemporaryDirectory() as d:
    path = os.path.join(d, "identified.toml")
    sb.save_probe_file(sb.identified_probe(r, "prototype"), path)
    print(f"probe_file_natural_frequency_hz = {sb.load_probe_file(path).characteristics().natural_frequency_hz:.9g}")
