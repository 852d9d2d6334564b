#!/usr/bin/python3
"""Independent reference for scanbound's comparison statistics (tests/unit/test_compare.cpp).

Writes, next to this script:
  difference-*.csv   difference series d_i (column d_um), from a fixed seed
  expected.csv       per series: mean, mean |d|, median, mode and its bin width, RMS, max |d|, p95 of |d|
                     (all in m), computed with numpy only:
    mean      numpy.mean(d)              median   numpy.median(d)
    rms       sqrt(numpy.mean(d**2))     max_abs  numpy.max(abs(d))
    p95       numpy.percentile(abs(d), 95)  (numpy's default "linear" rule)
    mode      centre of the fullest bin of numpy.histogram(d, bins="fd") (Freedman-Diaconis), first on a tie,
              or of numpy.histogram(d, bins=numpy.arange(min, max + h, h)) for a given bin width h
Run with /usr/bin/python3 (numpy). The seed is fixed: the output is the same on every run.
"""
import pathlib

import numpy as np

HERE = pathlib.Path(__file__).parent


def stats(d, h=None):
    if h is None:
        counts, edges = np.histogram(d, bins="fd")
    else:
        # bins [min + k h, min + (k+1) h); numpy's last bin is closed, and it is the last one needed
        nb = max(1, int(np.ceil((d.max() - d.min()) / h)))
        edges = d.min() + h * np.arange(nb + 1)
        counts, edges = np.histogram(d, bins=edges)
    k = int(np.argmax(counts))
    return dict(mean=np.mean(d), mean_abs=np.mean(np.abs(d)), median=np.median(d),
                mode=0.5 * (edges[k] + edges[k + 1]), mode_bin_width=edges[1] - edges[0],
                rms=np.sqrt(np.mean(d ** 2)), max_abs=np.max(np.abs(d)), p95=np.percentile(np.abs(d), 95))


def main():
    rng = np.random.default_rng(20261216)
    cases = {
        # a skewed, CMM-like difference: a folded normal plus a small bias [um]
        "folded": (np.abs(rng.normal(0.0, 0.25, 1001)) + 0.01, None),
        # a symmetric one with an even count [um]
        "normal": (rng.normal(0.3, 1.0, 2000), None),
        # a sine plus noise, given bin width 0.1 um
        "sine-binned": (1.5 * np.sin(np.linspace(0, 6 * np.pi, 777)) + rng.normal(0, 0.1, 777), 0.1),
    }
    rows = []
    for name, (d_um, h_um) in cases.items():
        d_um = np.round(d_um, 9)  # the values as the CSV holds them (%.9f)
        with open(HERE / f"difference-{name}.csv", "w") as f:
            f.write("# made by make_compare_reference.py\nindex_1,d_um\n")
            for i, v in enumerate(d_um):
                f.write(f"{i},{v:.9f}\n")
        s = stats(d_um * 1e-6, None if h_um is None else h_um * 1e-6)
        rows.append((name, 0.0 if h_um is None else h_um * 1e-6, s))
    with open(HERE / "expected.csv", "w") as f:
        f.write("# made by make_compare_reference.py (numpy); all in m; given_bin_m 0 = Freedman-Diaconis\n")
        f.write("case,given_bin_m,mean_m,mean_abs_m,median_m,mode_m,mode_bin_width_m,rms_m,max_abs_m,p95_m\n")
        for name, h, s in rows:
            f.write(",".join([name, repr(h)] + [repr(float(s[k])) for k in
                                                ("mean", "mean_abs", "median", "mode", "mode_bin_width", "rms",
                                                 "max_abs", "p95")]) + "\n")


if __name__ == "__main__":
    main()
