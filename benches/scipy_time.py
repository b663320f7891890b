#!/usr/bin/env python3
"""Times ridelab's 60 s road simulations against a numpy/scipy user doing the same work on this
machine, in the same session, and prints the ratios.

Optional, never run by the tests. Needs: pip install numpy scipy
Usage (from the repo root, after `cargo build --release`):
    python3 benches/scipy_time.py [--ridelab target/release/ridelab] [--repeats 5]

The systems and the road's spectrum come from `ridelab bench --export DIR`, so both sides time
the same car and the same road statistics (class C, 20 m/s, 60 s, 1 ms, rear wheel on the front
wheel's track):
  halfcar_simulate_iso60_linear   FFT road (numpy irfft), np.interp for front and delayed rear,
                                  scipy.signal.lsim (first-order hold), np.savetxt of 8 outputs
  halfcar_simulate_iso60_skyhook  the same road; on-off skyhook sampled at 1 kHz, stepped exactly
                                  with one precomputed discretisation per damping state (4),
                                  np.savetxt of 8 outputs
ridelab is timed as a whole process (`ridelab simulate ... --out f.csv`: start-up, road, run,
CSV); the peer inside Python, after its imports (which favours the peer). Medians of --repeats.
"""
import argparse
import json
import platform
import statistics
import subprocess
import tempfile
import time
from pathlib import Path

import numpy as np
import scipy
import scipy.linalg
import scipy.signal


def median_time(f, repeats):
    f()  # warm-up
    samples = []
    for _ in range(repeats):
        t = time.perf_counter()
        f()
        samples.append(time.perf_counter() - t)
    return statistics.median(samples)


def fft_road(road, seed=1):
    """An ISO 8608 profile on a periodic grid: a line at every k/L in the band, amplitude
    sqrt(2 G_d(n) / L), uniform random phases."""
    dx = road["node_spacing_m"]
    nodes = int(round(road["period_m"] / dx))
    length = nodes * dx
    n = np.arange(nodes // 2 + 1) / length
    lo, hi = road["band_cycles_per_m"]
    band = (n >= lo) & (n <= hi)
    amp = np.zeros_like(n)
    amp[band] = np.sqrt(2 * road["gd_n0_m3"] * (n[band] / road["n0_cycles_per_m"]) ** -road["waviness"] / length)
    phase = np.random.default_rng(seed).uniform(0, 2 * np.pi, n.size)
    z = np.fft.irfft(0.5 * amp * np.exp(1j * phase) * nodes, nodes)
    return np.arange(nodes) * dx, z, length


def road_inputs(w, t):
    s_grid, z, length = fft_road(w["road"])
    s = w["speed_m_s"] * t
    front = np.interp(s, s_grid, z, period=length)
    rear = np.interp(s - w["wheelbase_m"], s_grid, z, period=length)
    return np.column_stack([front, rear])


def linear_peer(w, out_path):
    t = np.arange(int(round(w["duration_s"] / w["dt_s"])) + 1) * w["dt_s"]
    u = road_inputs(w, t)
    s = w["system"]
    sys_ = (np.array(s["a"]), np.array(s["b"]), np.array(s["c"]), np.array(s["d"]))
    _, y, _ = scipy.signal.lsim(sys_, u, t)
    np.savetxt(out_path, np.column_stack([t, y]), delimiter=",", header="time_s," + ",".join(s["outputs"]), comments="")


def foh(a, b, h):
    """Phi, Gamma0, Gamma1 of x' = A x + B u for u linear over the step (one expm)."""
    n, m = b.shape
    big = np.zeros((n + 2 * m, n + 2 * m))
    big[:n, :n] = a * h
    big[:n, n:n + m] = b * h
    big[n:n + m, n + m:] = np.eye(m)
    e = scipy.linalg.expm(big)
    phi, g0, g1 = e[:n, :n], e[:n, n:n + m], e[:n, n + m:]
    return phi, g0 - g1, g1  # x+ = Phi x + (G0 - G1) u_k + G1 u_{k+1}


def skyhook_peer(w, out_path):
    dt = w["dt_s"]
    t = np.arange(int(round(w["duration_s"] / dt)) + 1) * dt
    u = road_inputs(w, t)
    sk = w["skyhook"]
    p = sk["plant"]
    a, b, c, d = (np.array(p[k]) for k in "abcd")
    outs = p["outputs"]
    ny = len(outs) - 4
    sens = c[ny:]  # front body, front wheel, rear body, rear wheel velocity (no road feedthrough)
    rel = np.array([sens[0] - sens[1], sens[2] - sens[3]])  # v_body - v_wheel per corner
    b_road, b_act = b[:, :2], b[:, 2:]
    steps = {}
    for on_f in (0, 1):
        for on_r in (0, 1):
            cs = np.array([sk["c_max_n_s_per_m"] if on else sk["c_min_n_s_per_m"] for on in (on_f, on_r)])
            k = -cs[:, None] * rel  # f = K x
            steps[(on_f, on_r)] = (foh(a + b_act @ k, b_road, dt), k)
    x = np.zeros(a.shape[0])
    y = np.empty((t.size, ny))
    held = (0, 0)
    every = int(round(1.0 / (sk["sample_hz"] * dt)))
    cy, dy_road, dy_act = c[:ny], d[:ny, :2], d[:ny, 2:]
    for i in range(t.size):
        if i > 0 and i % every == 0:
            v = sens @ x
            held = (int(v[0] * (v[0] - v[1]) > 0), int(v[2] * (v[2] - v[3]) > 0))
        (phi, g0, g1), k = steps[held]
        y[i] = cy @ x + dy_road @ u[i] + dy_act @ (k @ x)
        if i + 1 < t.size:
            x = phi @ x + g0 @ u[i] + g1 @ u[i + 1]
    np.savetxt(out_path, np.column_stack([t, y]), delimiter=",", header="time_s," + ",".join(outs[:ny]), comments="")


def ridelab_run(args, extra, out_path):
    cmd = [args.ridelab, "simulate", "--road", "iso8608:class=C,speed_m_s=20,seed=1", "--rear-road", "delayed",
           "--duration-s", "60", "--outputs", ",".join(OUTPUTS), "--out", str(out_path)] + extra
    subprocess.run(cmd, check=True, capture_output=True)


OUTPUTS = ["body_accel", "pitch_accel", "front_travel", "rear_travel", "front_tyre_load", "rear_tyre_load",
           "front_wheel_accel", "rear_wheel_accel"]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--ridelab", default="target/release/ridelab")
    ap.add_argument("--repeats", type=int, default=5)
    args = ap.parse_args()

    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        subprocess.run([args.ridelab, "bench", "--export", str(tmp)], check=True, capture_output=True)
        w = json.loads((tmp / "halfcar_simulate_iso60.json").read_text())
        assert w["system"]["outputs"] == OUTPUTS
        rows = []
        for name, peer, extra in [
            ("halfcar_simulate_iso60_linear", linear_peer, []),
            ("halfcar_simulate_iso60_skyhook", skyhook_peer, ["--controller", "skyhook"]),
        ]:
            t_peer = median_time(lambda: peer(w, tmp / "peer.csv"), args.repeats)
            t_ours = median_time(lambda: ridelab_run(args, extra, tmp / "ours.csv"), args.repeats)
            a = np.loadtxt(tmp / "peer.csv", delimiter=",", skiprows=1)
            b = np.loadtxt(tmp / "ours.csv", delimiter=",", skiprows=1)
            assert a.shape == b.shape, (a.shape, b.shape)
            # different phase draws (numpy's generator, not SplitMix64): compare statistics
            ratio_rms = np.sqrt((b[:, 1:] ** 2).mean(0)) / np.sqrt((a[:, 1:] ** 2).mean(0))
            rows.append((name, t_peer, t_ours, ratio_rms))

    print(f"machine: {platform.processor() or platform.machine()}, numpy {np.__version__}, "
          f"scipy {scipy.__version__}, date {time.strftime('%Y-%m-%d')}")
    print(f"{'workload':<32} {'numpy/scipy':>12} {'ridelab':>12} {'ratio':>8}  rms(ridelab)/rms(peer) per output")
    for name, tp, to, rr in rows:
        print(f"{name:<32} {tp * 1e3:>9.1f} ms {to * 1e3:>9.1f} ms {tp / to:>7.1f}x  "
              + " ".join(f"{r:.2f}" for r in rr))


if __name__ == "__main__":
    main()
