#!/usr/bin/env python3
"""Times ridelab's standard workloads with python-control on this machine, next to
`ridelab bench --format json` run first in the same session (while Python is idle), and prints
the ratios.

Optional, never run by the tests. Needs: pip install control slycot scipy numpy
Usage (from the repo root, after `cargo build --release`):
    python3 benches/python_control.py [--ridelab target/release/ridelab] [--repeats 5]

The matrices come from `ridelab bench --export DIR`, so both tools time the same systems:
  halfcar_freqresp_20000   Zhang Table 1 coupled, 2 inputs x 10 outputs, 20 000 points
  random800_freqresp_1000  seeded random stable system, 800 states, 2 x 10, 1 000 points
  halfcar_sweep_1000       1 000 Table 1 variants: eigenvalues + 400-point response + Lyapunov
python-control's frequency_response uses slycot's tb05ad (Hessenberg, Laub 1981) when slycot is
installed; the sweep's Lyapunov is control.lyap (slycot sb03md).
"""
import argparse
import os
import json
import platform
import statistics
import subprocess
import tempfile
import time
from pathlib import Path

import numpy as np
import control


def median_time(f, repeats):
    f()  # warm-up
    samples = []
    for _ in range(repeats):
        t = time.perf_counter()
        f()
        samples.append(time.perf_counter() - t)
    return statistics.median(samples)


def ss(doc):
    return control.ss(np.array(doc["a"]), np.array(doc["b"]), np.array(doc["c"]), np.array(doc["d"]))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--ridelab", default="target/release/ridelab")
    ap.add_argument("--repeats", type=int, default=5)
    args = ap.parse_args()

    with tempfile.TemporaryDirectory() as tmp:
        subprocess.run([args.ridelab, "bench", "--export", tmp], check=True, capture_output=True)
        work = {p.stem: json.loads(p.read_text()) for p in Path(tmp).glob("*.json")}

    # ridelab first, while this process is idle: numpy's BLAS threads keep spinning for a while
    # after python-control's calls and would take the cores ridelab's benchmark needs.
    ours = {}
    for name in ["halfcar_freqresp_20000", "random800_freqresp_1000", "halfcar_sweep_1000"]:
        out = subprocess.run([args.ridelab, "bench", "--format", "json", "--repeats", str(args.repeats),
                              "--only", name], check=True, capture_output=True, text=True).stdout
        ours.update({w["name"]: w for w in json.loads(out)["workloads"]})

    py = {}
    for name in ["halfcar_freqresp_20000", "random800_freqresp_1000"]:
        sys_ = ss(work[name]["system"])
        omega = 2 * np.pi * np.array(work[name]["freq_hz"])
        t = median_time(lambda: sys_.frequency_response(omega), args.repeats)
        py[name] = (t, len(omega) / t)

    sweep = work["halfcar_sweep_1000"]
    omega = 2 * np.pi * np.array(sweep["freq_hz"])
    systems = [ss(s) for s in sweep["systems"]]

    def run_sweep():
        for s in systems:
            np.linalg.eigvals(s.A)
            s.frequency_response(omega)
            control.lyap(s.A, s.B @ s.B.T)

    t = median_time(run_sweep, max(1, args.repeats // 2))
    py["halfcar_sweep_1000"] = (t, len(systems) / t)

    try:
        import slycot
        sly = f"slycot {slycot.__version__}"
    except ImportError:
        sly = "without slycot (frequency_response then takes python-control's own route)"
    print(f"machine: {platform.processor() or platform.machine()}, {os.cpu_count()} cores, "
          f"python-control {control.__version__}, {sly}, numpy {np.__version__}, "
          f"date {time.strftime('%Y-%m-%d')}")
    print(f"{'workload':<26} {'python-control':>16} {'ridelab':>12} {'ratio':>8}")
    for name, (t, _) in py.items():
        r = ours[name]["median_s"]
        print(f"{name:<26} {t * 1e3:>13.1f} ms {r * 1e3:>9.2f} ms {t / r:>7.0f}x")


if __name__ == "__main__":
    main()
