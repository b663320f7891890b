"""The Python package against the Rust CLI's JSON for the same model, and against an
independent numpy computation (the direct second-order solve); errors, names and shapes."""

import json
import pathlib
import shutil
import subprocess

import numpy as np
import pytest

import ridelab

REPO = pathlib.Path(__file__).resolve().parents[2]
TABLE1 = REPO / "data" / "zhang2016_table1.json"


def cli():
    """The ridelab binary of this checkout (built by `cargo build --release`), else on PATH."""
    built = REPO / "target" / "release" / "ridelab"
    if built.exists():
        return str(built)
    found = shutil.which("ridelab")
    if found is None:
        pytest.skip("no ridelab binary: cargo build --release")
    return found


def test_model_names_and_designs():
    m = ridelab.Model.from_file(str(TABLE1))
    assert m.designs == ["coupled", "dual_damper", "ideal_decoupled"]
    assert ridelab.Model.from_json(TABLE1.read_text()).designs == m.designs
    assert ridelab.Model.builtin("zhang2016").designs == m.designs
    sys = m.state_space("coupled")
    n = sys.A.shape[0]
    assert sys.A.shape == (n, n) and sys.B.shape == (n, len(sys.inputs))
    assert sys.C.shape == (len(sys.outputs), n) and sys.D.shape == (len(sys.outputs), len(sys.inputs))
    assert sys.inputs == ["road_front", "road_rear"]
    assert len(sys.states) == n and sys.units["body_accel"] == "m/s^2"


def test_freqresp_equals_the_cli_json():
    f = np.array([0.0, 0.5, 1.3, 8.0, 20.0])
    sys = ridelab.Model.from_file(str(TABLE1)).state_space("dual_damper")
    H = ridelab.freqresp(sys, f)
    assert H.shape == (len(f), len(sys.outputs), len(sys.inputs)) and H.dtype == np.complex128
    out = subprocess.run(
        [cli(), "freqresp", "--model", str(TABLE1), "--design", "dual_damper",
         "--freq-hz", ",".join(str(x) for x in f), "--format", "json"],
        check=True, capture_output=True, text=True,
    ).stdout
    doc = json.loads(out)
    for r in doc["responses"]:
        i, j = sys.outputs.index(r["output"]), sys.inputs.index(r["input"])
        want = np.array(r["re"]) + 1j * np.array(r["im"])
        # the CLI streams through the fast path (modal/Hessenberg), freqresp solves one LU per
        # frequency: two routes, agreeing to 1e-10 of the channel's largest value
        scale = max(np.max(np.abs(want)), 1e-300)
        assert np.max(np.abs(H[:, i, j] - want)) <= 1e-10 * scale, r["output"]


def test_freqresp_equals_the_direct_second_order_solve():
    """A quarter car written out by hand: (−ω²M + jωC + K) q = (K_i + jωC_i) u, in numpy."""
    ms, mu, ks, cs, kt = 300.0, 40.0, 20000.0, 1500.0, 200000.0
    text = json.dumps({"name": "q", "quarter_car": {
        "sprung_mass_kg": ms, "unsprung_mass_kg": mu, "spring_stiffness_n_per_m": ks,
        "damping_n_s_per_m": cs, "tyre_stiffness_n_per_m": kt}})
    sys = ridelab.Model.from_json(text).state_space()
    f = np.linspace(0.1, 20.0, 60)
    H = ridelab.freqresp(sys, f)
    M = np.diag([ms, mu])
    C = np.array([[cs, -cs], [-cs, cs]])
    K = np.array([[ks, -ks], [-ks, ks + kt]])
    Ki = np.array([0.0, kt])
    body = sys.outputs.index("body_disp")
    for k, fk in enumerate(f):
        w = 2 * np.pi * fk
        q = np.linalg.solve(-w * w * M + 1j * w * C + K, Ki)
        # two LU solves of a 2x2 system: 1e-12 relative is 1000x their rounding
        assert abs(H[k, body, 0] - q[0]) <= 1e-12 * abs(q[0])


def test_any_system_and_its_modes():
    A = np.array([[0.0, 1.0], [-100.0, -2.0]])
    sys = ridelab.StateSpace(A, [[0.0], [1.0]], [[1, 0]], [[0.0]], inputs=["force"], outputs=["x"])
    assert sys.inputs == ["force"] and sys.outputs == ["x"] and sys.states == ["x0", "x1"]
    modes = ridelab.modes(sys)
    # one entry for the conjugate pair, as `ridelab modes` lists it
    assert len(modes) == 1
    top = modes[0]
    assert top["pole"].imag > 0
    assert abs(top["natural_freq_rad_s"] - 10.0) < 1e-12
    assert abs(top["damping_ratio"] - 0.1) < 1e-12
    assert top["kind"] == "oscillatory" and isinstance(top["pole"], complex)
    H = ridelab.freqresp(sys, [0.0])
    assert abs(H[0, 0, 0] - 0.01) < 1e-15
    # a list of ints, a strided view and a contiguous array give the same response
    f = np.linspace(0.0, 4.0, 9)
    np.testing.assert_array_equal(ridelab.freqresp(sys, [0, 1, 2, 3, 4]), ridelab.freqresp(sys, f[::2]))
    np.testing.assert_array_equal(ridelab.freqresp(sys, f)[::2], ridelab.freqresp(sys, f[::2]))


def test_bad_input_raises_ridelab_error_with_the_cli_message():
    with pytest.raises(ridelab.Error, match="B = 3x1"):
        ridelab.StateSpace(np.eye(2), np.zeros((3, 1)), np.zeros((1, 2)), np.zeros((1, 1)))
    with pytest.raises(ValueError, match="inputs = 1 names"):
        ridelab.StateSpace(-np.eye(1), [[1.0, 2.0]], [[1.0]], [[0.0, 0.0]], inputs=["road"])
    bad = json.loads(TABLE1.read_text())
    bad["half_car"]["body_mass_kg"] = -1.0
    with pytest.raises(ridelab.Error, match="half_car.body_mass_kg = -1: must be > 0"):
        ridelab.Model.from_json(json.dumps(bad))
    with pytest.raises(ridelab.Error, match="unknown design"):
        ridelab.Model.builtin("zhang2016").state_space("nope")
    with pytest.raises(ridelab.Error, match="speed_m_s"):
        ridelab.rms(ridelab.Model.builtin("zhang2016"), speed_m_s=-1.0)


def test_rms_equals_the_cli_json():
    m = ridelab.Model.from_file(str(TABLE1))
    got = ridelab.rms(m, design="coupled", road="C", speed_m_s=20.0)
    out = subprocess.run(
        [cli(), "rms", "--model", str(TABLE1), "--design", "coupled", "--road", "C",
         "--speed-m-s", "20", "--format", "json"],
        check=True, capture_output=True, text=True,
    ).stdout
    doc = json.loads(out)
    rows = doc["outputs"] if "outputs" in doc else doc["result"]["outputs"]
    assert {r["output"] for r in rows} == set(got)
    for r in rows:
        assert got[r["output"]] == r["rms"]


def test_to_control_agrees_with_python_control():
    control = pytest.importorskip("control")
    damped_tyre = json.dumps({"name": "q", "quarter_car": {
        "sprung_mass_kg": 300.0, "unsprung_mass_kg": 40.0, "spring_stiffness_n_per_m": 20000.0,
        "damping_n_s_per_m": 1500.0, "tyre_stiffness_n_per_m": 200000.0,
        "tyre_damping_n_s_per_m": 200.0}})
    with pytest.raises(ridelab.Error, match="E is not zero"):
        ridelab.Model.from_json(damped_tyre).state_space().to_control()
    sys = ridelab.Model.from_file(str(TABLE1)).state_space("coupled")
    c = sys.to_control()
    assert isinstance(c, control.StateSpace)
    np.testing.assert_array_equal(np.asarray(c.A), sys.A)
    f = np.array([0.3, 1.2, 9.0])
    H = ridelab.freqresp(sys, f)
    for k, fk in enumerate(f):
        want = np.asarray(c(2j * np.pi * fk)).reshape(len(sys.outputs), len(sys.inputs))
        # python-control solves its own (jωI − A) x = B: two LU routes, 1e-10 of the largest |H|
        assert np.max(np.abs(H[k] - want)) <= 1e-10 * np.max(np.abs(want))


def test_sweep_equals_the_cli_sweep():
    m = ridelab.Model.from_file(str(TABLE1))
    damping = np.linspace(800.0, 1600.0, 3)
    spring = [30000.0, 40000.0]
    got = ridelab.sweep(
        m,
        vary={"half_car.front.damping_n_s_per_m": damping, "half_car.front.spring_stiffness_n_per_m": spring},
        metrics=["peaks", "rms"],
    )
    out = pathlib.Path(subprocess.run(["mktemp", "-d"], capture_output=True, text=True).stdout.strip()) / "s.jsonl"
    subprocess.run(
        [cli(), "sweep", "--model", str(TABLE1), "--metrics", "peaks,rms",
         "--vary", "half_car.front.damping_n_s_per_m=800:1600:3",
         "--vary", "half_car.front.spring_stiffness_n_per_m=30000:40000:2", "--out", str(out)],
        check=True, capture_output=True,
    )
    rows = [json.loads(line) for line in out.read_text().splitlines()]
    assert len(rows) == 6 == len(got["half_car.front.damping_n_s_per_m"])
    numeric = [k for k in rows[0] if k != "design_index" and isinstance(rows[0][k], float)]
    assert "peak_pitch_accel_per_road_front" in numeric and "comfort_wk_rms_m_s2" in numeric
    for r in rows:
        k = r["design_index"]
        for name in numeric:
            # the same library, the same grid: the same numbers
            assert got[name][k] == r[name], (k, name)


def test_the_library_checks_what_the_cli_checks():
    m = ridelab.Model.builtin("zhang2016")
    with pytest.raises(ridelab.Error, match="0.5 <= v <= 150"):
        ridelab.rms(m, speed_m_s=1e-300)
    with pytest.raises(ridelab.Error, match="tolerance = 10"):
        ridelab.rms(m, tolerance=10.0)
    # lengths whose product passes 2^64 must not wrap into a small sweep
    big = np.linspace(800.0, 1600.0, 10_000)
    keys = ["half_car.front.damping_n_s_per_m", "half_car.rear.damping_n_s_per_m",
            "half_car.front.spring_stiffness_n_per_m", "half_car.rear.spring_stiffness_n_per_m",
            "half_car.body_mass_kg"]
    with pytest.raises(ridelab.Error, match="more than 10000000 designs"):
        ridelab.sweep(m, vary={k: big for k in keys})
    with pytest.raises(ridelab.Error, match="coupling"):
        ridelab.sweep(ridelab.Model.from_file(str(REPO / "data" / "full_car.json")),
                      vary={"full_car.body_mass_kg": [1000.0]}, metrics=["coupling"])


def test_a_sweep_whose_mode_count_changes_keeps_its_columns():
    # a front damper from soft to rigid: its wheel mode goes overdamped and splits into two
    got = ridelab.sweep(ridelab.Model.builtin("zhang2016"),
                        vary={"half_car.front.damping_n_s_per_m": [1000.0, 1e6]},
                        metrics=["modes"])
    lengths = {k: len(v) for k, v in got.items()}
    assert set(lengths.values()) == {2}, lengths
    kinds = [k for k in got if k.endswith("_kind")]
    filled = [sum(1 for k in kinds if got[k][d] != "") for d in range(2)]
    assert filled[1] > filled[0], filled
    freqs = [k for k in got if k.endswith("_freq_hz")]
    assert np.isnan(got[freqs[-1]][0]), "an empty slot is NaN, not a number"


def test_ctrl_c_interrupts_a_long_call_at_once():
    # a fresh interpreter, as a user's: SIGINT one second into a long sweep. Its handler is
    # set first: a child inherits an ignored SIGINT from a background job (`cmd &` in a
    # non-interactive shell), and Python then installs none, so nothing could interrupt it
    script = (
        "import signal; signal.signal(signal.SIGINT, signal.default_int_handler)\n"
        "import ridelab, numpy as np, time, sys\n"
        "m = ridelab.Model.builtin('zhang2016')\n"
        "t0 = time.time()\n"
        "try:\n"
        "    ridelab.sweep(m, vary={'half_car.front.damping_n_s_per_m': np.linspace(800, 2400, 200000)})\n"
        "    print('finished')\n"
        "except KeyboardInterrupt:\n"
        "    print('interrupted after %.1f s' % (time.time() - t0))\n"
    )
    import signal
    import sys
    import time
    p = subprocess.Popen([sys.executable, "-c", script], stdout=subprocess.PIPE,
                         stderr=subprocess.PIPE, text=True)
    time.sleep(3.0)
    p.send_signal(signal.SIGINT)
    out, err = p.communicate(timeout=60)
    assert out.startswith("interrupted after"), (out, err)
    assert "PanicException" not in err, err
    assert float(out.split()[2]) < 10.0, out


def test_optimize_finds_the_quarter_cars_closed_form_and_equals_the_cli():
    front = pathlib.Path(__file__).resolve().parents[2] / "data" / "zhang2016_front_quarter.json"
    m = ridelab.Model.from_file(str(front))
    got = ridelab.optimize(m, vary={"quarter_car.damping_n_s_per_m": (200.0, 5000.0)},
                           minimize="rms_body_accel")
    assert got["status"] == "confirmed"
    # the comfort optimum under white road velocity: c* = k_s sqrt((m_s + m_u) / k_t)
    c_star = 16812.0 * ((1.36 / 2.74 * 575.0 + 60.0) / 190000.0) ** 0.5
    assert abs(got["best"]["values"][0] / c_star - 1.0) < 1e-3
    out = subprocess.run(
        [cli(), "optimize", "--model", str(front), "--vary", "quarter_car.damping_n_s_per_m=200:5000",
         "--minimize", "rms_body_accel", "--format", "json"],
        check=True, capture_output=True, text=True,
    ).stdout
    cli_result = json.loads(out)
    # the same library, the same starts: the same design and numbers
    assert cli_result["best"]["values"] == got["best"]["values"]
    assert cli_result["best"]["objective"] == got["best"]["objective"]
    with pytest.raises(ridelab.Error, match="METRIC<=VALUE"):
        ridelab.optimize(m, vary={"quarter_car.damping_n_s_per_m": (200.0, 5000.0)},
                         minimize="rms_body_accel", subject_to=["rms_travel<0.01"])


def test_pareto_equals_the_cli_front():
    front_model = pathlib.Path(__file__).resolve().parents[2] / "data" / "zhang2016_front_quarter.json"
    m = ridelab.Model.from_file(str(front_model))
    got = ridelab.pareto(m, vary={"quarter_car.damping_n_s_per_m": (200.0, 5000.0)},
                         metrics=("rms_body_accel", "rms_travel"), points=4)
    out = subprocess.run(
        [cli(), "optimize", "--model", str(front_model), "--vary", "quarter_car.damping_n_s_per_m=200:5000",
         "--pareto", "rms_body_accel,rms_travel", "--points", "4", "--format", "json"],
        check=True, capture_output=True, text=True,
    ).stdout
    want = json.loads(out)
    assert got["units"] == ["m/s^2", "m"]
    assert [p["objectives"] for p in got["points"]] == [p["objectives"] for p in want["points"]]
    # comfort rises as travel falls along the front
    a = [p["objectives"][0] for p in got["points"]]
    t = [p["objectives"][1] for p in got["points"]]
    assert a == sorted(a) and t == sorted(t, reverse=True)
