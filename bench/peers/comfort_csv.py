#!/usr/bin/env python3
"""`jounce comfort` of a 3-axis CSV recording against pandas.read_csv + scipy.signal.sosfilt.

Generates (once, not timed) a CSV of `--rows` rows (default 2.5 M, about 100 MB): header `x,y,z`,
1 kHz, two sines plus uniform noise per axis, nine decimals. Then, in one run, times
`jounce comfort FILE --fs 1000 --axes x,y,z --format json` (whole process: reading, Wd on x and y,
Wk on z and Wf on z, a_w, VDV, MTVV, the one-third-octave spectra), the same with `--no-spectra`
(the peer's work and the other metrics, without the spectra) and, in this process,
`pandas.read_csv` followed by `scipy.signal.sosfilt` per axis with jounce's own sections
(`jounce weighting … --fs 1000 --format json`) and a_w. Prints the times, the ratio, both
processes' peak memory and the a_w of both sides (same file, so they must agree to 0.1 %).
With pyarrow installed, also writes the file as Parquet and times `jounce comfort FILE.parquet`
if the binary was built with `--features parquet`.

Usage: python3 bench/peers/comfort_csv.py [--rows N] [--repeat R]
"""
import json
import os
import resource
import subprocess
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent.parent
VENV = HERE / ".venv"
PACKAGES = ["numpy", "scipy", "pandas"]


def ensure_environment():
    """Re-run inside bench/peers/.venv with numpy, scipy and pandas (installed if missing)."""
    py = VENV / "bin" / "python"
    if Path(sys.prefix).resolve() != VENV.resolve():
        if not py.exists():
            print("creating", VENV, file=sys.stderr)
            subprocess.check_call([sys.executable, "-m", "venv", str(VENV)])
        os.execv(str(py), [str(py), str(Path(sys.argv[0]).resolve()), *sys.argv[1:]])
    try:
        import numpy, scipy, pandas  # noqa: F401,E401
    except ImportError:
        print("installing", " ".join(PACKAGES), file=sys.stderr)
        subprocess.check_call([str(py), "-m", "pip", "install", "-q", *PACKAGES])


def main():
    ensure_environment()
    import numpy as np
    import pandas as pd
    import scipy.signal

    args = sys.argv[1:]
    rows = int(args[args.index("--rows") + 1]) if "--rows" in args else 2_500_000
    repeat = int(args[args.index("--repeat") + 1]) if "--repeat" in args else 3
    fs = 1000.0
    exe = os.environ.get("JOUNCE", str(ROOT / "target" / "release" / "jounce"))
    if "JOUNCE" not in os.environ:
        subprocess.check_call(["cargo", "build", "--release", "-q", "-p", "jounce-cli"], cwd=ROOT)
    data = ROOT / "target" / "comfort_csv"  # generated files, kept between runs (not in git)
    data.mkdir(parents=True, exist_ok=True)
    path = data / f"comfort_{rows}.csv"
    if not path.exists():
        rng = np.random.default_rng(3)
        params = [(0.3, 1.1, 0.2, 6.3), (0.25, 0.8, 0.15, 5.0), (0.8, 4.0, 0.4, 12.5)]
        with open(path, "w") as f:
            f.write("x,y,z\n")
            for s in range(0, rows, 500_000):
                t = np.arange(s, min(rows, s + 500_000)) / fs
                cols = [a1 * np.sin(2 * np.pi * f1 * t) + a2 * np.sin(2 * np.pi * f2 * t)
                        + 0.2 * (rng.random(t.size) - 0.5) for a1, f1, a2, f2 in params]
                np.savetxt(f, np.column_stack(cols), fmt="%.9f", delimiter=",")
    size = path.stat().st_size
    sos = {w: np.array(json.loads(subprocess.check_output(
        [exe, "weighting", w, "--frequencies", "1", "--fs", "1000", "--format", "json"]))["digital"]["sos"])
        for w in ("wd", "wk", "wf")}

    def jounce(*extra):
        t = time.perf_counter()
        out = subprocess.check_output([exe, "comfort", str(path), "--fs", "1000", "--axes", "x,y,z",
                                       "--format", "json", *extra])
        return time.perf_counter() - t, json.loads(out)

    def peer():
        t = time.perf_counter()
        df = pd.read_csv(path)
        a_w = []
        for ax, w in (("x", "wd"), ("y", "wd"), ("z", "wk")):
            y = scipy.signal.sosfilt(sos[w], df[ax].to_numpy())
            a_w.append(float(np.sqrt(np.mean(y * y))))
        return time.perf_counter() - t, a_w

    def peer_same_metrics():
        # What `jounce comfort` computes, the numpy way: per axis a_w, VDV, MTVV (1 s linear
        # running RMS by a cumulative sum), the exponential running RMS (first-order lfilter),
        # crest factor, the 16 s Welch spectrum of the unweighted signal; Wf on z for the
        # motion-sickness dose.
        t = time.perf_counter()
        df = pd.read_csv(path)
        out = {}
        n1 = int(fs)
        alpha = 1.0 / fs
        for ax, w in (("x", "wd"), ("y", "wd"), ("z", "wk")):
            a = df[ax].to_numpy()
            y = scipy.signal.sosfilt(sos[w], a)
            y2 = y * y
            c = np.concatenate(([0.0], np.cumsum(y2)))
            mtvv = float(np.sqrt(np.max(c[n1:] - c[:-n1]) / n1))
            ex = scipy.signal.lfilter([alpha], [1.0, alpha - 1.0], y2)
            a_w = float(np.sqrt(np.mean(y2)))
            out[ax] = dict(a_w=a_w, vdv=float(np.sum(y2 * y2) / fs) ** 0.25, mtvv=mtvv,
                           mtvv_exp=float(np.sqrt(ex.max())), crest=float(np.abs(y).max() / a_w))
            scipy.signal.welch(a, fs=fs, nperseg=16384)
        yf = scipy.signal.sosfilt(sos["wf"], df["z"].to_numpy())
        out["msdv"] = float(np.sqrt(np.sum(yf * yf) / fs))
        return time.perf_counter() - t, out

    jt, pt, st, nt = [], [], [], []
    for _ in range(repeat):  # interleaved, so both see the same load
        s, j = jounce()
        jt.append(s)
        s, jn = jounce("--no-spectra")
        nt.append(s)
        s, p = peer()
        pt.append(s)
        s, same = peer_same_metrics()
        st.append(s)
    peer_rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    jmin, pmin = min(jt), min(pt)
    print(f"comfort of a CSV: {rows:,} rows x 3 axes, {size / 1e6:.1f} MB, min of {repeat} interleaved runs")
    print(f"{'':34}{'time s':>9}{'peak RSS MiB':>14}")
    print(f"{'jounce comfort (whole process)':<34}{jmin:>9.3f}{j['peak_rss_kib'] / 1024:>14.1f}")
    print(f"{'pandas.read_csv + sosfilt':<34}{pmin:>9.3f}{peer_rss / 1024:>14.1f}")
    print(f"ratio peer/jounce: {pmin / jmin:.2f}x   (all runs: jounce {', '.join(f'{x:.3f}' for x in jt)};"
          f" peer {', '.join(f'{x:.3f}' for x in pt)})")
    worst = 0.0
    for k, ax in enumerate("xyz"):
        ja = j["axes"][ax]["a_w"]
        rel = abs(ja - p[k]) / p[k]
        worst = max(worst, rel)
        print(f"  {ax}: a_w jounce {ja:.6f}  peer {p[k]:.6f}  differ {rel * 100:.4f} %")
    print(f"a_w agree within 0.1 %: {'yes' if worst < 1e-3 else 'NO'}")
    nmin = min(nt)
    identical = all(jn["axes"][ax][k] == j["axes"][ax][k] for ax in "xyz" for k in ("a_w", "vdv", "mtvv"))
    print(f"jounce comfort --no-spectra (the peer's work: read, filter, a_w; also VDV, MTVV, guidance):"
          f" {nmin:.3f} s, ratio peer/jounce {pmin / nmin:.2f}x  (runs: {', '.join(f'{x:.3f}' for x in nt)});"
          f" metrics identical to the full run: {'yes' if identical else 'NO'}")
    smin = min(st)
    print(f"same metrics as jounce (pandas + sosfilt + VDV, MTVV, exponential RMS, crest, Welch, Wf):"
          f" {smin:.3f} s, ratio {smin / jmin:.2f}x  (runs: {', '.join(f'{x:.3f}' for x in st)})")
    for ax in "xyz":
        m, q = j["axes"][ax], same[ax]
        for key, mine in (("vdv", "vdv"), ("mtvv", "mtvv"), ("mtvv_exponential", "mtvv_exp"),
                          ("crest_factor", "crest")):
            rel = abs(m[key] - q[mine]) / q[mine]
            if rel > 1e-3:
                print(f"  {ax}.{key}: jounce {m[key]:.6f} peer {q[mine]:.6f} differ {rel * 100:.3f} %")
    try:
        import pyarrow as pa
        import pyarrow.parquet as pq
    except ImportError:
        print("(pyarrow not installed: no Parquet run)")
        return
    pqpath = path.with_suffix(".parquet")
    if not pqpath.exists():
        pq.write_table(pa.Table.from_pandas(pd.read_csv(path)), pqpath, row_group_size=262_144)
    r = subprocess.run([exe, "comfort", str(pqpath), "--fs", "1000", "--axes", "x,y,z", "--format", "json"],
                       capture_output=True)
    if r.returncode != 0:
        print("parquet:", r.stderr.decode().strip().splitlines()[-1])
        return
    t = time.perf_counter()
    jp = json.loads(subprocess.check_output([exe, "comfort", str(pqpath), "--fs", "1000", "--axes", "x,y,z",
                                             "--format", "json"]))
    print(f"jounce comfort of the Parquet file: {time.perf_counter() - t:.3f} s,"
          f" peak RSS {jp['peak_rss_kib'] / 1024:.1f} MiB")


if __name__ == "__main__":
    main()
