"""Runs from Python against the command line's: the CSV, the summary and the video."""
import csv
import json
import subprocess

import numpy as np
import pytest

import flotilla


@pytest.fixture(scope="module")
def cli_run(tmp_path_factory):
    import os
    out = tmp_path_factory.mktemp("cli")
    paper = os.path.join(os.environ["FLOTILLA_SOURCE_DIR"], "scenes", "paper_four_usv.xml")
    subprocess.run([os.environ["FLOTILLA_BINARY"], "run", paper, "--out", str(out), "--no-plots"], check=True,
                   capture_output=True)
    return paper, out


def test_the_arrays_are_the_clis_csv(cli_run):
    paper, out = cli_run
    result = flotilla.Scene.load(paper).run()
    assert result.status == "completed"
    with open(out / "trajectory.csv") as f:
        rows = list(csv.DictReader(f))
    n = len(result.agents)
    assert len(rows) == len(result.t) * n
    columns = {"x": result.x, "y": result.y, "psi": result.psi, "u": result.u, "v": result.v, "r": result.r,
               "hx": result.h[:, :, 0], "hy": result.h[:, :, 1], "hx_des": result.h_desired[:, :, 0],
               "hy_des": result.h_desired[:, :, 1], "error": result.error, "F": result.F, "T": result.T}
    digits = {"x": 15, "y": 15, "hx": 15, "hy": 15, "hx_des": 15, "hy_des": 15, "error": 6, "F": 6, "T": 6}
    for name, array in columns.items():
        csv_values = np.array([float(row[name]) for row in rows]).reshape(len(result.t), n)
        # the CSV's precision: %.15g, %.9g or %.6g significant digits
        scale = 10.0 ** (1 - digits.get(name, 9))
        assert np.all(np.abs(csv_values - array) <= scale * np.maximum(np.abs(array), 1e-300)), name
    t = np.array([float(row["t"]) for row in rows[::n]])
    assert np.array_equal(t, np.round(result.t, 9))
    # the fleet's closest footprints, per sample (no obstacles here: no clearance)
    separation = np.array([float(row["separation"]) for row in rows[::n]])
    assert np.all(np.abs(separation - result.separation) <= 1e-8 * np.abs(result.separation))
    assert all(row["clearance"] == "" for row in rows) and np.all(np.isnan(result.clearance))
    assert result.agents == [row["agent"] for row in rows[:n]]


def test_the_summary_is_summary_json(cli_run):
    paper, out = cli_run
    with open(out / "summary.json") as f:
        written = json.load(f)
    # but for the CSV file it describes, which a result in memory has not written (write_summary adds it)
    assert written.pop("trajectory")["bytes"] == (out / "trajectory.csv").stat().st_size
    assert flotilla.Scene.load(paper).run().summary == written


def test_to_csv_and_write_summary_write_the_clis_files(cli_run, tmp_path):
    paper, out = cli_run
    result = flotilla.Scene.load(paper).run()
    result.to_csv(str(tmp_path / "trajectory.csv"))
    result.write_summary(str(tmp_path / "summary.json"))
    for name in ("trajectory.csv", "summary.json"):
        assert (tmp_path / name).read_bytes() == (out / name).read_bytes(), name


def test_outputs_never_replace_what_they_must_not(paper, tmp_path):
    result = flotilla.Scene.load(paper).run(duration=0.1)
    (tmp_path / "target").write_text("keep")
    (tmp_path / "link.csv").symlink_to(tmp_path / "target")
    with pytest.raises(Exception, match="link.csv"):
        result.to_csv(str(tmp_path / "link.csv"))
    assert (tmp_path / "target").read_text() == "keep"
    with pytest.raises(Exception, match="missing_dir"):
        result.to_csv(str(tmp_path / "missing_dir" / "t.csv"))


def test_write_video_is_the_clis_video(paper, binary, tmp_path):
    subprocess.run([binary, "run", paper, "--out", str(tmp_path / "cli"), "--no-plots", "--video", "--duration", "1",
                    "--width", "320", "--height", "240"], check=True, capture_output=True)
    result = flotilla.Scene.load(paper).run(duration=1)
    result.write_video(str(tmp_path / "video.mp4"), width=320, height=240)
    data = (tmp_path / "video.mp4").read_bytes()
    assert data[4:8] == b"ftyp"
    assert data == (tmp_path / "cli" / "video.mp4").read_bytes()
    with pytest.raises(ValueError, match="video size 321x720 must be even"):
        result.write_video(str(tmp_path / "odd.mp4"), width=321)


def test_a_diverging_run_says_so(paper):
    result = flotilla.Scene.load(paper).run(law="no-velocity", gains={"k1": 1e9}, duration=5)
    assert result.status == "diverged"
    assert "diverged" in result.message or "t =" in result.message
    assert len(result.t) >= 1
