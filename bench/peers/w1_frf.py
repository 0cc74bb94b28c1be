#!/usr/bin/env python3
"""Workload W1 (../../../shared/reference/benchmarks.md, copied in BENCHMARKS.md): frequency
response of all 10 DOFs of the `full-car-10dof` preset to a 4.5 m sinusoidal road swept through
speed (all four wheels, left = right, rear delayed by the wheelbase, i.e. the fixed phase
2*pi*2.6/4.5), on 10,000 and 100,000 log-spaced frequencies from 0.1 to 30 Hz.

jounce and its peers do the same work in one run on the same machine:
  - jounce:              `jounce-bench w1` (modal superposition; eigen-decomposition included)
  - numpy batched solve: np.linalg.solve on (N, 10, 10) dynamic-stiffness matrices
  - numpy modal:         one np.linalg.eig of the state matrix, vectorised pole-residue sum
  - python-control:      control.frequency_response of the state-space model

The peers build their model from `jounce matrices full-car-10dof --format json`, so both sides use
the same M, C, K and input matrices. Every peer's result is compared with jounce's (`jounce frf`)
on the 10,000-point grid.

Usage: python3 bench/peers/w1_frf.py [--repeat N] [--json OUT]
The script creates bench/peers/.venv and installs numpy, scipy and control into it on first use.
"""
import json
import os
import subprocess
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent.parent
VENV = HERE / ".venv"
PACKAGES = ["numpy", "scipy", "control", "threadpoolctl"]
# Import names of the packages whose import name differs from the PyPI name.
MODULES = {}


def ensure_environment():
    """Re-run inside a private venv with the peer packages, with OpenBLAS core overrides unset."""
    in_venv = Path(sys.prefix).resolve() == VENV.resolve()
    clean = "OPENBLAS_CORETYPE" not in os.environ and "OPENBLAS_L2_SIZE" not in os.environ
    if in_venv and clean:
        return
    py = VENV / "bin" / "python"
    if not py.exists():
        print("creating", VENV, file=sys.stderr)
        subprocess.check_call([sys.executable, "-m", "venv", str(VENV)])
        subprocess.check_call([str(py), "-m", "pip", "install", "-q", "--upgrade", "pip"])
    # The venv is shared by the peer scripts, which need different packages: install what is
    # missing (a venv made by another script lacks python-control, say).
    probe = "import importlib.util, sys; sys.exit(any(importlib.util.find_spec(m) is None for m in sys.argv[1:]))"
    modules = [MODULES.get(p, p) for p in PACKAGES]
    if subprocess.call([str(py), "-c", probe, *modules]) != 0:
        print("installing", " ".join(PACKAGES), "in", VENV, file=sys.stderr)
        subprocess.check_call([str(py), "-m", "pip", "install", "-q", *PACKAGES])
    env = dict(os.environ)
    # Older OpenBLAS builds need these on some CPUs; they slow a current numpy, so the benchmark
    # (only) runs without them. See the env notes in BENCHMARKS.md.
    env.pop("OPENBLAS_CORETYPE", None)
    env.pop("OPENBLAS_L2_SIZE", None)
    # Re-run the script that was started (this function is shared by the other peer scripts).
    script = str(Path(sys.argv[0]).resolve())
    os.execve(str(py), [str(py), script, *sys.argv[1:]], env)


# glibc malloc settings equal to the `mallopt` calls of `jounce` and `jounce-bench` (their main.rs).
TUNED_MALLOC = {"MALLOC_MMAP_THRESHOLD_": str(32 << 20), "MALLOC_TRIM_THRESHOLD_": str(1 << 30)}


def jounce_binary():
    """Build the `jounce` CLI and the `jounce-bench` harness (release); the CLI's path.

    With JOUNCE_PREBUILT=1 the build is skipped and the binaries already in target/release are
    used (e.g. those of the CI's `cargo build --release --workspace --all-targets`, whose features
    differ from a `-p` build's, so a `-p` build would recompile the dependencies)."""
    exe = ROOT / "target" / "release" / "jounce"
    if os.environ.get("JOUNCE_PREBUILT") != "1":
        subprocess.check_call(["cargo", "build", "--release", "-q", "-p", "jounce-cli", "-p", "jounce-bench"],
                              cwd=ROOT)
    return str(exe)


def bench_binary():
    """The `jounce-bench` harness (crates/jounce-bench), built by `jounce_binary()`."""
    return str(ROOT / "target" / "release" / "jounce-bench")


def best_of(fn, repeat):
    fn()  # warm-up
    times = []
    for _ in range(repeat):
        t = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t)
    times.sort()
    return times[0], times[len(times) // 2]


def build_peers(exe):
    """The peers' model (from jounce's exported matrices) and the three peer functions."""
    import numpy as np
    import control

    mats = json.loads(subprocess.check_output([exe, "matrices", "full-car-10dof", "--format", "json"]))
    M = np.array(mats["mass"])
    C = np.array(mats["damping"])
    K = np.array(mats["stiffness"])
    Ku = np.array(mats["road_stiffness"])
    Cu = np.array(mats["road_damping"])
    n = M.shape[0]
    xs = np.array([c["x"] for c in mats["contacts"]])
    # Fixed wheelbase phase of each contact on a 4.5 m wave (rear lags the front).
    phase = np.exp(-1j * 2 * np.pi * (xs.max() - xs) / 4.5)
    Minv = np.linalg.inv(M)
    A = np.block([[np.zeros((n, n)), np.eye(n)], [-Minv @ K, -Minv @ C]])

    def batched(f):
        w = 2 * np.pi * f
        Z = K[None] - (w**2)[:, None, None] * M[None] + 1j * w[:, None, None] * C[None]
        F = (Ku[None] + 1j * w[:, None, None] * Cu[None]) @ phase  # (N, n)
        return np.linalg.solve(Z, F[..., None])[..., 0]

    def modal(f):
        w = 2 * np.pi * f
        lam, V = np.linalg.eig(A)
        G = np.linalg.inv(V)[:, n:] @ Minv
        gk = G @ (Ku @ phase)
        gc = G @ (Cu @ phase)
        eta = (gk[None, :] + 1j * w[:, None] * gc[None, :]) / (1j * w[:, None] - lam[None, :])
        return eta @ V[:n, :].T

    # python-control: inputs are the road displacement at each contact (Cu = 0 here: no tyre damping).
    assert not Cu.any(), "W1 peers assume no tyre damping"
    B = np.vstack([np.zeros((n, Ku.shape[1])), Minv @ Ku])
    sys_ss = control.ss(A, B, np.hstack([np.eye(n), np.zeros((n, n))]), np.zeros((n, Ku.shape[1])))

    def pycontrol(f):
        r = control.frequency_response(sys_ss, 2 * np.pi * f)
        H = np.asarray(r.complex)  # (outputs, inputs, N)
        return np.einsum("oin,i->no", H, phase)

    return mats, {"numpy batched solve": batched, "numpy modal": modal, "python-control": pycontrol}


def main():
    ensure_environment()
    import numpy as np
    import control
    from threadpoolctl import threadpool_info

    repeat = 5
    out_json = None
    args = sys.argv[1:]
    if "--repeat" in args:
        repeat = int(args[args.index("--repeat") + 1])
    if "--json" in args:
        out_json = args[args.index("--json") + 1]

    if "--inner-modal" in args:
        # Child run (see TUNED_MALLOC below): time numpy modal only and print JSON.
        points = int(args[args.index("--inner-modal") + 1])
        exe = str(ROOT / "target" / "release" / "jounce")
        modal = build_peers(exe)[1]["numpy modal"]
        f = np.logspace(np.log10(0.1), np.log10(30.0), points)
        print(json.dumps(best_of(lambda: modal(f), repeat)))
        return

    exe = jounce_binary()
    mats, peers = build_peers(exe)
    names = mats["dofs"]

    def jounce_time(points):
        res = json.loads(
            subprocess.check_output([bench_binary(), "w1", "--points", str(points), "--repeat", str(max(repeat, 10))])
        )
        return res["min_s"], res["median_s"]

    # Accuracy on the 10k grid against jounce's own CLI output.
    f10 = np.logspace(np.log10(0.1), np.log10(30.0), 10_000)
    jr = json.loads(
        subprocess.check_output(
            [exe, "frf", "full-car-10dof", "--input", "road", "--wavelength", "4.5m", "--from", "0.1",
             "--to", "30", "--points", "10000", "--format", "json"]
        )
    )
    Yj = np.stack([np.array(jr["outputs"][d]["real"]) + 1j * np.array(jr["outputs"][d]["imag"]) for d in names], axis=1)
    # Scale per unit class (translations in m, rotations in rad): DOFs that are zero by symmetry
    # (lateral, under a vertical road) are compared at the scale of their class.
    rot = np.array([d.split(".")[1] in ("roll", "pitch", "yaw") for d in names])
    peak = np.abs(Yj).max(axis=0)
    scale = np.where(rot, peak[rot].max(), peak[~rot].max())
    accuracy = {}
    for name, fn in peers.items():
        Y = fn(f10)
        accuracy[name] = float(np.max(np.abs(Y - Yj) / scale))

    rows = []
    for points in (10_000, 100_000):
        f = np.logspace(np.log10(0.1), np.log10(30.0), points)
        jmin, jmed = jounce_time(points)
        rows.append(("jounce (modal)", points, jmin, jmed, None))
        for name, fn in peers.items():
            reps = repeat if points <= 10_000 or name != "python-control" else max(2, repeat // 2)
            pmin, pmed = best_of(lambda: fn(f), reps)
            rows.append((name, points, pmin, pmed, pmin / jmin))
        # jounce's CLI tunes glibc malloc at start-up (mallopt: blocks up to 32 MiB from the heap,
        # freed memory kept), so repeated results are not page-faulted in again. The same tuning
        # for numpy (through glibc's environment variables, read at process start) in a child.
        env = dict(os.environ, **TUNED_MALLOC)
        out = subprocess.check_output(
            [sys.executable, str(Path(__file__).resolve()), "--repeat", str(repeat), "--inner-modal", str(points)],
            env=env,
        )
        pmin, pmed = json.loads(out)
        rows.append(("numpy modal, malloc as jounce", points, pmin, pmed, pmin / jmin))

    blas = [f"{i.get('internal_api')} {i.get('version')} {i.get('architecture')} threads={i.get('num_threads')}"
            for i in threadpool_info()]
    print(f"W1 frequency response, full-car-10dof, 10 outputs; numpy {np.__version__}, control {control.__version__}")
    print("BLAS:", "; ".join(blas))
    print(f"{'implementation':<31}{'points':>9}{'min s':>11}{'median s':>11}{'peer/jounce':>13}")
    for name, points, tmin, tmed, ratio in rows:
        r = "" if ratio is None else f"{ratio:12.1f}x"
        print(f"{name:<31}{points:>9}{tmin:>11.5f}{tmed:>11.5f} {r}")
    print("max |peer - jounce| / max|jounce| per DOF, 10k grid:")
    for name, err in accuracy.items():
        print(f"  {name:<22}{err:.2e}")
    if out_json:
        Path(out_json).write_text(json.dumps({"rows": rows, "accuracy": accuracy, "blas": blas}, indent=1))


if __name__ == "__main__":
    main()
