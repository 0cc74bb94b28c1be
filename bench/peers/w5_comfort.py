#!/usr/bin/env python3
"""Workload W5: comfort metrics on a long recording, jounce and scipy/numpy in one run.

3 axes at 1 kHz (x, y weighted Wd, z weighted Wk), signal = two sines + uniform noise per axis,
a_w, VDV, MTVV (1 s linear running RMS) and crest factor. jounce (`jounce-bench w5`) generates
the samples on the fly and streams them through its filters; the peer builds the arrays with
numpy and filters them with scipy.signal.sosfilt using jounce's own second-order sections
(`jounce weighting … --fs 1000 --format json`), so both run the same filter. Times include
generating the signal on both sides; peak memory is each process's maximum resident set.

Usage: python3 bench/peers/w5_comfort.py [--hours H]   (default 8 h = 28.8 M samples per axis)
"""
import json
import resource
import subprocess
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from w1_frf import ensure_environment, bench_binary, jounce_binary  # noqa: E402


def main():
    ensure_environment()
    import numpy as np
    import scipy.signal

    args = sys.argv[1:]
    hours = float(args[args.index("--hours") + 1]) if "--hours" in args else 8.0
    fs = 1000.0
    n = int(hours * 3600 * fs)
    exe = jounce_binary()
    j = json.loads(subprocess.check_output([bench_binary(), "w5", "--points", str(n)]))

    sos = {w: np.array(json.loads(subprocess.check_output(
        [exe, "weighting", w, "--frequencies", "1", "--fs", "1000", "--format", "json"]))["digital"]["sos"])
        for w in ("wd", "wk")}
    params = [(0.3, 1.1, 0.2, 6.3), (0.25, 0.8, 0.15, 5.0), (0.8, 4.0, 0.4, 12.5)]
    rng = np.random.default_rng(1)
    t0 = time.perf_counter()
    out = []
    chunk = 10_000_000
    for axis, (a1, f1, a2, f2) in enumerate(params):
        w = "wk" if axis == 2 else "wd"
        t = np.arange(n) / fs
        x = a1 * np.sin(2 * np.pi * f1 * t) + a2 * np.sin(2 * np.pi * f2 * t) + 0.2 * (rng.random(n) - 0.5)
        del t
        y = scipy.signal.sosfilt(sos[w], x)
        del x
        y2 = y * y
        a_w = float(np.sqrt(y2.mean()))
        vdv = float((np.sum(y2 * y2) / fs) ** 0.25)
        c = np.concatenate(([0.0], np.cumsum(y2)))
        win = int(fs)
        mtvv = float(np.sqrt(((c[win:] - c[:-win]) / win).max()))
        crest = float(np.abs(y).max() / a_w)
        out.append((a_w, vdv, mtvv, crest))
        del y, y2, c
    peer_s = time.perf_counter() - t0
    peer_rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss  # KiB on Linux

    print(f"W5: 3 axes x {n:,} samples ({hours:g} h at 1 kHz)")
    print(f"{'':24}{'time s':>10}{'peak RSS MiB':>15}")
    print(f"{'jounce (streaming)':<24}{j['seconds']:>10.2f}{j['peak_rss_kib'] / 1024:>15.1f}")
    print(f"{'scipy sosfilt + numpy':<24}{peer_s:>10.2f}{peer_rss / 1024:>15.1f}")
    print(f"ratio (time) peer/jounce: {peer_s / j['seconds']:.1f}x")
    for k, name in enumerate(["x", "y", "z"]):
        jj = (j["a_w"][k], j["vdv"][k], j["mtvv"][k], j["crest_factor"][k])
        rel = [abs(a - b) / b for a, b in zip(out[k], jj)]
        print(f"  {name}: jounce a_w {jj[0]:.4f} VDV {jj[1]:.3f} MTVV {jj[2]:.4f} crest {jj[3]:.3f};"
              f" peer differs by at most {max(rel) * 100:.2f} % (different noise stream)")


if __name__ == "__main__":
    main()
