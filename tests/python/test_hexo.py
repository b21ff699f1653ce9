"""The Python package against the command-line tool: the same numbers, the same messages."""
import csv
import json
import math
import pathlib
import subprocess

import numpy as np
import pytest

import hexo

TRIAL_OPTIONS = dict(pelvis_to_hip=(-0.0724, -0.0677))


def run_cli(hexo_cli, out: pathlib.Path, *args):
    """Runs `hexo id --out OUT ARGS`; returns (exit code, stderr)."""
    p = subprocess.run([hexo_cli, "id", "--out", str(out), *map(str, args)], capture_output=True, text=True)
    return p.returncode, p.stderr


def read_id_csv(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    return rows[0], rows[1:]


def assert_equals_csv(result, out: pathlib.Path):
    """Every column of id.csv, value for value (the CSV holds each double's shortest exact text)."""
    header, rows = read_id_csv(out / "id.csv")
    assert list(result) == header
    assert all(len(result[n]) == len(rows) for n in header)
    for c, name in enumerate(header):
        column = [r[c] for r in rows]
        if name == "support":
            assert list(result[name]) == column
        else:
            assert result[name].dtype == np.float64
            expected = np.array([float(v) for v in column])
            mismatch = np.flatnonzero(result[name] != expected)
            assert mismatch.size == 0, f"{name}: row {mismatch[0]}: {result[name][mismatch[0]]} != {expected[mismatch[0]]}"


def assert_summary_equal(result, out: pathlib.Path):
    cli = json.loads((out / "summary.json").read_text())
    py = result.summary
    cli.pop("pictures")  # the command line's pictures (the package draws none)
    for s in (cli, py):
        s.pop("wall_time_s")
        s["parameters"].pop("model")  # the package's copy of the shipped model, or the same path
    assert py == cli


def test_default_run_equals_cli(hexo_cli, tmp_path):
    rc, err = run_cli(hexo_cli, tmp_path / "cli")
    assert rc == 0, err
    result = hexo.inverse_dynamics(hexo.load_system(), hexo.default_gait())
    assert len(result["time_s"]) == 1000
    assert_equals_csv(result, tmp_path / "cli")
    assert_summary_equal(result, tmp_path / "cli")


def test_options_map_as_on_the_command_line(hexo_cli, tmp_path):
    rc, err = run_cli(hexo_cli, tmp_path / "cli", "--samples", 400, "--split", "ren", "--ds-horizontal", "share",
                      "--exo-delay", 0.02, "--strap-stiffness", 2500, "--load-share", "paper", "--fit", "contact")
    assert rc == 0, err
    result = hexo.inverse_dynamics(hexo.load_system(), hexo.default_gait(samples=400), split="ren", ds_horizontal="share",
                                   exo_delay=0.02, strap_stiffness=2500, load_share="paper", fit="contact")
    assert_equals_csv(result, tmp_path / "cli")
    assert_summary_equal(result, tmp_path / "cli")
    # and they act: the default options give other torques
    default = hexo.inverse_dynamics(hexo.load_system(), hexo.default_gait(samples=400))
    assert np.max(np.abs(default["human_hip_r_torque_Nm"] - result["human_hip_r_torque_Nm"])) > 1.0


def test_shared_trial_equals_cli(hexo_cli, trial, models, tmp_path):
    ik = trial / "IK" / "subject01_walk_IK.mot"
    grf = trial / "ExperimentalData" / "subject01_walk_grf.mot"
    model = models / "subject01_exo.urdf"
    rc, err = run_cli(hexo_cli, tmp_path / "cli", "--model", model, "--gait", ik, "--grf", grf, "--pelvis-to-hip", -0.0724, -0.0677,
                      "--input-cutoff", 6, "--cycle", "right")
    assert rc == 0, err
    gait = hexo.read_gait(ik, **TRIAL_OPTIONS)
    result = hexo.inverse_dynamics(hexo.load_system(model), gait, grf=grf, input_cutoff=6, cycle="right")
    assert_equals_csv(result, tmp_path / "cli")
    cli = json.loads((tmp_path / "cli" / "summary.json").read_text())
    assert result.summary["parameters"]["model"] == cli["parameters"]["model"] == str(model)
    assert_summary_equal(result, tmp_path / "cli")
    # the right cycle of the trial, its measured reactions on the wearer's right foot at heel strike
    t0, t1 = result.summary["written_time_range_s"]
    assert 0.5 < t0 < 0.8 and 1.7 < t1 < 2.0
    assert result["grf_human_r_Fy_N"][0] > 20


def test_events_as_on_the_command_line(hexo_cli, trial, models, tmp_path):
    """The gait events given from Python (a dict of times, or --events specs) are the command line's --events."""
    ik = trial / "IK" / "subject01_walk_IK.mot"
    model = models / "subject01_exo.urdf"
    specs = ["right_strike=0.6183,1.8533", "right_off=0.165,1.41", "left_strike=1.2467,2.46", "left_off=0.7883,2.0183"]
    cli_args = [a for spec in specs for a in ("--events", spec)]
    rc, err = run_cli(hexo_cli, tmp_path / "cli", "--model", model, "--gait", ik, "--cycle", "right", *cli_args)
    assert rc == 0, err
    system = hexo.load_system(model)
    gait = hexo.read_gait(ik, system=system)
    events = {"right_strike": [0.6183, 1.8533], "right_off": [0.165, 1.41], "left_strike": [1.2467, 2.46], "left_off": [0.7883, 2.0183]}
    by_dict = hexo.inverse_dynamics(system, gait, events=events, cycle="right")
    assert_equals_csv(by_dict, tmp_path / "cli")
    by_specs = hexo.inverse_dynamics(system, gait, events=specs, cycle="right")
    assert np.array_equal(by_specs["human_hip_r_torque_Nm"], by_dict["human_hip_r_torque_Nm"])
    with pytest.raises(hexo.InputError, match="events"):
        hexo.inverse_dynamics(system, gait, events={"right_strike": ["soon"]})


def test_a_gait_s_arrays_are_read_only_and_the_package_says_its_version():
    g = hexo.default_gait(50)
    for a in (g.time_s, g.angles_rad, g.lumbar_rad, g.base_m):
        assert not a.flags.writeable
        with pytest.raises(ValueError):
            a[...] = 0  # a copy: a write would change nothing, so it is refused
    assert hexo.__version__ not in ("", "unknown")
    assert hexo.InputError.__doc__ and hexo.ComputationError.__doc__


def test_values_of_the_wrong_kind_name_their_option():
    S = hexo.load_system()
    g = hexo.default_gait(100.0)  # a count written as a float
    assert len(g.time_s) == 100
    assert len(hexo.default_gait(1e2).time_s) == 100
    with pytest.raises(hexo.InputError, match="samples: expected a number, got '100'"):
        hexo.default_gait("100")
    with pytest.raises(hexo.InputError, match="exo_delay: expected a number, got True"):
        hexo.inverse_dynamics(S, g, exo_delay=True)
    with pytest.raises(hexo.InputError, match="no_straps=1; expected True or False"):
        hexo.inverse_dynamics(S, g, no_straps=1)
    with pytest.raises(hexo.InputError, match="grf is empty; expected a path"):
        hexo.inverse_dynamics(S, g, grf="")
    with pytest.raises(hexo.InputError, match="path is empty"):
        hexo.load_system("")
    with pytest.raises(hexo.InputError, match="mass: nan kg; expected a finite number"):
        hexo.load_system(height=1.8, mass=float("nan"))
    # KEY=VALUE options take a dict as well
    a = hexo.inverse_dynamics(S, g, exo_mode="assist", assist={"hip": 0.3, "knee": 0.2})
    b = hexo.inverse_dynamics(S, g, exo_mode="assist", assist="hip=0.3,knee=0.2")
    assert np.array_equal(a["exo_hip_r_torque_Nm"], b["exo_hip_r_torque_Nm"])


def test_a_result_that_is_not_one_raises_as_the_cli_exits_3(hexo_cli, trial, tmp_path):
    # the raw 60 Hz trial fitted without its low-pass: the wearer needs more than their weight from the
    # base residual (the command line's exit 3, tests/cli_test.sh)
    ik = trial / "IK" / "subject01_walk_IK.mot"
    rc, err = run_cli(hexo_cli, tmp_path / "cli", "--gait", ik, "--pelvis-to-hip", -0.0724, -0.0677, "--fit", "full", "--input-cutoff", 0)
    assert rc == 3, err
    gait = hexo.read_gait(ik, **TRIAL_OPTIONS)
    with pytest.raises(hexo.ComputationError, match="more than the wearer's weight") as e:
        hexo.inverse_dynamics(hexo.load_system(), gait, fit="full", input_cutoff=0)
    assert isinstance(e.value, RuntimeError)
    # with the default low-pass the same call is a result
    assert hexo.inverse_dynamics(hexo.load_system(), gait, fit="full").summary["parameters"]["input_cutoff_Hz"] == 6


def test_arrays_give_what_the_same_numbers_in_a_file_give(tmp_path):
    base = hexo.default_gait(samples=200)
    t, deg = base.time_s, np.degrees(base.angles_rad)
    path = tmp_path / "gait.csv"
    with open(path, "w") as f:
        f.write("time," + ",".join(n + "_deg" for n in hexo.angle_names) + "\n")
        for k in range(len(t)):
            f.write(",".join(repr(float(v)) for v in [t[k], *deg[k]]) + "\n")
    from_file = hexo.read_gait(path)
    from_arrays = hexo.gait_from_arrays(t, deg, unit="deg")
    assert np.array_equal(from_file.angles_rad, from_arrays.angles_rad)
    assert np.array_equal(from_file.time_s, t)
    sys = hexo.load_system()
    a, b = hexo.inverse_dynamics(sys, from_file), hexo.inverse_dynamics(sys, from_arrays)
    assert all(np.array_equal(a[n], b[n]) for n in a)
    # radians: the same angles
    assert np.allclose(hexo.gait_from_arrays(t, base.angles_rad, unit="rad").angles_rad, base.angles_rad, rtol=0, atol=1e-15)


def test_read_gait_with_a_column_map(tmp_path):
    """A lab's own names, the knees as flexion (the other sign), seconds in 't_s': the same gait."""
    base = hexo.default_gait(samples=100)
    deg = np.degrees(base.angles_rad)
    plain, lab = tmp_path / "plain.csv", tmp_path / "lab.csv"
    names = ["trunk", "hipR", "kneeFlexR", "ankleR", "hipL", "kneeFlexL", "ankleL"]
    with open(plain, "w") as f, open(lab, "w") as g:
        f.write("time," + ",".join(n + "_deg" for n in hexo.angle_names) + "\n")
        g.write("t_s," + ",".join(names) + "\n")
        for k, t in enumerate(base.time_s):
            row = [float(v) for v in deg[k]]
            f.write(",".join(repr(v) for v in [float(t), *row]) + "\n")
            row[2], row[5] = -row[2], -row[5]
            g.write(",".join(repr(v) for v in [float(t), *row]) + "\n")
    columns = dict(zip(hexo.angle_names, names))
    columns["knee_r"], columns["knee_l"] = "-kneeFlexR", "-kneeFlexL"
    mapped = hexo.read_gait(lab, columns=columns, angle_unit="deg", time_column="t_s")
    assert np.array_equal(mapped.angles_rad, hexo.read_gait(plain).angles_rad)
    with pytest.raises(ValueError, match="missing column .pitch_deg."):  # without the map: not hexo's names
        hexo.read_gait(lab, time_column="t_s")


def cli_message(hexo_cli, tmp_path, *args):
    rc, err = run_cli(hexo_cli, tmp_path / "bad", *args)
    assert rc == 2
    lines = [l for l in err.splitlines() if l and not l.startswith("Run with --help")]
    return lines[0].removeprefix("hexo: error: ")


@pytest.mark.parametrize("kwargs, args", [
    (dict(split="bogus"), ["--split", "bogus"]),
    (dict(exo_delay=0.5), ["--exo-delay", 0.5]),
    (dict(exo_delay=math.nan), ["--exo-delay", "nan"]),
    (dict(pivot_height=0.3, ds_horizontal="share"), ["--pivot-height", 0.3, "--ds-horizontal", "share"]),
    (dict(fit="always"), ["--fit", "always"]),
    (dict(cycle="sideways"), ["--cycle", "sideways"]),
])
def test_bad_options_raise_the_cli_message(hexo_cli, tmp_path, kwargs, args):
    expected = cli_message(hexo_cli, tmp_path, *args)
    with pytest.raises(ValueError) as e:
        hexo.inverse_dynamics(hexo.load_system(), hexo.default_gait(samples=100), **kwargs)
    assert str(e.value) == expected
    assert isinstance(e.value, hexo.InputError)


def test_bad_files_raise_value_errors_naming_them(hexo_cli, tmp_path):
    bad = tmp_path / "bad.csv"
    bad.write_text("time,pitch_deg,hip_r_deg\n0,0,0\n")
    with pytest.raises(ValueError, match="knee_r_deg") as e:
        hexo.read_gait(bad)
    assert str(e.value) == cli_message(hexo_cli, tmp_path, "--gait", bad)
    with pytest.raises(ValueError, match="missing.urdf"):
        hexo.load_system(tmp_path / "missing.urdf")
    urdf = tmp_path / "broken.urdf"
    urdf.write_text("<robot name='x'><link name='a'/>")
    with pytest.raises(ValueError, match="broken.urdf"):
        hexo.load_system(urdf)
    with pytest.raises(ValueError, match="File does not exist"):
        hexo.inverse_dynamics(hexo.load_system(), hexo.default_gait(100), grf=tmp_path / "none.mot")
    plates = tmp_path / "plates.mot"
    plates.write_text("plates\nendheader\ntime\n0\n")
    with pytest.raises(ValueError, match="a recorded --gait"):
        hexo.inverse_dynamics(hexo.load_system(), hexo.default_gait(100), grf=plates)


def test_bad_arrays_raise_value_errors():
    t = np.linspace(0, 1, 50)
    a = np.zeros((50, 7))
    with pytest.raises(ValueError, match=r"expected \(50, 7\)"):
        hexo.gait_from_arrays(t, a[:, :6])
    t2 = t.copy()
    t2[10] = t2[9]
    with pytest.raises(ValueError, match="row 11, column 'time'.*increase strictly"):
        hexo.gait_from_arrays(t2, a)
    a2 = a.copy()
    a2[3, 2] = math.nan
    with pytest.raises(ValueError, match="row 4, column 'knee_r_deg'"):
        hexo.gait_from_arrays(t, a2)
    with pytest.raises(ValueError, match="beyond 180 deg"):
        hexo.gait_from_arrays(t, a + 200)
    with pytest.raises(ValueError, match="unknown option 'splitt'"):
        hexo.inverse_dynamics(hexo.load_system(), hexo.default_gait(100), splitt="ren")
    with pytest.raises(ValueError, match="unknown option 'samples'"):  # a read option, not one of the run
        hexo.inverse_dynamics(hexo.load_system(), hexo.default_gait(100), samples=10)
    with pytest.raises(ValueError, match="--samples"):
        hexo.default_gait(samples=5)


def test_arrays_and_the_default_gait_are_checked_as_the_command_line_checks_files():
    """The bounds of a recording and the low-pass's cut-off hold for a gait from arrays too, and the
    default gait is never filtered (the command line refuses --input-cutoff there)."""
    S = hexo.load_system()
    ref = hexo.default_gait(100)
    t, a = ref.time_s, np.degrees(ref.angles_rad)
    with pytest.raises(hexo.InputError, match="time 2e\\+06 s is beyond"):
        hexo.inverse_dynamics(S, hexo.gait_from_arrays(t + 2e6, a))
    with pytest.raises(hexo.InputError, match="expected samples at least 1e-05 s apart"):
        hexo.inverse_dynamics(S, hexo.gait_from_arrays(t * 1e-5, a))
    with pytest.raises(hexo.InputError, match="the default gait is a smooth series, never filtered"):
        hexo.inverse_dynamics(S, ref, input_cutoff=6)
    with pytest.raises(hexo.InputError, match="is sampled at .* Hz .* expected a cut-off below half of it"):
        hexo.inverse_dynamics(S, hexo.gait_from_arrays(t, a), input_cutoff=1000)
    # a gait from arrays without a base path is warned of as a file without pelvis translation is
    r = hexo.inverse_dynamics(S, hexo.gait_from_arrays(t, a), fit="none")
    assert any("has no pelvis translation" in w for w in r.summary["warnings"]), r.summary["warnings"]


UNITS = ("_s", "_deg", "_Nm", "_N", "_m", "_mm")


def test_shapes_units_and_pandas():
    n = 300
    result = hexo.inverse_dynamics(hexo.load_system(), hexo.default_gait(samples=n))
    assert set(result["support"]) == {"right", "left", "double"}
    code = {"right": 1, "left": 2, "double": 3}
    assert [code[s] for s in result["support"]] == list(result["support_code"].astype(int))
    for name, column in result.items():
        assert column.shape == (n,), name
        assert name in ("support", "support_code") or name.endswith(UNITS), f"{name}: no unit in the name"
        if name != "support":
            assert np.all(np.isfinite(column)), name
    # an unloaded foot: no force and the defined centre of pressure 0
    unloaded = result["support"] == "left"
    assert np.all(result["grf_human_r_Fy_N"][unloaded] == 0) and np.all(result["grf_human_r_cop_x_m"][unloaded] == 0)
    assert result.summary["parameters"]["samples"] == n
    pandas = pytest.importorskip("pandas")
    df = result.to_pandas()
    assert isinstance(df, pandas.DataFrame) and list(df.columns) == list(result) and len(df) == n


def test_numpy_reads_id_csv(hexo_cli, tmp_path):
    rc, err = run_cli(hexo_cli, tmp_path / "cli")
    assert rc == 0, err
    path = tmp_path / "cli" / "id.csv"
    header, _ = read_id_csv(path)
    numeric = [c for c, n in enumerate(header) if n != "support"]
    table = np.loadtxt(path, delimiter=",", skiprows=1, usecols=numeric)
    assert table.shape == (1000, len(header) - 1) and np.all(np.isfinite(table))
    named = np.genfromtxt(path, delimiter=",", names=True, dtype=None, encoding="utf-8")
    assert set(named["support"]) == {"right", "left", "double"} and np.all(np.isfinite(named["grf_human_l_cop_x_m"]))


def test_objects_describe_themselves():
    sys = hexo.load_system()
    assert sys.human_mass_kg > 50 and 11 < sys.exo_mass_kg < 13 and len(sys.straps) == 4
    g = hexo.default_gait(samples=100)
    assert len(g) == 100 and g.angles_rad.shape == (100, 7) and g.periodic and g.period_s == pytest.approx(1.235)


def _hip_peak(system, gait):
    """A worker of another process (test_models_and_gaits_pickle): the wearer's right hip's peak torque."""
    return float(np.abs(hexo.inverse_dynamics(system, gait)["human_hip_r_torque_Nm"]).max())


def test_models_and_gaits_pickle(tmp_path):
    """A System and a Gait survive pickle (multiprocessing sends its arguments so): the copies give the
    same numbers, bit for bit, a model's copy without the file it was loaded from, and in another
    process too."""
    import concurrent.futures
    import multiprocessing
    import pickle
    import shutil

    urdf = tmp_path / "model.urdf"
    shutil.copy(hexo.load_system().path, urdf)
    system = hexo.load_system(urdf)
    t = np.linspace(0, 1.2, 121)
    recorded = hexo.gait_from_arrays(t, np.degrees(hexo.default_gait(121).angles_rad), lumbar=np.full(121, -5.0),
                                     base=np.column_stack([1.1 * t, 0.9 + 0.01 * np.sin(10 * t)]), name="arrays")
    cases = [(system, hexo.default_gait(200), {}), (hexo.load_system(height=1.62, mass=58), recorded, {"input_cutoff": 0}),
             (system, recorded, {"events": {"right_strike": 0.1, "right_off": 0.85, "left_strike": 0.7, "left_off": 0.25}})]
    copies = pickle.loads(pickle.dumps(cases))
    urdf.unlink()  # the copy carries the model's text, not its path
    for (s, g, options), (s2, g2, options2) in zip(cases, copies):
        assert (s2.path, s2.human_mass_kg, s2.exo_mass_kg, s2.straps) == (s.path, s.human_mass_kg, s.exo_mass_kg, s.straps)
        assert (g2.name, len(g2), g2.periodic, g2.period_s) == (g.name, len(g), g.periodic, g.period_s)
        for a in ("time_s", "angles_rad", "lumbar_rad", "base_m"):
            assert np.array_equal(getattr(g2, a), getattr(g, a)), a
        a, b = hexo.inverse_dynamics(s, g, **options), hexo.inverse_dynamics(s2, g2, **options2)
        assert list(a) == list(b)
        for name in a:
            assert np.array_equal(a[name], b[name]), name
    system, gait, _ = cases[0]
    with concurrent.futures.ProcessPoolExecutor(1, mp_context=multiprocessing.get_context("spawn")) as pool:
        assert pool.submit(_hip_peak, system, gait).result(timeout=120) == _hip_peak(system, gait)
    # every protocol (the extension's own pickling needs 2 or more; 0 and 1 ended the interpreter)
    for protocol in range(pickle.HIGHEST_PROTOCOL + 1):
        s2, g2 = pickle.loads(pickle.dumps((system, gait), protocol=protocol))
        assert s2.path == system.path and np.array_equal(g2.angles_rad, gait.angles_rad), protocol
    # a pickle of another layout is refused, not misread
    state = gait.__getstate__()
    with pytest.raises(hexo.InputError, match="another hexo version"):
        hexo.Gait.__new__(hexo.Gait).__setstate__((2,) + tuple(state[1:]))
    with pytest.raises(hexo.InputError, match="do not match"):
        hexo.Gait.__new__(hexo.Gait).__setstate__(state[:2] + (state[2][:-1],) + tuple(state[3:]))


def test_the_gil_is_released_during_the_computation():
    """A Python thread keeps running while another thread's inverse dynamics runs in C++: with the
    GIL held, its ticks would stop for the whole C++ part (summary's wall_time_s, about 0.5 s here)."""
    import threading
    import time

    system, gait = hexo.load_system(), hexo.default_gait(samples=100000)
    result = {}
    # fit="none": the recursion alone (the motion fit of 100 000 samples would take minutes)
    worker = threading.Thread(target=lambda: result.setdefault("r", hexo.inverse_dynamics(system, gait, fit="none")))
    ticks = []
    worker.start()
    while worker.is_alive():
        ticks.append(time.perf_counter())
    worker.join()
    inside = result["r"].summary["wall_time_s"]
    assert len(ticks) > 2
    assert max(np.diff(ticks)) < inside / 2, f"the main thread stopped for {max(np.diff(ticks)):.3f} s of the {inside:.3f} s in C++"


def test_verify_equals_cli(hexo_cli, tmp_path):
    out = tmp_path / "cli"
    p = subprocess.run([hexo_cli, "verify", "--samples", "100", "--replay", "exo", "--torques", "reference", "--fit", "none", "--out", str(out)],
                       capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    result = hexo.verify(hexo.load_system(), hexo.default_gait(samples=100), replay="exo", torques="reference", fit="none")
    assert result.within_paper_bands and result.passed  # as the CLI's exit code 0
    header, rows = read_id_csv(out / "verify.csv")
    assert list(result) == header and len(rows) == len(result["time_s"]) >= 100
    for c, name in enumerate(header):
        expected = np.array([float(r[c]) if r[c] else np.nan for r in rows])
        assert np.array_equal(result[name], expected, equal_nan=True), name

    def strip(d):  # wall times differ run to run, the model's path between the package and the tool
        return {k: strip(v) for k, v in d.items() if "wall" not in k and k != "model"} if isinstance(d, dict) else d

    cli = json.loads((out / "summary.json").read_text())
    cli.pop("pictures")  # the command line's pictures (the package draws none)
    assert strip(result.summary) == strip(cli)
    assert result.summary["parameters"]["replay_torque_driven"] == "exo"


def test_verify_bad_options_raise_the_cli_message(hexo_cli, tmp_path):
    p = subprocess.run([hexo_cli, "verify", "--replay", "everyone", "--out", str(tmp_path / "bad")], capture_output=True, text=True)
    assert p.returncode == 2
    with pytest.raises(ValueError) as e:
        hexo.verify(hexo.load_system(), hexo.default_gait(samples=100), replay="everyone")
    assert str(e.value) == p.stderr.splitlines()[0]
    with pytest.raises(ValueError, match="--cycle each: hexo verify verifies one range of samples"):
        hexo.verify(hexo.load_system(), hexo.default_gait(samples=100), cycle="each")


def test_exo_modes_as_on_the_command_line(hexo_cli, tmp_path):
    """The exo modes and design options (docs/design_studies.md) map as on the command line."""
    rc, err = run_cli(hexo_cli, tmp_path / "cli", "--samples", 200, "--fit", "none", "--exo-mode", "assist", "--assist", "hip=0.3,knee=0.2",
                      "--exo-mass-scale", 1.5, "--exo-knee-offset", 20, 0, "--no-figures")
    assert rc == 0, err
    result = hexo.inverse_dynamics(hexo.load_system(), hexo.default_gait(samples=200), fit="none", exo_mode="assist",
                                   assist="hip=0.3,knee=0.2", exo_mass_scale=1.5, exo_knee_offset=(20, 0))
    assert_equals_csv(result, tmp_path / "cli")
    cli = json.loads((tmp_path / "cli" / "summary.json").read_text())
    for s in (cli, result.summary):
        s.pop("wall_time_s")
        s["parameters"].pop("model")
    assert result.summary == cli
    assert result.summary["energetics"]["exo"]["hip_r"]["peak_torque_Nm"] > 1
    with pytest.raises(hexo.InputError, match="exo_mode"):
        hexo.verify(hexo.load_system(), hexo.default_gait(samples=100), exo_mode="passive")


def test_assist_profile_link_masses_and_strap_positions_as_on_the_command_line(hexo_cli, tmp_path):
    """--assist-profile, --exo-link-mass and --strap-position (docs/design_studies.md) map as on the command line."""
    profile = tmp_path / "profile.csv"
    profile.write_text("cycle_percent,hip_r_Nm,knee_l_Nm_per_kg\n0,10,0.1\n25,10,0.1\n50,10,0.1\n75,10,0.1\n")
    options = ["--exo-mode", "assist", "--assist-profile", profile, "--assist-scale", 0.5, "--exo-link-mass", "thigh=3,foot_l=0.6",
               "--strap-position", "shank_r=250"]
    rc, err = run_cli(hexo_cli, tmp_path / "cli", "--samples", 200, "--fit", "none", "--no-figures", *options)
    assert rc == 0, err
    system, gait = hexo.load_system(), hexo.default_gait(samples=200)
    result = hexo.inverse_dynamics(system, gait, fit="none", exo_mode="assist", assist_profile=str(profile), assist_scale=0.5,
                                   exo_link_mass="thigh=3,foot_l=0.6", strap_position="shank_r=250")
    assert_equals_csv(result, tmp_path / "cli")
    assert np.allclose(result["exo_hip_r_torque_Nm"], 5, rtol=0, atol=1e-9)  # 10 N m x 0.5
    assert np.allclose(result["exo_hip_l_torque_Nm"], 0, rtol=0, atol=1e-9)  # no column: no torque
    design = result.summary["parameters"]["exo_design"]
    assert abs(design["exo_mass_kg"] - (12 - 2 * 2.1 + 2 * 3 - 0.4 + 0.6)) < 1e-9
    with pytest.raises(hexo.InputError, match="strap-position 'shank_r=5': shank_r = 5 mm; expected 30 to"):
        hexo.inverse_dynamics(system, gait, fit="none", strap_position="shank_r=5")


@pytest.mark.parametrize("option", [dict(no_figures=True), dict(frame_time=0.3), dict(compare="reference.sto"), dict(out="results"),
                                    dict(force=True), dict(sto=True)])
def test_picture_and_file_options_are_refused_not_ignored(option):
    """The command line's picture and output options have nothing to act on in the package: a ValueError
    that says so, for inverse_dynamics and verify, and at the extension's own level too."""
    system, gait = hexo.load_system(), hexo.default_gait(samples=100)
    (key,) = option
    for function in (hexo.inverse_dynamics, hexo.verify):
        with pytest.raises(ValueError, match=f"'{key}' is an option of the command line's pictures and files") as e:
            function(system, gait, **option)
        assert isinstance(e.value, hexo.InputError)
    flag = "--" + key.replace("_", "-")
    args = [flag] if isinstance(option[key], bool) else [flag, str(option[key])]
    with pytest.raises(hexo.InputError, match=f"{flag} is an option of the command line's pictures and files"):
        hexo._core.inverse_dynamics(system, gait, args)
    # (--compare and --sto are hexo id's only: hexo verify's own parser names them as unexpected)
    with pytest.raises(hexo.InputError, match=flag if key in ("compare", "sto") else f"{flag} is an option of the command line's pictures"):
        hexo._core.verify(system, gait, args)


def test_a_model_from_height_and_mass_is_the_cli_s(hexo_cli, tmp_path):
    """load_system(height=, mass=) and write_model() are hexo model's, file and results."""
    p = subprocess.run([hexo_cli, "model", "--height", "1.8034", "--mass", "72.6", "--out", str(tmp_path / "cli.urdf")],
                       capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    written = hexo.write_model(tmp_path / "py.urdf", height=1.8034, mass=72.6)
    assert (tmp_path / "py.urdf").read_bytes() == (tmp_path / "cli.urdf").read_bytes()
    assert written.path == str(tmp_path / "py.urdf")
    with pytest.raises(ValueError, match="exists; give --force"):
        hexo.write_model(tmp_path / "py.urdf", height=1.8034, mass=72.6)
    hexo.write_model(tmp_path / "py.urdf", height=1.8034, mass=72.6, force=True)
    system = hexo.load_system(height=1.8034, mass=72.6)
    assert system.human_mass_kg == pytest.approx(72.6, rel=1e-12)
    assert system.exo_mass_kg == pytest.approx(12.0, rel=1e-12)
    assert not system.has_torso
    # the same inverse dynamics as the command line on the file
    rc, err = run_cli(hexo_cli, tmp_path / "run", "--model", tmp_path / "cli.urdf", "--samples", 200)
    assert rc == 0, err
    result = hexo.inverse_dynamics(system, hexo.default_gait(samples=200))
    assert_equals_csv(result, tmp_path / "run")
    # bad input: the command line's messages
    with pytest.raises(ValueError, match=r"--height 3.1: expected a stature in m within \[1, 2.5\]"):
        hexo.load_system(height=3.1, mass=70)
    with pytest.raises(ValueError, match=r"--mass 12: expected a body mass in kg within \[25, 300\]"):
        hexo.load_system(height=1.8, mass=12)
    with pytest.raises(ValueError, match="--mass is required"):
        hexo.load_system(height=1.8)
    with pytest.raises(ValueError, match="not both"):
        hexo.load_system(tmp_path / "cli.urdf", height=1.8, mass=70)


def test_a_subject_file_model_carries_its_pelvis_offset(trial, models):
    """hexo model --subject from Python; a model with <hexo:pelvis> places a motion file's pelvis path."""
    system = hexo.load_system(subject=models / "subject01.json")
    assert system.has_torso
    shipped = hexo.load_system(models / "subject01_exo.urdf")
    assert system.human_mass_kg == shipped.human_mass_kg
    mot = trial / "IK" / "subject01_walk_IK.mot"
    with pytest.raises(ValueError, match="not known to the model or the command line"):
        hexo.read_gait(mot)
    by_model = hexo.read_gait(mot, system=shipped)
    by_option = hexo.read_gait(mot, pelvis_to_hip=(-0.0724, -0.0677))
    assert np.array_equal(by_model.base_m, by_option.base_m) and by_model.base_m.shape[0] == len(by_model)


def test_the_residual_reduction_s_torso_is_the_cli_s(hexo_cli, trial, models, tmp_path):
    """write_model(subject=, residuals=) writes hexo model --residuals-gait's file, byte for byte."""
    ik = trial / "IK" / "subject01_walk_IK.mot"
    grf = trial / "ExperimentalData" / "subject01_walk_grf.mot"
    subject = models / "subject01.json"
    p = subprocess.run([hexo_cli, "model", "--subject", str(subject), "--residuals-gait", str(ik), "--residuals-grf", str(grf),
                        "--residuals-cycle", "right", "--out", str(tmp_path / "cli.urdf")], capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    hexo.write_model(tmp_path / "py.urdf", subject=subject, residuals=(ik, grf), residuals_cycle="right")
    assert (tmp_path / "py.urdf").read_bytes() == (tmp_path / "cli.urdf").read_bytes()
    assert hexo.load_system(subject=subject, residuals=(ik, grf), residuals_cycle="right").has_torso
    # bad input: the command line's messages
    with pytest.raises(ValueError, match="--residuals-gait sets a subject's torso: give it with --subject"):
        hexo.load_system(height=1.8, mass=70, residuals=(ik, grf))
    with pytest.raises(ValueError, match="expected \\(gait, grf\\)"):
        hexo.load_system(subject=subject, residuals=ik)
    with pytest.raises(ValueError, match="--residuals-cycle: sideways"):
        hexo.load_system(subject=subject, residuals=(ik, grf), residuals_cycle="sideways")
