#!/usr/bin/env python3
"""Road workloads of BENCHMARKS.md, jounce and peers in one run on the same machine.

R1 Welch PSD: a class-C profile synthesized by `jounce road synth` (10 km at 0.01 m, 1,000,001
   samples), Hann segments of 4096 samples, 50 % overlap, linear detrend.
   jounce: `jounce-bench welch`; peer: scipy.signal.welch on the same samples.
R2 random response: full-car-10dof on ISO 8608 class C at 80 km/h, independent tracks, RMS of
   the 10 DOF accelerations on 10,000 log-spaced frequencies 0.05-100 Hz.
   jounce: `jounce-bench random`; peer: numpy modal FRF per track + PSD + trapezoid, built from
   `jounce matrices full-car-10dof --format json`.
Both peers' results are compared with jounce's (`jounce road psd`, `jounce random`).

Usage: python3 bench/peers/roads.py [--repeat N]   (creates bench/peers/.venv on first use)
"""
import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from w1_frf import ensure_environment, bench_binary, jounce_binary, best_of  # noqa: E402


def main():
    ensure_environment()
    import numpy as np
    import scipy
    import scipy.signal

    args = sys.argv[1:]
    repeat = int(args[args.index("--repeat") + 1]) if "--repeat" in args else 5
    exe = jounce_binary()

    # ---- R1: Welch ---------------------------------------------------------------------------
    with tempfile.TemporaryDirectory() as d:
        csv = Path(d) / "road.csv"
        subprocess.check_call([exe, "road", "synth", "--psd", "iso8608:C", "--length", "10000m", "--dx",
                               "0.01m", "--seed", "1", "--tracks", "identical", "--out", str(csv)])
        z = np.loadtxt(csv, delimiter=",", skiprows=1, usecols=1)
        jpsd = json.loads(subprocess.check_output([exe, "road", "psd", str(csv), "--format", "json"]))
    first = next(iter(jpsd.values()))
    nper = 2 * (len(first["frequency"]) - 1)
    _, p_sc = scipy.signal.welch(z, fs=100.0, window="hann", nperseg=nper, noverlap=nper // 2, detrend="linear")
    pj = np.array(first["psd"])
    welch_err = float(np.max(np.abs(p_sc[1:] - pj[1:]) / p_sc[1:].max()))
    res = json.loads(subprocess.check_output([bench_binary(), "welch", "--points", str(len(z)), "--repeat", "10"]))
    sc_min, sc_med = best_of(lambda: scipy.signal.welch(z, fs=100.0, window="hann", nperseg=4096,
                                                        noverlap=2048, detrend="linear"), repeat)

    # ---- R2: random response -------------------------------------------------------------------
    mats = json.loads(subprocess.check_output([exe, "matrices", "full-car-10dof", "--format", "json"]))
    M, C, K = (np.array(mats[k]) for k in ("mass", "damping", "stiffness"))
    Ku = np.array(mats["road_stiffness"])
    assert not np.array(mats["road_damping"]).any()
    n = M.shape[0]
    contacts = mats["contacts"]
    xs = np.array([c["x"] for c in contacts])
    left = np.array([c["track"] == "left" for c in contacts])
    v = 80 / 3.6
    tau = (xs.max() - xs) / v
    Minv = np.linalg.inv(M)
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-Minv @ K, -Minv @ C]])
    f = np.logspace(np.log10(0.05), np.log10(100.0), 10_000)

    def numpy_random():
        w = 2 * np.pi * f
        lam, V = np.linalg.eig(A)
        G = np.linalg.inv(V)[:, n:] @ Minv
        GK = G @ Ku  # (2n, contacts)
        phase = np.exp(-1j * w[:, None] * tau[None, :])  # (N, contacts)
        road = 256e-6 * (f / v / 0.1) ** -2 / v  # ISO 8608 C, m^2/Hz
        psd = np.zeros((len(f), n))
        for side in (left, ~left):
            u = phase[:, side] @ GK[:, side].T  # (N, 2n)
            eta = u / (1j * w[:, None] - lam[None, :])
            acc = -(w**2)[:, None] * (eta @ V[:n, :].T)
            psd += np.abs(acc) ** 2 * road[:, None]
        return np.sqrt(np.trapezoid(psd, f, axis=0))

    rms_np = numpy_random()
    jr = json.loads(subprocess.check_output(
        [exe, "random", "full-car-10dof", "--road", "iso8608:C", "--speed", "80km/h", "--tracks", "independent",
         "--from", "0.05", "--to", "100", "--points", "10000", "--format", "json"]))
    rms_j = np.array([jr["outputs"][f"{d}.acc"]["rms"] for d in mats["dofs"]])
    finite = rms_j > 1e-9 * rms_j.max()
    random_err = float(np.max(np.abs(rms_np[finite] - rms_j[finite]) / rms_j[finite]))
    rj = json.loads(subprocess.check_output([bench_binary(), "random", "--points", "10000", "--repeat", "10"]))
    np_min, np_med = best_of(numpy_random, repeat)

    print(f"numpy {np.__version__}, scipy {scipy.__version__}")
    print(f"{'workload':<46}{'min s':>10}{'median s':>11}{'peer/jounce':>13}")
    print(f"{'R1 jounce welch (1,000,001 samples)':<46}{res['min_s']:>10.4f}{res['median_s']:>11.4f}")
    print(f"{'R1 scipy.signal.welch':<46}{sc_min:>10.4f}{sc_med:>11.4f}{sc_min / res['min_s']:>12.1f}x")
    print(f"{'R2 jounce random RMS (10-DOF, 10k freqs)':<46}{rj['min_s']:>10.4f}{rj['median_s']:>11.4f}")
    print(f"{'R2 numpy modal random RMS':<46}{np_min:>10.4f}{np_med:>11.4f}{np_min / rj['min_s']:>12.1f}x")
    print(f"agreement: Welch max |scipy - jounce| / max PSD {welch_err:.1e} (nperseg {nper}); "
          f"random RMS max relative difference {random_err:.1e}")


if __name__ == "__main__":
    main()
