"""The binding against the CLI: the same samples to the bit, the same
summary, the same runs table, the same error messages; zero-copy arrays,
the GIL released during a sweep, the memory of a long run, Ctrl-C."""

from __future__ import annotations

import csv
import json
import os
import socket
import subprocess
import sys
import textwrap
from pathlib import Path
from typing import Any, Dict

import numpy as np
import pytest
from numpy.typing import NDArray

import drillsim as ds
from conftest import run_cli

ROM = """\
schema = 1
name = "py-rom"
model = "rom.liao3"
duration = 3.0

[rig]
table = "table-3.3"
m_b = 0.028
e = 0.0635

[contact]
law = "switch"
mu_s = 0.36
mu_k = 0.3

[drive]
speed_rpm = 55.6

[output]
sample_rate = 500.0
transient = 1.0
"""

RIG = """\
schema = 1
name = "py-rig"
model = "rapier"
duration = 0.5

[rig]
urdf = "models/lab-rig-calibrated.urdf"

[contact]
law = "switch"
pair = "rubber-aluminium"

[drive]
speed_rpm = 60.0

[rapier]
dt = 2e-4

[output]
sample_rate = 400.0
transient = 0.1
"""


#: Half a second of the ROM (its transient shortened to fit).
SHORT = {"duration": 0.5, "output.transient": 0.1}


def read_samples(path: Path) -> Dict[str, NDArray[Any]]:
    """samples.csv as exact floats (Rust's `{:e}` is the shortest decimal
    that round-trips, so float() gives back the very f64)."""
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    header, body = rows[0], rows[1:]
    out: Dict[str, NDArray[Any]] = {}
    for i, name in enumerate(header):
        if name == "state":
            out[name] = np.array([ds.STATES.index(r[i]) for r in body], dtype=np.uint8)
        else:
            out[name] = np.array([float(r[i]) for r in body], dtype=np.float64)
    return out


def same_bits(a: NDArray[Any], b: NDArray[Any]) -> bool:
    if a.dtype != b.dtype or a.shape != b.shape:
        return False
    if a.dtype == np.float64:
        return bool(np.array_equal(a.view(np.uint64), b.view(np.uint64)))
    return bool(np.array_equal(a, b))


def without_wall_time(summary: Dict[str, Any]) -> Dict[str, Any]:
    s = json.loads(json.dumps(summary))
    s["run"].pop("wall_time")
    return dict(s)


@pytest.mark.parametrize("text", [ROM, RIG], ids=["rom", "rig"])
def test_samples_equal_the_cli_to_the_bit(
    text: str, cli: str, repo: Path, tmp_path: Path
) -> None:
    scenario = tmp_path / "s.toml"
    scenario.write_text(text.replace("models/", f"{repo}/models/"))
    done = run_cli(cli, ["run", str(scenario), "--out", str(tmp_path / "cli")], tmp_path)
    assert done.returncode == 0, done.stderr
    ref = read_samples(tmp_path / "cli" / "samples.csv")
    r = ds.run(ds.Scenario.load(scenario))
    assert list(r.columns) == list(ds.COLUMNS) == list(ref)
    assert len(r) == len(ref["t"]) > 100
    for name in ds.COLUMNS:
        assert same_bits(r[name], ref[name]), name
    cli_summary = json.loads((tmp_path / "cli" / "summary.json").read_text())
    assert without_wall_time(r.summary) == without_wall_time(cli_summary)
    assert r.status == "completed"


def test_out_writes_the_cli_files(cli: str, tmp_path: Path) -> None:
    scenario = tmp_path / "s.toml"
    scenario.write_text(ROM)
    assert run_cli(cli, ["run", str(scenario), "--out", "cli"], tmp_path).returncode == 0
    r = ds.run(ds.Scenario.load(scenario), out=tmp_path / "py")
    a = (tmp_path / "cli" / "samples.csv").read_bytes()
    assert a == (tmp_path / "py" / "samples.csv").read_bytes()
    on_disk = json.loads((tmp_path / "py" / "summary.json").read_text())
    assert on_disk == r.summary


def test_arrays_are_handed_over_without_a_copy() -> None:
    r = ds.run(ds.Scenario.from_text(ROM).replace(SHORT))
    for name in ds.COLUMNS:
        a = r[name]
        assert not a.flags.owndata, name
        assert a.base is not None and type(a.base).__name__ == "PySliceContainer"
        assert a.flags.c_contiguous and a.flags.writeable
    assert r.rho.dtype == np.float64 and r.state.dtype == np.uint8


def test_summary_fields_are_summary_json(cli: str, tmp_path: Path) -> None:
    r = ds.run(ds.Scenario.from_text(ROM).replace(SHORT))
    assert set(r.summary) == {
        "scenario", "source", "scenario_hash", "model", "drillsim_version",
        "run", "statistics", "settings",
    }
    assert r.summary["drillsim_version"] == ds.__version__


def test_errors_name_file_key_value_rule(cli: str, tmp_path: Path) -> None:
    bad = tmp_path / "bad.toml"
    bad.write_text(ROM.replace("duration = 3.0", "duration = -3.0"))
    with pytest.raises(ds.ScenarioError) as e:
        ds.Scenario.load(bad)
    err = e.value
    assert isinstance(err, ValueError)
    assert (err.file, err.key, err.value) == (str(bad), "duration", "-3")
    assert err.rule and err.line == 4
    # The CLI's message, word for word.
    done = run_cli(cli, ["check", str(bad)], tmp_path)
    assert done.returncode != 0
    assert str(err) in done.stderr

    sc = ds.Scenario.from_text(ROM)
    with pytest.raises(ds.ScenarioError) as e2:
        sc.replace(duration=-3.0)
    assert e2.value.key == "duration" and e2.value.rule == err.rule
    # The rewritten text's lines are nobody's: no line, the source named.
    assert e2.value.line is None and e2.value.file == sc.source
    with pytest.raises(ds.ScenarioError) as e3:
        sc.replace(rig__m_b="heavy")
    assert e3.value.key == "rig.m_b"
    with pytest.raises(ds.ScenarioError):
        sc.replace({"rig.no_such_key": 1.0})
    with pytest.raises(ds.ScenarioError):
        ds.Scenario.from_text("schema = 1\nmodel = 'rom.nope'\n")
    with pytest.raises(ds.ScenarioError) as e4:
        ds.run(sc, rerun="tape")
    assert e4.value.key == "rerun"


def test_replace_is_a_toml_edit() -> None:
    sc = ds.Scenario.from_text(ROM)
    a = sc.replace({"drive.speed_rpm": 60.0}, duration=2.0)
    b = ds.Scenario.from_text(ROM.replace("55.6", "60.0").replace("3.0", "2.0"))
    assert a.duration == 2.0 and sc.duration == 3.0
    assert sc.with_({"drive.speed_rpm": 60.0}, duration=2.0).text == a.text
    ra, rb = ds.run(a), ds.run(b)
    assert same_bits(ra.rho, rb.rho)
    # None removes a key: the default's ramp gives way to a fixed speed.
    d = ds.Scenario.default().replace({"drive.ramp": None, "drive.speed_rpm": 40.0})
    assert "ramp" not in d.text and d.model == "rapier"


def test_sweep_is_the_cli_runs_csv(cli: str, tmp_path: Path) -> None:
    grid = {"mode": "independent", "drive.speed_rpm": [30.0, 50.0, 70.0, 90.0]}
    sweep_toml = ROM.replace("duration = 3.0", "duration = 2.0") + textwrap.dedent(
        """
        [sweep]
        mode = "independent"
        drive.speed_rpm = [30.0, 50.0, 70.0, 90.0]
        """
    )
    (tmp_path / "sw.toml").write_text(sweep_toml)
    done = run_cli(cli, ["sweep", "sw.toml", "--out", "cli", "--threads", "1"], tmp_path)
    assert done.returncode == 0, done.stderr
    ref = (tmp_path / "cli" / "runs.csv").read_text()
    sc = ds.Scenario.from_text(ROM).replace(duration=2.0)
    table = ds.sweep(sc, grid, threads=2)
    assert table.csv == ref
    assert len(table) == 4 and table.report["completed"] == 4
    assert list(table.numbers("drive.speed_rpm")) == [30.0, 50.0, 70.0, 90.0]
    assert isinstance(table["status"], list)
    # Through a sweep folder, as the CLI.
    folder = ds.sweep(ds.Scenario.load(tmp_path / "sw.toml"), threads=1, out=tmp_path / "py")
    assert folder.csv == ref and (tmp_path / "py" / "characteristic.png").exists()


GIL_SCRIPT = """
import json, sys, threading
import drillsim as ds
# Points that would run for a day each: the sweep ends only when the second
# thread, counting in pure Python (it needs the GIL for every step), has
# counted to the end and then asks for the stop. Were the GIL held during
# the sweep, the thread could not count and the sweep would never return.
sc = ds.Scenario.from_text(sys.argv[1]).replace({"duration": 86400.0, "output.sample_rate": 50.0})
go = threading.Event()
counted = []
def count():
    go.wait()
    n = 0
    while n < 1_000_000:
        n += 1
    counted.append(n)
    ds.request_stop()
t = threading.Thread(target=count)
t.start()
go.set()
# allow_large: the budget of a day-long point, which never runs to its end.
table = ds.sweep(sc, {"drive.speed_rpm": [30.0, 40.0, 50.0]}, threads=1, allow_large=True)
t.join()
again = ds.run(sc.replace({"duration": 0.5, "output.transient": 0.1}))
print(json.dumps({"counted": counted, "report": table.report, "again": again.status}))
"""


def test_sweep_releases_the_gil() -> None:
    out = subprocess.run(
        [sys.executable, "-c", GIL_SCRIPT, ROM], capture_output=True, text=True, timeout=300
    )
    assert out.returncode == 0, out.stderr
    m = json.loads(out.stdout)
    assert m["counted"] == [1_000_000]
    assert m["report"]["interrupted"] and not m["report"]["complete"], m
    assert m["report"]["completed"] < 3
    # The stop request was withdrawn when the sweep returned.
    assert m["again"] == "completed"


def test_to_pandas() -> None:
    pd = pytest.importorskip("pandas")
    r = ds.run(ds.Scenario.from_text(ROM).replace(SHORT))
    df = r.to_pandas()
    assert list(df.columns) == list(ds.COLUMNS) and len(df) == len(r)
    assert set(df["state"].cat.categories) == set(ds.STATES)
    assert np.array_equal(df["rho"].to_numpy(), r.rho)
    t = ds.sweep(ds.Scenario.from_text(ROM).replace(duration=2.0), {"drive.speed_rpm": [40.0, 60.0]})
    assert isinstance(t.to_pandas(), pd.DataFrame)


def test_rerun_recording_saved(tmp_path: Path) -> None:
    sc = ds.Scenario.from_text(ROM).replace(SHORT)
    for i, arg in enumerate(("save:{}", "save={}")):  # the spelling and the CLI's
        path = tmp_path / f"r{i}.rrd"
        r = ds.run(sc, rerun=arg.format(path))
        assert path.stat().st_size > 1000 and r.warnings == []
    assert sorted(p.name for p in tmp_path.iterdir()) == ["r0.rrd", "r1.rrd"]


def test_rerun_live_without_a_viewer_falls_back_to_a_file(tmp_path: Path) -> None:
    """connect: to a loopback port nobody listens on: as the CLI, the run
    goes on, saves recording.rrd in its folder and says so."""
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    url = f"rerun+http://127.0.0.1:{port}/proxy"
    r = ds.run(ds.Scenario.from_text(ROM).replace(SHORT), out=tmp_path / "run", rerun=f"connect:{url}")
    assert r.status == "completed"
    assert len(r.warnings) == 1 and f"no Rerun viewer at {url}" in r.warnings[0], r.warnings
    assert (tmp_path / "run" / "recording.rrd").stat().st_size > 1000


def vm_hwm_kib() -> int:
    for line in Path("/proc/self/status").read_text().splitlines():
        if line.startswith("VmHWM:"):
            return int(line.split()[1])
    raise AssertionError("no VmHWM")


MEMORY_SCRIPT = """
import json, sys
import drillsim as ds
sc = ds.Scenario.from_text(sys.argv[1]).replace({"duration": 10.0, "output.sample_rate": 100000.0})
def hwm():
    for line in open("/proc/self/status"):
        if line.startswith("VmHWM:"):
            return int(line.split()[1]) * 1024
before = hwm()
r = ds.run(sc)
after = hwm()
print(json.dumps({"before": before, "after": after, "n": len(r),
                  "nbytes": sum(a.nbytes for a in r.columns.values())}))
"""


@pytest.mark.skipif(not Path("/proc/self/status").exists(), reason="needs /proc")
def test_a_million_samples_do_not_double_peak_memory() -> None:
    out = subprocess.run(
        [sys.executable, "-c", MEMORY_SCRIPT, ROM], capture_output=True, text=True, timeout=600
    )
    assert out.returncode == 0, out.stderr
    m = json.loads(out.stdout)
    assert m["n"] >= 1_000_000
    grew = m["after"] - m["before"]
    # The arrays are the only copy of the record: the peak grows by their
    # size (plus slack), not twice it.
    assert grew < 1.3 * m["nbytes"], m
    print(f"\n1e6 samples: arrays {m['nbytes'] / 2**20:.1f} MiB, peak grew {grew / 2**20:.1f} MiB")


INTERRUPT_SCRIPT = """
import json, os, signal, sys, threading, time
import drillsim as ds
sc = ds.Scenario.from_text(sys.argv[1]).replace({"duration": 100000.0, "output.sample_rate": 50.0})
threading.Timer(1.0, lambda: os.kill(os.getpid(), signal.SIGINT)).start()
t0 = time.perf_counter()
try:
    ds.run(sc, out=sys.argv[2])
    print(json.dumps({"raised": False}))
    sys.exit(0)
except KeyboardInterrupt as e:
    stopped = time.perf_counter() - t0
    r = e.result
    again = ds.run(sc.replace({"duration": 0.5, "output.transient": 0.1}))
    print(json.dumps({"raised": True, "stopped": stopped, "status": r.status, "n": len(r),
                      "t_end": float(r.t[-1]), "again": again.status}))
"""


def test_keyboard_interrupt_stops_a_run_with_whole_outputs(tmp_path: Path) -> None:
    out = subprocess.run(
        [sys.executable, "-c", INTERRUPT_SCRIPT, ROM, str(tmp_path / "run")],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert out.returncode == 0, out.stderr
    m = json.loads(out.stdout)
    assert m["raised"] and m["status"] == "interrupted", m
    # Not a timing: the run asked for 10^5 s of simulated time, so only the
    # stop can have ended it within the subprocess's timeout.
    assert m["n"] > 10
    assert m["again"] == "completed"  # the stop request was withdrawn
    summary = json.loads((tmp_path / "run" / "summary.json").read_text())
    assert summary["run"]["outcome"] == {"status": "interrupted", "interrupted_at": m["t_end"]}
    samples = read_samples(tmp_path / "run" / "samples.csv")
    assert len(samples["t"]) == m["n"] and samples["t"][-1] == m["t_end"]
    assert not list((tmp_path / "run").glob("*.tmp"))


def test_keyboard_interrupt_stops_a_sweep() -> None:
    script = """
import os, signal, sys, threading, time
import drillsim as ds
sc = ds.Scenario.from_text(sys.argv[1]).replace({"duration": 86400.0, "output.sample_rate": 50.0})
threading.Timer(1.0, lambda: os.kill(os.getpid(), signal.SIGINT)).start()
t0 = time.perf_counter()
try:
    ds.sweep(sc, {"drive.speed_rpm": [30.0, 40.0, 50.0, 60.0]}, threads=2, allow_large=True)
except KeyboardInterrupt as e:
    assert e.result.report["interrupted"], e.result.report
    print("interrupted")
"""
    out = subprocess.run(
        [sys.executable, "-c", script, ROM], capture_output=True, text=True, timeout=120
    )
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "interrupted"


def test_model_reduce_continue(cli: str, repo: Path, tmp_path: Path) -> None:
    urdf = ds.model()
    assert "<robot" in urdf
    (tmp_path / "lab.urdf").write_text(urdf)
    red = ds.reduce(str(tmp_path / "lab.urdf"), model="rom.exact3", speed_rpm=60.0)
    sc = ds.Scenario.from_text(red.text)
    assert sc.model == "rom.exact3" and "K_r" in red.table
    # `drillsim reduce` and `drillsim model`: the same scenario and URDF.
    lab = str(tmp_path / "lab.urdf")
    done = run_cli(cli, ["reduce", lab, "--speed-rpm", "60"], tmp_path)
    assert done.returncode == 0 and done.stdout == red.text, done.stderr
    assert run_cli(cli, ["model"], tmp_path).stdout == urdf
    with pytest.raises(ds.ScenarioError):
        ds.reduce(tmp_path / "lab.urdf", pair="steel-ice")
    with pytest.raises(ds.ScenarioError):
        ds.model(tmp_path / "missing.toml")
    scenario = repo / "scenarios" / "continue-exact3-backward-whirl.toml"
    c = ds.continue_(ds.Scenario.load(scenario), 120.0, out=tmp_path / "cont", max_points=8)
    assert len(c.branches) >= 2 and c.out == str(tmp_path / "cont")
    args = ["continue", str(scenario), "--to", "120", "--max-points", "8", "--out", "cli"]
    done = run_cli(cli, args, tmp_path)
    assert done.returncode == 0, done.stderr
    for name in ("branches.csv", "points.csv"):
        assert (tmp_path / "cli" / name).read_text() == (tmp_path / "cont" / name).read_text(), name
    assert c.branches.csv == (tmp_path / "cli" / "branches.csv").read_text()
    with pytest.raises(ds.ScenarioError):
        ds.calibrate(tmp_path / "missing.toml")


def test_stubs_ship_with_the_package() -> None:
    pkg = Path(ds.__file__).parent
    assert (pkg / "py.typed").exists() and (pkg / "_drillsim.pyi").exists()
    # Installed, not the source tree.
    assert "site-packages" in str(pkg) or os.environ.get("DRILLSIM_PY_SOURCE_OK")


def test_the_docs_five_lines_run(repo: Path, tmp_path: Path) -> None:
    """docs/python.md's first example (the README's too), as a user pastes it."""
    doc = (repo / "docs" / "python.md").read_text()
    section = doc.split("## Five lines", 1)[1]
    code = section.split("```python\n", 1)[1].split("```", 1)[0]
    done = subprocess.run(
        [sys.executable, "-c", code], cwd=tmp_path, capture_output=True, text=True, timeout=300
    )
    assert done.returncode == 0, done.stderr
    fraction, rho_max = (float(x) for x in done.stdout.split()[:2])
    assert 0.0 <= fraction <= 1.0 and rho_max > 0.0


def test_calibrate_is_the_cli(cli: str, repo: Path, tmp_path: Path) -> None:
    """A three-point calibration of a cheap two-segment rig: the Python
    call writes the same calibrated rig as `drillsim calibrate`."""
    rig = (repo / "models" / "lab-rig-nominal.toml").read_text()
    assert "segments = 8 " in rig
    (tmp_path / "rig.toml").write_text(rig.replace("segments = 8 ", "segments = 2 "))
    (tmp_path / "orbit.toml").write_text(
        textwrap.dedent(
            f"""\
            schema = 1
            name = "orbit"
            model = "rapier"
            duration = 4.0
            [rig]
            urdf = "{repo}/models/lab-rig-nominal.urdf"
            [contact]
            law = "switch"
            pair = "rubber-aluminium"
            [drive]
            speed_rpm = 40.0
            [rapier]
            dt = 1e-3
            [output]
            sample_rate = 100.0
            transient = 2.0
            """
        )
    )
    (tmp_path / "spec.toml").write_text(
        textwrap.dedent(
            """\
            name = "tiny"
            rig = "rig.toml"
            [[parameter]]
            key = "imbalance.mass"
            min = 0.01
            max = 0.05
            count = 3
            [[observation]]
            name = "orbit at 40 rpm"
            scenario = "orbit.toml"
            metric = "rho_mean"
            target = 0.004
            sigma = 0.001
            """
        )
    )
    spec = str(tmp_path / "spec.toml")  # named in the files' headers
    done = run_cli(cli, ["calibrate", "--threads", "1", spec, "--out", str(tmp_path / "cli")], tmp_path)
    assert done.returncode == 0, done.stderr
    result = ds.calibrate(spec, out=tmp_path / "py", threads=2)
    assert result["evaluations"] == 3 and result["name"] == "tiny"
    assert result["parameters"][0]["value"] in (0.01, 0.03, 0.05)
    for name in ("tiny-calibrated.toml", "tiny-calibrated.urdf"):
        assert (tmp_path / "py" / name).read_bytes() == (tmp_path / "cli" / name).read_bytes(), name
