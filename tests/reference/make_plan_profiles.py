#!/usr/bin/env python3
"""Sampled test profiles for the plan tests (issue 9): regenerate with
    /usr/bin/python3 tests/reference/make_plan_profiles.py
Each is a CSV x_mm,z_um in tests/reference/plan_profiles/. The tests plan them and replay the plans
on these samples with Boost.Odeint (tests/unit/test_plan.cpp, PlanSampled.*).

step-10um.csv   a 10 um step at x = 4 mm on an 8 mm flat, sampled every 5 um
shaft.csv       a turned shaft: feed marks 2 um deep at 0.5 mm feed (arcs of the tool nose,
                radius r_n = f^2/(8 h) = 15.6 mm, cusps between them) and a 50 um deep groove with
                0.5 mm flanks (1 mm wide bottom) at 4..6 mm, 10 mm long, sampled every 2 um
sine-0.8mm.csv  z = 5 um sin(2 pi x / 0.8 mm), 8 mm long, sampled every 2 um
kinks.csv       a polyline with sharp kinks: a 20 um high triangle wave of 2 mm period on a
                gentle 30 um / 8 mm waviness, 12 mm long, sampled every 2 um (planned at the
                README's --cutoff 2.5mm and at the default)
"""
import numpy as np
from pathlib import Path

out = Path(__file__).resolve().parent / "plan_profiles"
out.mkdir(exist_ok=True)


def save(name, x_mm, z_um):
    np.savetxt(out / name, np.column_stack([x_mm, z_um]), delimiter=",", header="x_mm,z_um", comments="",
               fmt="%.9f")


# step
x = np.round(np.arange(0, 8.0 + 1e-9, 0.005), 9)
save("step-10um.csv", x, np.where(x >= 4.0, 10.0, 0.0))

# shaft: tool-nose arcs between cusps (the cusps are the peaks of the turned surface)
x = np.round(np.arange(0, 10.0 + 1e-9, 0.002), 9)
f, h = 0.5, 2e-3  # feed [mm], feed-mark depth [mm]
rn = f * f / (8 * h)  # nose radius [mm]
u = np.mod(x, f) - f / 2  # offset from the arc's lowest point
marks = rn - np.sqrt(rn * rn - u * u)  # 0 at the arc bottoms, h at the cusps (u = +-f/2)
groove = np.interp(x, [0, 4.0, 4.5, 5.5, 6.0, 10.0], [0, 0, -50e-3, -50e-3, 0, 0])
save("shaft.csv", x, 1e3 * (marks + groove))

# sine given as samples
x = np.round(np.arange(0, 8.0 + 1e-9, 0.002), 9)
save("sine-0.8mm.csv", x, 5.0 * np.sin(2 * np.pi * x / 0.8))

# kinks: triangle wave + waviness
x = np.round(np.arange(0, 12.0 + 1e-9, 0.002), 9)
tri = 20.0 * (2 * np.abs(np.mod(x, 2.0) / 2.0 - 0.5))
save("kinks.csv", x, tri + 15.0 * np.sin(2 * np.pi * x / 8.0))
