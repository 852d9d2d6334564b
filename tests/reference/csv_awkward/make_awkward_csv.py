#!/usr/bin/python3
"""Writes awkward.csv, a CSV profile in awkward but valid shapes (exponents of both signs and cases,
leading '+' and '-', leading and trailing blanks and tabs, CRLF, LF and lone-CR line ends, comments and
blank lines between rows, a byte-order mark, no final line end), and expected.txt: each row's values
as Python's float() reads the cells (repr, which round-trips exactly), one row per line, space
separated. tests/unit/test_csv_reader_awkward.cpp reads awkward.csv with scanbound's reader and
compares with expected.txt bit for bit. Run: /usr/bin/python3 make_awkward_csv.py (deterministic)."""
import random

rng = random.Random(9)
cells = []
for i in range(400):
    x = i * 1e-3 + rng.random() * 1e-4
    z = rng.gauss(0, 1) * 10.0 ** rng.randint(-12, 3)
    xs = rng.choice(["{:.6f}", "{:.9e}", "{:.9E}", "{!r}", "+{:.6f}", "{:.4e}"]).format(x)
    zs = rng.choice(["{:.6g}", "{:.9e}", "{:.12E}", "{!r}", "{:+.5f}", "{:.3e}"]).format(z)
    if not zs.startswith(("-", "+")) and rng.random() < 0.2:
        zs = "+" + zs
    cells.append((xs, zs))
ends = ["\r\n", "\n", "\r"]
pads = ["", " ", "  ", "\t", " \t "]
out = ["\ufeffx_mm , z_um\r\n", "# origin = make_awkward_csv.py\n"]
rows = []
for k, (xs, zs) in enumerate(cells):
    line = rng.choice(pads) + xs + rng.choice(pads) + "," + rng.choice(pads) + zs + rng.choice(pads)
    end = "" if k == len(cells) - 1 else rng.choice(ends)
    out.append(line + end)
    if end and rng.random() < 0.05:
        out.append(rng.choice(["\n", "# a comment between rows\n", "   \r\n"]))
    rows.append((float(xs.strip()), float(zs.strip())))
with open("awkward.csv", "w", encoding="utf-8", newline="") as f:
    f.write("".join(out))
with open("expected.txt", "w") as f:
    for x, z in rows:
        f.write(f"{x!r} {z!r}\n")
