#!/usr/bin/env python3
"""Workloads W2 and W3 (../../../shared/reference/benchmarks.md, copied in BENCHMARKS.md):
time-domain response, jounce against its Python peers in one run on the same machine.

W2 - linear 10-DOF (`full-car-10dof`), 100 s at 1 ms, chirp 0.5 -> 10 Hz of 10 mm, right track
     0.8x left, rear delayed 0.13 s, all DOF displacements at 1 ms.
     `jounce-bench w2` (exact discretisation, first-order hold) vs scipy.signal.lsim,
     control.forced_response and solve_ivp RK45 (rtol 1e-6, atol 1e-9) on the same A, B (from
     `jounce matrices`), with the same road input arrays.
W3 - nonlinear 7-DOF (cubic springs eps = 50 1/m^2, tires that lift off), 200 s chirp of 20 mm,
     V = 20 m/s. The Python model is written here from the workload text (not from jounce), so
     the comparison also checks jounce's nonlinear assembly. `jounce-bench w3 --method dopri5|rk4`
     vs solve_ivp RK45 (rtol 1e-6) and numpy RK4 at 1 ms; accuracy of every result against
     DOP853 rtol 1e-10.

Usage: python3 bench/peers/w2_w3_time.py [--quick] [--w2-only] [--json OUT]
  --quick runs the slow numpy RK4 peer on the first 20 s only and scales its time by 10.
"""
import json
import os
import subprocess
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent.parent
sys.path.insert(0, str(HERE))
from w1_frf import ensure_environment, bench_binary, jounce_binary  # noqa: E402


def jounce_json(exe, *args):
    return json.loads(subprocess.check_output([exe, *args], text=True))


def chirp(t, amp, f0, f1, T):
    """z(t) = amp*sin(2*pi*(f0*t + (f1-f0)*t^2/(2T))) for 0 <= t <= T, zero outside; and dz/dt."""
    import numpy as np
    t = np.asarray(t, dtype=float)
    on = (t >= 0) & (t <= T)
    ph = 2 * np.pi * (f0 * t + (f1 - f0) * t * t / (2 * T))
    f = f0 + (f1 - f0) * t / T
    return np.where(on, amp * np.sin(ph), 0.0), np.where(on, amp * 2 * np.pi * f * np.cos(ph), 0.0)


def timed(fn):
    t = time.perf_counter()
    r = fn()
    return time.perf_counter() - t, r


def w2(exe, out):
    import numpy as np
    import control
    from scipy import signal
    from scipy.integrate import solve_ivp

    mats = json.loads(subprocess.check_output([exe, "matrices", "full-car-10dof", "--format", "json"], text=True))
    ss = mats["state_space"]
    A = np.array(ss["a"])
    B = np.array(ss["b"])
    names = ss["inputs"]
    contacts = [n for n in names if not n.endswith(".vel")]
    nc = len(contacts)
    t = np.arange(100001) * 1e-3
    U = np.zeros((len(t), 2 * nc))
    for j, c in enumerate(contacts):
        name = c.split(".", 1)[1]
        scale = 0.8 if name.endswith("r") else 1.0
        delay = 0.13 if name.startswith("r") else 0.0
        z, zd = chirp(t - delay, 0.01, 0.5, 10.0, 100.0)
        U[:, j] = scale * z
        U[:, nc + j] = scale * zd
    n = A.shape[0] // 2
    C = np.hstack([np.eye(n), np.zeros((n, n))])
    D = np.zeros((n, 2 * nc))

    jr = jounce_json(bench_binary(), "w2", "--repeat", "5")
    res = {"jounce_exact_s": jr["median_s"]}
    # jounce's own series for the accuracy comparison.
    csv = out / "w2_jounce.csv"
    subprocess.check_call([exe, "simulate", "full-car-10dof", "--road", "chirp:amplitude=10mm,from=40m,to=2m,length=2000m",
                           "--speed", "20m/s", "--right-scale", "0.8", "--duration", "100s", "--method", "exact",
                           "--dt", "1ms", "--out", str(csv), "--format", "json"], stdout=subprocess.DEVNULL)
    J = np.loadtxt(csv, delimiter=",", skiprows=1)[:, 1:]
    sys_ss = signal.StateSpace(A, B, C, D)
    tl, (_, yl, _) = timed(lambda: signal.lsim(sys_ss, U, t))
    tl2, _ = timed(lambda: signal.lsim(sys_ss, U, t))
    res["scipy_lsim_s"] = min(tl, tl2)
    csys = control.ss(A, B, C, D)
    tc, rc = timed(lambda: control.forced_response(csys, T=t, U=U.T))
    res["control_forced_response_s"] = tc

    def rhs(tt, x):
        z, zd = [], []
        u = np.empty(2 * nc)
        for j, c in enumerate(contacts):
            name = c.split(".", 1)[1]
            scale = 0.8 if name.endswith("r") else 1.0
            delay = 0.13 if name.startswith("r") else 0.0
            a, b = chirp(tt - delay, 0.01, 0.5, 10.0, 100.0)
            u[j] = scale * a
            u[nc + j] = scale * b
        return A @ x + B @ u

    ti, ri = timed(lambda: solve_ivp(rhs, (0, 100), np.zeros(2 * n), method="RK45", t_eval=t, rtol=1e-6, atol=1e-9))
    res["solve_ivp_rk45_s"] = ti
    # Deviation from static equilibrium in jounce = the linear state here.
    scale = np.abs(yl).max()
    res["max_diff_vs_lsim_rel"] = float(np.abs(J - yl).max() / scale)
    res["max_diff_control_vs_lsim_rel"] = float(np.abs(np.asarray(rc.outputs).T - yl).max() / scale)
    res["max_diff_rk45_vs_lsim_rel"] = float(np.abs(ri.y[:n].T - yl).max() / scale)
    return res


# --------------------------------------------------------------------------------------------
# W3, from the workload text.
M, IX, IY, A_, B_, TW = 1100.0, 550.0, 1848.0, 1.2, 1.4, 0.5
MU = [25.0, 25.0, 45.0, 45.0]
KS = [15000.0, 15000.0, 17000.0, 17000.0]
CS, EPS, KT, G, V = 2500.0, 50.0, 250e3, 9.80665, 20.0
XC = [A_, A_, -B_, -B_]
YC = [TW, -TW, TW, -TW]


def w3_setup():
    import numpy as np
    F0 = [M * G * B_ / (2 * (A_ + B_))] * 2 + [M * G * A_ / (2 * (A_ + B_))] * 2
    FT0 = [F0[i] + MU[i] * G for i in range(4)]
    xc, yc = np.array(XC), np.array(YC)
    F0, FT0, mu, ks = map(np.array, (F0, FT0, MU, KS))
    delay = np.array([0, 0, (A_ + B_) / V, (A_ + B_) / V])
    scale = np.array([1.0, 0.8, 1.0, 0.8])

    def road(t):
        z, _ = chirp(t - delay, 0.02, 0.5, 10.0, 200.0)
        return scale * z

    def forces(x, t):
        zb, th, ph = x[0], x[1], x[2]  # heave, roll, pitch (ISO: +pitch lowers the nose)
        zu = x[3:7]
        vb, vth, vph = x[7], x[8], x[9]
        vu = x[10:14]
        zc = zb + yc * th - xc * ph   # body corner vertical displacement
        vc = vb + yc * vth - xc * vph
        d = zu - zc                   # suspension compression
        dd = vu - vc
        fs = F0 + ks * (d + EPS * d ** 3) + CS * dd
        ft = np.maximum(FT0 + KT * (road(t) - zu), 0.0)
        return fs, ft

    def rhs(t, x):
        fs, ft = forces(x, t)
        dx = np.empty(14)
        dx[:7] = x[7:]
        dx[7] = (fs.sum() - M * G) / M
        dx[8] = (yc * fs).sum() / IX
        dx[9] = -(xc * fs).sum() / IY
        dx[10:14] = (ft - fs - mu * G) / mu
        return dx

    return rhs, forces


def w3(exe, out, quick):
    import numpy as np
    from scipy.integrate import solve_ivp

    rhs, forces = w3_setup()
    t = np.arange(200001) * 1e-3
    res = {}
    # jounce variants: (name, bench method, simulate args)
    variants = [("rk4", "rk4", ["--method", "rk4"])]
    for rtol in ["1e-6", "1e-5", "1e-4"]:
        variants.append((f"dopri5_rtol{rtol}", f"dopri5:{rtol}",
                         ["--method", "dopri5", "--rtol", rtol, "--atol", str(float(rtol) * 1e-3)]))
    for name, bm, _ in variants:
        jr = jounce_json(bench_binary(), "w3", "--method", bm, "--repeat", "3")
        res[f"jounce_{name}_s"] = jr["median_s"]
        res[f"jounce_{name}_results"] = jr["results"]
    outs = ["body.z", "body.roll", "body.pitch"] + [f"tire_{c}.load" for c in ["fl", "fr", "rl", "rr"]]
    series = {}
    for name, _, margs in variants:
        m = name
        csv = out / f"w3_jounce_{m}.csv"
        args = [exe, "simulate", "full-car-7dof-nonlinear", "--road", "chirp:amplitude=20mm,from=40m,to=2m,length=4000m",
                "--speed", "20m/s", "--right-scale", "0.8", "--duration", "200s", *margs, "--dt", "1ms",
                "--out", str(csv), "--format", "json"]
        for o in outs:
            args += ["--output", o]
        subprocess.check_call(args, stdout=subprocess.DEVNULL)
        series[m] = np.loadtxt(csv, delimiter=",", skiprows=1)[:, 1:]

    x0 = np.zeros(14)
    tr, ref = timed(lambda: solve_ivp(rhs, (0, 200), x0, method="DOP853", t_eval=t, rtol=1e-10, atol=1e-12))
    res["reference_dop853_s"] = tr
    t45, r45 = timed(lambda: solve_ivp(rhs, (0, 200), x0, method="RK45", t_eval=t, rtol=1e-6))
    res["solve_ivp_rk45_s"] = t45

    def rk4(T):
        h = 1e-3
        n = int(round(T / h))
        x = x0.copy()
        ys = np.empty((n + 1, 14))
        ys[0] = x
        for k in range(n):
            tt = k * h
            k1 = rhs(tt, x)
            k2 = rhs(tt + h / 2, x + h / 2 * k1)
            k3 = rhs(tt + h / 2, x + h / 2 * k2)
            k4 = rhs(tt + h, x + h * k3)
            x = x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
            ys[k + 1] = x
        return ys

    T = 20.0 if quick else 200.0
    trk, yrk = timed(lambda: rk4(T))
    res["numpy_rk4_s"] = trk * (200.0 / T)
    res["numpy_rk4_timed_over_s"] = T

    def summary(y, tt):
        loads = np.array([forces(y[:, k], tt[k])[1] for k in range(y.shape[1])]).T
        return {"body_z_range_m": [float(y[0].min()), float(y[0].max())],
                "lift_off_percent": [float(100 * np.mean(loads[i] <= 0)) for i in range(4)],
                "max_tire_force_n": [float(loads[i].max()) for i in range(4)]}, loads

    sref, loads_ref = summary(ref.y, t)
    res["reference_results"] = sref
    zscale = np.abs(ref.y[0]).max()
    res["rk45_body_z_max_error_m"] = float(np.abs(r45.y[0] - ref.y[0]).max())
    nrk = yrk.shape[0]
    res["numpy_rk4_body_z_max_error_m"] = float(np.abs(yrk[:, 0] - ref.y[0][:nrk]).max())
    for name, _, _ in variants:
        m = name
        y = series[m]
        res[f"jounce_{m}_body_z_max_error_m"] = float(np.abs(y[:, 0] - ref.y[0]).max())
        res[f"jounce_{m}_tire_load_max_error_n"] = float(np.abs(y[:, 3:7] - loads_ref.T).max())
    res["body_z_scale_m"] = float(zscale)
    return res


def main():
    ensure_environment()
    import numpy as np  # noqa: F401
    args = sys.argv[1:]
    quick = "--quick" in args
    out_json = args[args.index("--json") + 1] if "--json" in args else None
    exe = jounce_binary()
    out = ROOT / "target" / "peers"
    out.mkdir(parents=True, exist_ok=True)
    r2 = w2(exe, out)
    print("W2", json.dumps(r2, indent=1))
    print(f"W2 ratios: lsim/jounce = {r2['scipy_lsim_s'] / r2['jounce_exact_s']:.1f}x, "
          f"forced_response/jounce = {r2['control_forced_response_s'] / r2['jounce_exact_s']:.1f}x, "
          f"RK45/jounce = {r2['solve_ivp_rk45_s'] / r2['jounce_exact_s']:.0f}x")
    if "--w2-only" in args:
        if out_json:
            Path(out_json).write_text(json.dumps({"w2": r2}, indent=1))
        return
    r3 = w3(exe, out, quick)
    print("W3", json.dumps(r3, indent=1))
    for m in ["rk4", "dopri5_rtol1e-6", "dopri5_rtol1e-5", "dopri5_rtol1e-4"]:
        ok = r3[f"jounce_{m}_body_z_max_error_m"] <= r3["rk45_body_z_max_error_m"]
        print(f"W3 ratios ({m}): RK45/jounce = {r3['solve_ivp_rk45_s'] / r3[f'jounce_{m}_s']:.0f}x, "
              f"numpy RK4/jounce = {r3['numpy_rk4_s'] / r3[f'jounce_{m}_s']:.0f}x, "
              f"error {r3[f'jounce_{m}_body_z_max_error_m']:.2e} m ({'<=' if ok else '>'} RK45's {r3['rk45_body_z_max_error_m']:.2e} m)")
    if out_json:
        Path(out_json).write_text(json.dumps({"w2": r2, "w3": r3}, indent=1))


if __name__ == "__main__":
    main()
