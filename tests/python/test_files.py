"""Profiles from files and scans compared (issue 13, "what later issues add"): missing points (gaps.hpp),
X3P (x3p.hpp), comparison statistics and alignment (compare.hpp), and WorkLimits (budget.hpp). Each against
an independent reference: numpy, Python's zipfile/hashlib, or tests/reference data made by numpy."""
import gc
import hashlib
import io
import os
import zipfile

import numpy as np
import pytest

import scanbound as sb


# ---- gaps.hpp ----------------------------------------------------------------------------------------------

def test_close_gaps_trims_the_ends_and_bridges_like_numpy_interp():
    x = np.linspace(0, 9e-3, 10)
    z = np.sin(x * 500)
    z[[0, 1, 4, 5, 9]] = np.nan
    r = sb.close_gaps(x, z, fill="linear")
    valid = np.isfinite(z)
    keep = slice(2, 9)
    np.testing.assert_allclose(r.x, x[keep], rtol=0, atol=0)
    np.testing.assert_allclose(r.z, np.interp(x[keep], x[valid], z[valid]), rtol=1e-14, atol=1e-15)
    assert (r.report.trimmed_start, r.report.trimmed_end, r.report.bridged_gaps, r.report.bridged_points) == (2, 1, 1, 2)
    assert r.report.longest_bridge_m == pytest.approx(3e-3, rel=1e-12)
    xx, zz = r
    assert np.shares_memory(xx, r.x) and np.shares_memory(zz, r.z)  # views of the result, not copies


def test_close_gaps_errors_name_the_option():
    x = np.arange(6.0) * 1e-3
    z = np.array([0.0, 1.0, np.nan, 3.0, 4.0, 5.0]) * 1e-6
    with pytest.raises(sb.InputError, match="GapOptions.fill") as e:
        sb.close_gaps(x, z)
    assert isinstance(e.value, ValueError)
    with pytest.raises(sb.InputError, match="GapOptions.max_gap_m"):
        sb.close_gaps(x, z, fill="linear", max_gap_m=1e-3)
    with pytest.raises(sb.InputError, match="'cubic'"):
        sb.close_gaps(x, z, fill="cubic")


# ---- x3p.hpp -----------------------------------------------------------------------------------------------

def test_x3p_bytes_are_a_zip_python_reads_with_matching_md5_and_data():
    x = np.arange(50) * 0.5e-6
    z = 1e-6 * np.sin(x * 1e5)
    z[7] = np.nan
    data = sb.format_x3p_profile(x, z, comment="test")
    with zipfile.ZipFile(io.BytesIO(data)) as zf:
        main = zf.read("main.xml")
        assert zf.read("md5checksum.hex").decode().split()[0].lower() == hashlib.md5(main).hexdigest()
        stored = np.frombuffer(zf.read("bindata/data.bin"), dtype="<f8")
    assert b"<FeatureType>PRF</FeatureType>" in main
    np.testing.assert_array_equal(stored[np.isfinite(z)], z[np.isfinite(z)])
    assert sb.md5_hex(main) == hashlib.md5(main).hexdigest()
    f = sb.parse_x3p(data, "bytes")
    assert f.feature == sb.X3PFeature.profile and (f.size_x, f.size_y, f.missing_points) == (50, 1, 1)
    assert f.comment == "test" and f.probing_system == "Software" and f.binary
    np.testing.assert_array_equal(f.z_m[np.isfinite(z)], z[np.isfinite(z)])  # bit for bit
    assert np.isnan(f.z_m[7]) and np.shares_memory(f.z, f.z_m) and f.z.shape == (1, 50)
    assert f.x.increment_m == pytest.approx(0.5e-6, rel=1e-15)


def test_x3p_file_round_trip_and_profile_with_gaps(tmp_path):
    x = np.arange(20) * 1e-6
    z = np.linspace(0, 1e-6, 20)
    z[[0, 10]] = np.nan
    path = str(tmp_path / "p.x3p")
    sb.write_x3p_profile(path, x, z)
    prof = sb.x3p_profile(sb.read_x3p(path), row=0)
    px, pz = prof
    np.testing.assert_allclose(px, x, rtol=0, atol=1e-18)
    assert np.isnan(pz[10])
    with pytest.raises(sb.InputError, match="GapOptions.fill"):
        sb.load_x3p_profile(path)
    loaded = sb.load_x3p_profile(path, fill="linear")
    assert loaded.gaps.trimmed_start == 1 and loaded.gaps.bridged_points == 1
    np.testing.assert_allclose(loaded.z, np.interp(x[1:], x[np.isfinite(z)], z[np.isfinite(z)]), rtol=1e-12, atol=1e-20)
    # the surface spec reads the same file (the rest of the library takes it as a profile)
    with pytest.raises(sb.InputError, match="X3PProfileSelection.row"):
        sb.x3p_profile(sb.read_x3p(path), row=3)


def test_x3p_surface_row_and_column_from_a_file_written_by_python(tmp_path):
    # An SUR file written here with zipfile (independent of the library's writer): 4 x 3 points, x fastest.
    nx, ny, dx, dy = 4, 3, 2e-6, 5e-6
    zz = (np.arange(ny)[:, None] * 10 + np.arange(nx)[None, :]) * 1e-7
    xml = f"""<?xml version="1.0" encoding="UTF-8"?>
<p:ISO5436_2 xmlns:p="http://www.opengps.eu/2008/ISO5436_2">
<Record1><Revision>ISO5436 - 2000</Revision><FeatureType>SUR</FeatureType>
<Axes><CX><AxisType>I</AxisType><DataType>D</DataType><Increment>{dx!r}</Increment><Offset>0</Offset></CX>
<CY><AxisType>I</AxisType><DataType>D</DataType><Increment>{dy!r}</Increment><Offset>0</Offset></CY>
<CZ><AxisType>A</AxisType><DataType>D</DataType></CZ></Axes></Record1>
<Record3><MatrixDimension><SizeX>{nx}</SizeX><SizeY>{ny}</SizeY><SizeZ>1</SizeZ></MatrixDimension>
<DataList>{''.join(f'<Datum>{v!r}</Datum>' for v in zz.ravel())}</DataList></Record3>
<Record4><ChecksumFile>md5checksum.hex</ChecksumFile></Record4></p:ISO5436_2>""".encode()
    path = tmp_path / "s.x3p"
    with zipfile.ZipFile(path, "w") as zf:
        zf.writestr("main.xml", xml)
        zf.writestr("md5checksum.hex", hashlib.md5(xml).hexdigest() + " *main.xml\n")
    f = sb.read_x3p(str(path))
    assert f.feature == sb.X3PFeature.surface and f.z.shape == (ny, nx) and not f.binary
    np.testing.assert_array_equal(f.z, zz)
    row = sb.x3p_profile(f, row=2)
    np.testing.assert_allclose(row.x, np.arange(nx) * dx, rtol=1e-15)
    np.testing.assert_array_equal(row.z, zz[2])
    col = sb.x3p_profile(f, column=1)
    np.testing.assert_allclose(col.x, np.arange(ny) * dy, rtol=1e-15)
    np.testing.assert_array_equal(col.z, zz[:, 1])
    with pytest.raises(sb.InputError, match="X3PProfileSelection"):
        sb.x3p_profile(f)
    bad = tmp_path / "bad.x3p"
    bad.write_bytes(b"not a zip")
    with pytest.raises(sb.InputError, match="bad.x3p"):
        sb.read_x3p(str(bad))


# ---- compare.hpp -------------------------------------------------------------------------------------------

def reference_rows(source_dir):
    folder = os.path.join(source_dir, "tests", "reference", "compare")
    with open(os.path.join(folder, "expected.csv")) as f:
        lines = [l.strip().split(",") for l in f if l.strip() and not l.startswith("#")]
    head = lines[0]
    for row in lines[1:]:
        d = np.loadtxt(os.path.join(folder, f"difference-{row[0]}.csv"), delimiter=",", comments="#", skiprows=2)[:, 1]
        yield row[0], dict(zip(head[1:], map(float, row[1:]))), d * 1e-6


def test_difference_stats_against_numpy(source_dir):
    cases = 0
    for name, ref, d in reference_rows(source_dir):
        s = sb.difference_stats(d, bin_width_m=ref["given_bin_m"] or None)
        for key in ("mean_m", "mean_abs_m", "median_m", "mode_m", "mode_bin_width_m", "rms_m", "max_abs_m", "p95_m"):
            assert getattr(s, key) == pytest.approx(ref[key], rel=1e-9, abs=1e-18), (name, key)
        assert s.count == d.size
        cases += 1
    assert cases == 3
    d = np.random.default_rng(3).normal(0, 1e-6, 1001)
    counts, edges = sb.difference_histogram(d)
    np_counts, np_edges = np.histogram(d, bins="fd")
    np.testing.assert_array_equal(counts, np_counts)
    np.testing.assert_allclose(edges, np_edges, rtol=1e-12)
    assert sb.percentile(d, 0.37) == pytest.approx(np.percentile(d, 37), rel=1e-12)
    assert sb.percentile(d[::2], 0.5) == pytest.approx(np.median(d[::2]), rel=1e-12)  # a non-contiguous slice


def test_compare_scans_finds_the_shift_and_removes_the_line():
    x = np.linspace(0, 30e-3, 3001)
    ref = sb.sine_surface(5e-6, 2e-3) + sb.sine_surface(1.5e-6, 0.7e-3)
    measured = ref.heights(x - 0.23e-3) + 2e-7 + 1e-5 * x
    r = sb.compare_scans(sb.sampled_surface(x, measured), ref, max_shift_m=1e-3, remove_line=True)
    assert r.shift_m == pytest.approx(0.23e-3, abs=1e-6)
    assert r.line_removed and r.line_slope == pytest.approx(1e-5, rel=1e-3)
    assert r.stats.max_abs_m < 2e-8 and r.correlation > 0.999
    xm, dm = r
    assert xm.shape == dm.shape and np.shares_memory(dm, r.difference_m)
    # the same from a pair of arrays, read as (1, N) rows
    r2 = sb.compare_scans((x[None, :], measured[None, :]), ref, max_shift_m=1e-3, remove_line=True)
    assert r2.shift_m == r.shift_m
    with pytest.raises(sb.InputError, match="CompareOptions.min_overlap"):
        sb.compare_scans((x, measured), ref, min_overlap=1.5)
    with pytest.raises(sb.InputError, match="CompareInput.measured"):
        sb.compare_scans(ref, ref)


def test_relative_deviation_prediction_for_a_known_probe():
    p = sb.builtin_probe("paper-table1")
    x = np.linspace(0, 40e-3, 4001)
    z = sb.sine_surface(10e-6, 4e-3).heights(x)
    rel = sb.relative_deviation((x, z), [(x, z), (x, z)], velocities_m_s=[0.01, 0.05, 0.1], probe=p, align=False)
    assert len(rel) == 2 and rel.slow_velocity_m_s == 0.01
    for entry in rel:
        assert entry.measured.stats.max_abs_m == pytest.approx(0, abs=1e-15)
        assert entry.predicted is not None and entry.predicted.stats.max_abs_m > 0
    with pytest.raises(sb.InputError, match="RelativeInput.velocities_m_s"):
        sb.relative_deviation((x, z), [(x, z)], velocities_m_s=[0.01], probe=p)


# ---- budget.hpp --------------------------------------------------------------------------------------------

def test_work_limits_refuse_large_requests_with_the_library_message():
    p = sb.builtin_probe("paper-table1")
    lim = sb.WorkLimits(max_memory_bytes=1e5)
    assert lim.max_evaluations == sb.WorkLimits().max_evaluations == 2e10
    with pytest.raises(sb.InputError, match="WorkLimits.max_memory_bytes"):
        sb.simulate(p, sb.sine_surface(40e-6, 2e-3), sb.uniform_motion(0.03), length_m=0.1, limits=lim)
    with pytest.raises(sb.InputError, match="WorkLimits.max_memory_bytes"):
        sb.velocity_amplitude_curve(p, points=100000, limits=lim)
    with pytest.raises(sb.InputError, match="WorkLimits.max_evaluations"):
        sb.spectrum_sweep(p, np.array([0.01, 0.02]), limits=sb.WorkLimits(max_evaluations=10))
    # The plan's verification streams (no series held): its bound is its steps, not memory.
    with pytest.raises(sb.InputError, match="WorkLimits.max_evaluations"):
        sb.plan_scan(p, sb.parse_surface_spec("paper-sine"), tolerance_m=1e-6, limits=sb.WorkLimits(max_evaluations=10))
    r = sb.simulate(p, sb.sine_surface(40e-6, 2e-3), sb.uniform_motion(0.03), length_m=0.01, limits=sb.WorkLimits())
    assert r.samples > 100
    assert sb.format_bytes(340e6) == "340 MB" and sb.max_input_file_bytes == 1e9


def test_arrays_outlive_their_result():
    x = np.arange(30) * 1e-6
    z = x * 0.01
    z[3] = np.nan
    a = sb.close_gaps(x, z, fill="linear").z
    gc.collect()
    np.testing.assert_allclose(a, np.interp(x, x[np.isfinite(z)], z[np.isfinite(z)]), rtol=1e-12)
