"""The Python module against the command line: the same tables value for value, the
same error messages, and the GIL released while the library works."""

import json
import threading
import time

import numpy as np
import pandas as pd
import pytest

import paratol
from conftest import REPO, run_cli


def test_sweep_equals_analyze_results_csv(subgrid, tmp_path):
    out = tmp_path / "out"
    done = run_cli("analyze", str(subgrid), "--out", str(out), "--no-plots", "--quiet",
                   "--threads", "2")
    assert done.returncode in (0, 1), done.stderr
    robot = paratol.Robot.load(subgrid)
    frame = robot.sweep(threads=2)
    cli = paratol.read_table(out / "results.csv")
    assert len(frame) == 9 and list(frame.columns) == list(cli.columns)
    pd.testing.assert_frame_equal(frame, cli, check_exact=True)
    # The grid's poses in results.csv's row order, SI.
    np.testing.assert_array_equal(robot.grid(), cli[["x_m", "z_m"]].to_numpy())
    # summary.json's figures, but the run time.
    written = json.loads((out / "summary.json").read_text())
    for summary in (written, frame.attrs["summary"]):
        summary.pop("elapsed_s")
    assert frame.attrs["summary"] == written
    # The IRSbot-2 with the paper's tolerances is forced together here (t* > 1).
    assert (frame["assembly_margin"] > 1).all() and frame["status"].notna().all()


def test_analyse_pose_equals_analyze_at(tmp_path):
    out = tmp_path / "at"
    done = run_cli("analyze", "tolerances/irsbot2.yaml", "--at", "x=-100mm,z=-500mm",
                   "--out", str(out), "--quiet")
    assert done.returncode in (0, 1), done.stderr
    robot = paratol.Robot.load(REPO / "tolerances" / "irsbot2.yaml")
    row = robot.analyse_pose("x=-100mm,z=-500mm")
    cli = paratol.read_table(out / "results.csv").iloc[0]
    pd.testing.assert_series_equal(row, cli, check_exact=True)
    # The same pose given SI, by axis.
    again = robot.analyse_pose({"x": -0.1, "z": -0.5})
    pd.testing.assert_series_equal(again, cli, check_exact=True)


def test_check_equals_check_json():
    done = run_cli("check", "tolerances/irsbot2.yaml", "--json")
    assert done.returncode == 0, done.stderr
    cli = json.loads(done.stdout)
    report = paratol.Robot.load(REPO / "tolerances" / "irsbot2.yaml").check()
    for r in (cli, report):
        r.pop("elapsed_s")
    # The CLI names the files as given on its command line, Python as given to load().
    for key in ("urdf", "sidecar"):
        assert pathlib_same(report.pop(key), cli.pop(key))
    assert report == cli
    assert report["initial_pose"]["dof"] == 2


def pathlib_same(a: str, b: str) -> bool:
    import os
    return os.path.samefile(a, b if os.path.isabs(b) else REPO / b)


def test_bad_tolerance_file_raises_file_line(tmp_path):
    text = (REPO / "tolerances" / "irsbot2.yaml").read_text()
    text = text.replace("robot: ../robots/irsbot2.urdf", f"robot: {REPO / 'robots' / 'irsbot2.urdf'}")
    assert "position_gap: 1e-3 mm" in text
    bad = text.replace("position_gap: 1e-3 mm", "position_gap: 1e-3 parsecs")
    path = tmp_path / "bad.yaml"
    path.write_text(bad)
    line = 1 + bad[: bad.index("1e-3 parsecs")].count("\n")
    with pytest.raises(paratol.InputError) as caught:
        paratol.Robot.load(path)
    e = caught.value
    assert (e.file, e.line) == (str(path), line) and e.column is not None
    assert str(e).startswith(f"{path}:{line}:{e.column}: ")
    # Word for word what the command line says.
    done = run_cli("check", str(path))
    assert done.returncode == 2
    assert done.stderr.splitlines()[0] == f"error: {e}"
    # From strings: the message names the name given.
    with pytest.raises(paratol.InputError) as caught:
        paratol.Robot.from_strings(bad, (REPO / "robots" / "irsbot2.urdf").read_text(),
                                   tolerances_name="mine.yaml")
    assert str(caught.value).startswith(f"mine.yaml:{line}:")


def test_from_strings_equals_load():
    text = (REPO / "tolerances" / "five_bar.yaml").read_text()
    urdf = (REPO / "robots" / "five_bar.urdf").read_text()
    robot = paratol.Robot.from_strings(text, urdf)
    assert robot.axes == ["x", "y"]
    pd.testing.assert_series_equal(
        robot.analyse_pose("x=0mm,y=400mm"),
        paratol.Robot.load(REPO / "tolerances" / "five_bar.yaml").analyse_pose([0.0, 0.4]),
        check_exact=True,
    )
    with pytest.raises(paratol.InputError, match="not a workspace coordinate"):
        robot.analyse_pose("q=0mm,y=400mm")


def test_sweep_releases_the_gil(subgrid):
    """Another Python thread runs while the sweep computes: it ticks inside the middle
    half of the native call, which no Python code could do under a held GIL."""
    robot = paratol.Robot.load(subgrid)
    span = {}

    def work():
        span["start"] = time.perf_counter()
        span["frame"] = robot.sweep(threads=1)
        span["end"] = time.perf_counter()

    ticks = []
    worker = threading.Thread(target=work)
    worker.start()
    while worker.is_alive():
        ticks.append(time.perf_counter())
        time.sleep(0.001)
    worker.join()
    start, end = span["start"], span["end"]
    assert end - start > 0.05, "the sweep is too short to tell"
    quarter = (end - start) / 4
    inside = [t for t in ticks if start + quarter < t < end - quarter]
    assert len(inside) >= 5, f"{len(inside)} ticks in the middle of a {end - start:.2f} s sweep"
    assert len(span["frame"]) == 9


def test_population_equals_analyze_draws(subgrid, tmp_path):
    out = tmp_path / "draws"
    done = run_cli("analyze", str(subgrid), "--draws", "6", "--seed", "3", "--out", str(out),
                   "--no-plots", "--quiet")
    assert done.returncode in (0, 1), done.stderr
    pop = paratol.Robot.load(subgrid).population(draws=6, seed=3)
    pd.testing.assert_frame_equal(pop.poses, paratol.read_table(out / "population.csv"),
                                  check_exact=True)
    written = json.loads((out / "summary.json").read_text())
    for s in (written, pop.summary):
        s.pop("elapsed_s")
    assert pop.summary == written and pop.summary["draws"] == 6
    if pop.yield_curve is not None:
        pd.testing.assert_frame_equal(pop.yield_curve,
                                      paratol.read_table(out / "yield_curve.csv"),
                                      check_exact=True)


def test_batch_equals_cli_batch(tmp_path):
    designs = [str(REPO / "tolerances" / "five_bar.yaml"),
               str(REPO / "tolerances" / "designs" / "five_bar_tight.yaml"),
               str(tmp_path / "missing.yaml")]
    done = run_cli("batch", *designs, "--out", str(tmp_path / "cli"), "--quiet")
    assert done.returncode == 2, done.stderr  # the missing design is an input error
    frame = paratol.batch(designs, tmp_path / "py", threads=2)
    cli = paratol.read_table(tmp_path / "cli" / "batch.csv")
    pd.testing.assert_frame_equal(frame, cli, check_exact=True)
    assert list(frame["status"])[-1] == "input_error"
    assert frame.attrs["report"]["designs"] == 3


def test_readme_python_quick_start(monkeypatch, capsys):
    """The README's Python quick start runs as written, from the repository's root."""
    text = (REPO / "README.md").read_text()
    section = text[text.index("\n## Python\n"):]
    block = section[section.index("```python\n") + len("```python\n"):]
    block = block[: block.index("```")]
    monkeypatch.chdir(REPO)
    exec(compile(block, "README.md (Python quick start)", "exec"), {"__name__": "__main__"})
    printed = capsys.readouterr().out
    assert printed.splitlines()[0] == "2" and "bad.yaml 1 bad.yaml:1:" in printed


def test_cli_flags_one_spelling(tmp_path):
    """--threads on every command that runs workers (batch's --jobs a hidden alias), and
    --plots / --no-plots on analyze and batch, the last one given winning."""
    for command in ("analyze", "study", "batch"):
        shown = run_cli(command, "--help").stdout
        assert "--threads <N>" in shown and "--jobs" not in shown, command
    for command in ("analyze", "batch"):
        shown = run_cli(command, "--help").stdout
        assert "--plots" in shown and "--no-plots" in shown, command
    five_bar = "tolerances/five_bar.yaml"
    done = run_cli("batch", five_bar, "--out", str(tmp_path / "b"), "--jobs", "1", "--quiet",
                   "--plots", "--no-plots")
    assert done.returncode in (0, 1), done.stderr
    assert not list((tmp_path / "b" / "five_bar").glob("*fig5*"))
    done = run_cli("analyze", five_bar, "--out", str(tmp_path / "a"), "--threads", "1",
                   "--quiet", "--no-plots", "--plots")
    assert done.returncode in (0, 1), done.stderr
    assert list((tmp_path / "a").glob("*fig5*.png"))
