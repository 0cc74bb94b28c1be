#!/usr/bin/env python3
"""Workload W6 (BENCHMARKS.md): model-size scaling. A generated family of models, written here as
model files (TOML) so that both sides read the same model:

  chain  - N bodies of one DOF (z) in series on one tire; masses, stiffnesses and dampings varied
           by a few % (deterministic pattern) so the damping is not proportional.
  ladder - 2 x N/6 rigid bodies of three DOFs (z, roll, pitch) on two rails, rungs between the
           rails, two tires per body on their own contacts (each delayed by its distance behind
           the first): block-banded K, M, C, and 2N/3 road inputs (see ladder_toml).

For each N the whole `jounce` process is timed (wall clock, as a user runs it; peak RSS from
/usr/bin/time) on:
  modes         all complex modes                  peer: scipy.linalg.eigh(K, M) + numpy eig(A)
  modes-below   `--below F`, the lowest ~10 modes  peer: the same full solution (what scipy gives)
  frf           1,000 log frequencies 0.1-30 Hz,   peer: scipy.sparse splu per frequency
                one output (last body z), road       (the same delays)
                under every contact at 20 m/s
  simulate      10 s at 1 ms, one output, a sine   peer: Newmark average acceleration with one
                road at 20 m/s                     scipy.sparse splu (what a scipy user would write)
  matrices      `jounce matrices` to a file        (peak RSS; no peer)
The peers are timed in-process (no start-up), on matrices from `jounce matrices` (same numbers).
Each jounce result is checked against its peer (relative difference printed): frequencies
against eigh, poles of --below against eig, the FRF against the sparse solve, the simulation's
min / max / RMS against the Newmark trace (equal to rounding when jounce also uses Newmark).

Writes bench/peers/w6_results.json and a log-log plot of time against N with the fitted exponent
per operation (bench/peers/w6_scaling.svg; the fit uses N >= 100).

Usage: python3 bench/peers/w6_scaling.py [--sizes 10,30,100,300,1000,2000] [--modes-max 2000]
       [--peer-modes-max N] [--family chain|ladder|both] [--repeat R] [--append]
  --repeat R   the minimum of up to R interleaved runs of jounce and its peer (while under 20 s)
  --append     keep the rows of bench/peers/w6_results.json for other sizes and families
  JOUNCE_EXE=path  time that jounce binary instead of target/release/jounce
The script creates bench/peers/.venv and installs numpy and scipy into it on first use.
"""
import json
import math
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent.parent
sys.path.insert(0, str(HERE))
from w1_frf import ensure_environment, jounce_binary  # noqa: E402


# ---------------------------------------------------------------- model generators (TOML)
def chain_toml(n):
    out = ["[model]", f'name = "chain-{n}"',
           f'description = "W6 chain: {n} bodies in series on one tire"', ""]
    for i in range(n):
        m = 50.0 * (1 + 0.1 * ((i * 7) % 11) / 11)
        out += ["[[body]]", f'name = "b{i}"', f"mass = {m!r}", 'dofs = ["z"]',
                f"cg = [0.0, 0.0, {0.3 + 0.01 * i!r}]", ""]
    out += ["[[contact]]", 'name = "patch"', "x = 0.0", ""]
    out += ["[[element]]", 'name = "tire"', 'type = "tire"', 'from = "road.patch"', 'to = "b0"',
            "stiffness = 200000.0", ""]
    for i in range(1, n):
        k = 1e5 * (1 + 0.1 * ((i * 5) % 13) / 13)
        c = 300.0 * (1 + 0.5 * ((i * 3) % 7) / 7)
        out += ["[[element]]", f'name = "s{i}"', 'type = "spring-damper"', f'from = "b{i - 1}"',
                f'to = "b{i}"', f"stiffness = {k!r}", f"damping = {c!r}", ""]
    return "\n".join(out), f"b{n - 1}.z"


def ladder_toml(ndof):
    """A ladder of rigid bodies, three DOFs each (z, roll, pitch): two rails of L bodies (left and
    right, 1.5 m apart along x), each body joined to the next one on its rail by a spring-damper at
    the shared end point (front of one = rear of the other), to its partner on the other rail by a
    pair of rungs (spring-dampers between inner points 0.5 m ahead of and behind the CGs), and to
    the road by two tires 0.5 m ahead of and behind its CG (0.3 m outboard, 0.3 m inboard: the CG
    between them), each on its own contact
    (delayed by its distance behind the first). N = 6 L DOFs, 4 L contacts; K, C, M are block-banded (bandwidth two bodies)."""
    nr = max(1, round(ndof / 6))
    out = ["[model]", f'name = "ladder-{6 * nr}"',
           f'description = "W6 ladder: 2 x {nr} bodies (z, roll, pitch), rails, rungs, two tires each"', ""]
    a, z = 0.75, 0.3
    for i in range(nr):
        x = -2 * a * i
        # the left rear rung ends 0.3 m off the CG line, the others 0.5 m: with mirror-equal rungs
        # a pair could roll as a mechanism (tires and rungs both blind to it)
        for side, y, yi, yb, yo in (("l", 0.6, 0.1, 0.3, 0.9), ("r", -0.6, -0.1, -0.1, -0.9)):
            v = (i * 7 + (3 if side == "r" else 0)) % 11
            m = 100.0 * (1 + 0.1 * v / 11)
            jx = 8.0 * (1 + 0.2 * ((i * 3) % 5) / 5)
            jy = 20.0 * (1 + 0.2 * ((i * 5) % 7) / 7)
            out += ["[[body]]", f'name = "{side}{i}"', f"mass = {m!r}", f"ixx = {jx!r}", f"iyy = {jy!r}",
                    'dofs = ["z", "roll", "pitch"]', f"cg = [{x!r}, {y!r}, {z!r}]", "[body.points]",
                    f"f = [{x + a!r}, {y!r}, {z!r}]", f"b = [{x - a!r}, {y!r}, {z!r}]",
                    f"if = [{x + 0.5!r}, {yi!r}, {z!r}]", f"ib = [{x - 0.5!r}, {yb!r}, {z!r}]", f"tf = [{x + 0.5!r}, {yo!r}, {z!r}]",
                    f"tb = [{x - 0.5!r}, {2 * y - yo!r}, {z!r}]", ""]
    for i in range(nr):
        for side, y in (("l", 0.9), ("r", -0.9)):  # under the tire points tf, tb
            for e, dx, yc in (("f", 0.5, y), ("b", -0.5, y / 3)):
                out += ["[[contact]]", f'name = "c{side}{i}{e}"', f"x = {-2 * a * i + dx!r}", f"y = {yc!r}", ""]
    for i in range(nr):
        for side in ("l", "r"):
            for e in ("f", "b"):
                out += ["[[element]]", f'name = "t{side}{i}{e}"', 'type = "tire"', f'from = "road.c{side}{i}{e}"',
                        f'to = "{side}{i}.t{e}"', "stiffness = 200000.0", ""]
            if i > 0:
                s = 1.0 if side == "l" else 1.07
                k = s * 1e5 * (1 + 0.1 * ((i * 5) % 13) / 13)
                c = s * 400.0 * (1 + 0.5 * ((i * 3) % 7) / 7)
                out += ["[[element]]", f'name = "s{side}{i}"', 'type = "spring-damper"',
                        f'from = "{side}{i - 1}.b"', f'to = "{side}{i}.f"', f"stiffness = {k!r}",
                        f"damping = {c!r}", ""]
        for e, s in (("f", 1.0), ("b", 0.93)):
            k = s * 5e4 * (1 + 0.1 * ((i * 3) % 11) / 11)
            c = s * 200.0 * (1 + 0.5 * ((i * 5) % 7) / 7)
            out += ["[[element]]", f'name = "rung{i}{e}"', 'type = "spring-damper"', f'from = "r{i}.i{e}"',
                    f'to = "l{i}.i{e}"', f"stiffness = {k!r}", f"damping = {c!r}", ""]
    return "\n".join(out), f"l{nr - 1}.z"


# ---------------------------------------------------------------- timing helpers
def run_timed(cmd):
    """Wall time and peak RSS (MB) of one process; its standard output."""
    t = time.perf_counter()
    p = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    out, err = p.communicate()
    wall = time.perf_counter() - t
    # communicate() reaped the child: its rusage is in RUSAGE_CHILDREN only as a maximum, so
    # run it again under wait4 when RSS matters (matrices); elsewhere report wall time only.
    if p.returncode != 0:
        raise RuntimeError(f"{' '.join(cmd)} failed: {err.decode()[:500]}")
    return wall, out


def run_rss(cmd, stdout_path):
    """Wall time and peak RSS (MB) of one process writing to a file. The RSS comes from
    /usr/bin/time (its own small child): ru_maxrss of a child forked from this Python process
    keeps the parent's high-water mark across exec (893 MB for a 12-DOF export after the
    1,000-DOF peers ran)."""
    rss_path = str(stdout_path) + ".rss"
    with open(stdout_path, "wb") as f:
        t = time.perf_counter()
        p = subprocess.run(["/usr/bin/time", "-f", "%M", "-o", rss_path, *cmd], stdout=f,
                           stderr=subprocess.PIPE)
        wall = time.perf_counter() - t
    if p.returncode != 0:
        raise RuntimeError(f"{' '.join(cmd)} failed: {p.stderr.decode()[:500]}")
    rss = int(Path(rss_path).read_text().split()[-1]) / 1024.0
    os.unlink(rss_path)
    return wall, rss


def csv_column(text, name):
    import csv
    import io
    rows = list(csv.reader(io.StringIO(text.decode() if isinstance(text, bytes) else text)))
    i = rows[0].index(name)
    return [float(r[i]) for r in rows[1:] if r and r[i] != ""]


def csv_columns(text, names):
    """The columns `names` of a CSV text, row-aligned, NaN where a cell is empty."""
    import csv
    import io
    import numpy as np
    rows = list(csv.reader(io.StringIO(text.decode() if isinstance(text, bytes) else text)))
    idx = [rows[0].index(n) for n in names]
    return [np.array([float(r[i]) if r[i] != "" else np.nan for r in rows[1:] if r]) for i in idx]


def timed(fn):
    t = time.perf_counter()
    r = fn()
    return time.perf_counter() - t, r


REPEAT = [1]  # --repeat: the minimum of up to this many runs, while their sum stays under BUDGET
BUDGET = 20.0


def best(fn):
    """Minimum wall time of `fn` (returning (time, result)) over up to REPEAT[0] runs; the first
    run's result. Runs stop once the time spent exceeds BUDGET seconds."""
    t, r = fn()
    spent, k = t, 1
    while k < REPEAT[0] and spent + t < BUDGET:
        t2, _ = fn()
        t, spent, k = min(t, t2), spent + t2, k + 1
    return t, r


# ---------------------------------------------------------------- peers
def load_matrices(exe, path, tmp):
    import numpy as np
    out = Path(tmp) / "m.json"
    wall, rss = run_rss([exe, "matrices", str(path), "--format", "json"], out)
    size = out.stat().st_size
    # The channels' rows (dense, every channel on every state and input) are most of the file
    # (1.4 GB for the 1,000-DOF ladder) and the peers do not need them: the keys are sorted, so
    # "channels" is the first and "contacts" follows it at the top level (2 spaces of indent).
    import mmap
    with open(out, "rb") as f, mmap.mmap(f.fileno(), 0, access=mmap.ACCESS_READ) as mm:
        i = mm.find(b'\n  "contacts": ')
        m = json.loads(b"{" + mm[i:] if i >= 0 else mm[:])
    out.unlink()
    K, M, C = (np.array(m[k]) for k in ("stiffness", "mass", "damping"))
    Ku, Cu = np.array(m["road_stiffness"]), np.array(m["road_damping"])
    return dict(K=K, M=M, C=C, Ku=Ku, Cu=Cu, dofs=m["dofs"], contacts=m["contacts"]), wall, rss, size


def peer_modes(mt):
    import numpy as np
    from scipy import linalg
    K, M, C = mt["K"], mt["M"], mt["C"]
    n = K.shape[0]

    def run():
        w2, phi = linalg.eigh(K, M)
        Minv = np.linalg.inv(M)
        A = np.block([[np.zeros((n, n)), np.eye(n)], [-Minv @ K, -Minv @ C]])
        lam, V = np.linalg.eig(A)
        return w2, lam

    return timed(run)


def road_delays(mt, speed):
    """Each contact's delay behind the leading one, (x_front - x)/V (jounce's road input)."""
    import numpy as np
    x = np.array([c["x"] for c in mt["contacts"]])
    return (x.max() - x) / speed


def peer_frf(mt, freqs, out_index, speed):
    """Road under every contact, in phase left/right, each delayed by its distance behind the
    first: solve (K - w^2 M + jwC) q = (Ku + jw Cu) e^{-jw tau} with one sparse LU per frequency."""
    import numpy as np
    from scipy.sparse import csc_matrix, csr_matrix
    from scipy.sparse.linalg import splu
    K, M, C = (csc_matrix(mt[k]) for k in ("K", "M", "C"))
    Ku, Cu = csr_matrix(mt["Ku"]), csr_matrix(mt["Cu"])
    tau = road_delays(mt, speed)

    def run():
        y = np.empty(len(freqs), dtype=complex)
        for i, f in enumerate(freqs):
            w = 2 * np.pi * f
            phi = np.exp(-1j * w * tau)
            lu = splu((K - w * w * M + 1j * w * C).tocsc())
            q = lu.solve(Ku @ phi + 1j * w * (Cu @ phi))
            y[i] = q[out_index]
        return y

    return timed(run)


def peer_newmark(mt, dt, steps, road, out_index):
    """Average-acceleration Newmark on M q'' + C q' + K q = Ku w + Cu w' (one sparse LU)."""
    import numpy as np
    from scipy.sparse import csc_matrix, csr_matrix
    from scipy.sparse.linalg import splu
    K, M, C = (csc_matrix(mt[k]) for k in ("K", "M", "C"))
    Ku, Cu = csr_matrix(mt["Ku"]), csr_matrix(mt["Cu"])

    def run():
        n = K.shape[0]
        lu = splu((M + 0.5 * dt * C + 0.25 * dt * dt * K).tocsc())
        q, v = np.zeros(n), np.zeros(n)
        w, wd = road(0.0)
        a = splu(M.tocsc()).solve(Ku @ w + Cu @ wd - C @ v - K @ q)
        y = np.empty(steps + 1)
        y[0] = q[out_index]
        for s in range(1, steps + 1):
            w, wd = road(s * dt)
            qp = q + dt * v + 0.25 * dt * dt * a
            vp = v + 0.5 * dt * a
            a = lu.solve(Ku @ w + Cu @ wd - C @ vp - K @ qp)
            q = qp + 0.25 * dt * dt * a
            v = vp + 0.5 * dt * a
            y[s] = q[out_index]
        return y

    return timed(run)


# ---------------------------------------------------------------- plot (SVG, no dependency)
def svg_plot(series, fits, path, title):
    """Log-log lines, one colour per operation, solid for jounce and dashed for the peer, circles
    for the chain and squares for the ladder; the fitted exponent in the legend."""
    W, H, L, R, T, B = 900, 560, 70, 290, 40, 50
    xs = [x for s in series.values() for x, _ in s]
    ys = [y for s in series.values() for _, y in s if y > 0]
    if not xs or not ys:
        return
    lx0, lx1 = math.floor(math.log10(min(xs))), math.ceil(math.log10(max(xs)))
    ly0, ly1 = math.floor(math.log10(min(ys))), math.ceil(math.log10(max(ys)))
    px = lambda x: L + (math.log10(x) - lx0) / max(lx1 - lx0, 1) * (W - L - R)
    py = lambda y: H - B - (math.log10(y) - ly0) / max(ly1 - ly0, 1) * (H - T - B)
    colors = {"modes": "#1f77b4", "scipy eigh+eig": "#1f77b4", "modes --below": "#9467bd",
              "frf": "#d62728", "scipy splu frf": "#d62728", "simulate": "#2ca02c",
              "scipy Newmark": "#2ca02c", "matrices": "#7f7f7f"}
    o = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{W}" height="{H}" font-family="sans-serif" font-size="11">',
         f'<rect width="{W}" height="{H}" fill="white"/>',
         f'<text x="{(W - R) / 2}" y="20" text-anchor="middle" font-size="14">{title}</text>']
    for e in range(lx0, lx1 + 1):
        x = px(10 ** e)
        o.append(f'<line x1="{x}" y1="{T}" x2="{x}" y2="{H - B}" stroke="#ddd"/>')
        o.append(f'<text x="{x}" y="{H - B + 16}" text-anchor="middle">1e{e}</text>')
    for e in range(ly0, ly1 + 1):
        y = py(10 ** e)
        o.append(f'<line x1="{L}" y1="{y}" x2="{W - R}" y2="{y}" stroke="#ddd"/>')
        o.append(f'<text x="{L - 6}" y="{y + 4}" text-anchor="end">1e{e} s</text>')
    o.append(f'<text x="{(L + W - R) / 2}" y="{H - 12}" text-anchor="middle">N (DOF)</text>')
    for i, (name, pts) in enumerate(series.items()):
        op, _, fam = name.partition(", ")
        col = colors.get(op, "#000")
        dash = ' stroke-dasharray="6,3"' if op.startswith("scipy") else ""
        pts = [(x, y) for x, y in pts if y > 0]
        d = " ".join(f"{px(x):.1f},{py(y):.1f}" for x, y in pts)
        o.append(f'<polyline points="{d}" fill="none" stroke="{col}" stroke-width="1.8"{dash}/>')
        mark = (lambda x, y: f'<rect x="{x - 3:.1f}" y="{y - 3:.1f}" width="6" height="6" fill="white" stroke="{col}" stroke-width="1.5"/>') \
            if fam == "ladder" else (lambda x, y: f'<circle cx="{x:.1f}" cy="{y:.1f}" r="3" fill="{col}"/>')
        for x, y in pts:
            o.append(mark(px(x), py(y)))
        k = fits.get(name)
        label = f"{name} (N^{k:.2f})" if k is not None else name
        ly = T + 10 + 17 * i
        o.append(f'<line x1="{W - R + 10}" y1="{ly}" x2="{W - R + 34}" y2="{ly}" stroke="{col}" stroke-width="1.8"{dash}/>')
        o.append(mark(W - R + 22, ly))
        o.append(f'<text x="{W - R + 40}" y="{ly + 4}">{label}</text>')
    o.append(f'<text x="{W - R + 10}" y="{T + 22 + 17 * len(series)}">fit: least squares over N &#8805; 100</text>')
    o.append("</svg>")
    Path(path).write_text("\n".join(o) + "\n")


def fit_exponent(pts, nmin=100):
    pts = [(x, y) for x, y in pts if x >= nmin and y > 0]
    if len(pts) < 2:
        return None
    lx = [math.log(x) for x, _ in pts]
    ly = [math.log(y) for _, y in pts]
    mx, my = sum(lx) / len(lx), sum(ly) / len(ly)
    sxx = sum((a - mx) ** 2 for a in lx)
    return sum((a - mx) * (b - my) for a, b in zip(lx, ly)) / sxx


# ---------------------------------------------------------------- main
SERIES = (("modes_s", "modes"), ("scipy_modes_s", "scipy eigh+eig"), ("below_s", "modes --below"),
          ("frf_s", "frf"), ("scipy_frf_s", "scipy splu frf"), ("simulate_s", "simulate"),
          ("scipy_newmark_s", "scipy Newmark"), ("matrices_s", "matrices"))


def interleaved(fj, fp):
    """jounce and peer alternately, up to REPEAT[0] times each while both fit in BUDGET; the
    minimum of each and the first result of each. `fp` may be None (no peer)."""
    tj, rj = fj()
    tp, rp = fp() if fp else (None, None)
    spent, k = tj + (tp or 0.0), 1
    while k < REPEAT[0] and 2 * spent / k + spent < BUDGET:
        t2, _ = fj()
        tj, spent = min(tj, t2), spent + t2
        if fp:
            t2, _ = fp()
            tp, spent = min(tp, t2), spent + t2
        k += 1
    return tj, rj, tp, rp, k


def run_size(exe, fam, n, tmp, modes_max, peer_modes_max):
    import numpy as np
    from scipy import linalg
    text, out_ch = (chain_toml if fam == "chain" else ladder_toml)(n)
    path = Path(tmp) / f"{fam}-{n}.toml"
    path.write_text(text)
    mt, t_mat, rss_mat, size = load_matrices(exe, path, tmp)
    ndof = len(mt["dofs"])
    out_index = mt["dofs"].index(out_ch)
    r = {"family": fam, "n": ndof, "contacts": len(mt["contacts"]), "matrices_s": t_mat,
         "matrices_rss_mb": rss_mat, "matrices_json_mb": size / 1e6}
    jt = lambda cmd: (lambda: run_timed(cmd))
    # modes (all). CSV: the modes table (frequencies, damping, energy per DOF); the JSON of every
    # shape of a 2,000-DOF model is 24 M numbers.
    lam_ref = None
    if ndof <= modes_max:
        peer = (lambda: peer_modes(mt)) if ndof <= peer_modes_max else None
        t_j, out, t_p, pr, k = interleaved(jt([exe, "modes", str(path), "--format", "csv"]), peer)
        fj = np.sort(csv_column(out, "undamped_hz"))
        r.update(modes_s=t_j, modes_runs=k)
        if pr is not None:
            w2, lam_ref = pr
            fp = np.sort(np.sqrt(np.maximum(w2, 0)) / (2 * np.pi))
            r.update(scipy_modes_s=t_p, modes_check=float(np.max(np.abs(fj - fp) / fp.max())))
            # every underdamped pole (from damped frequency and damping ratio) against numpy's
            # eigenvalues of A (the nearest, relative to the pole's modulus)
            fd_all, z_all = csv_columns(out, ["damped_hz", "damping_ratio"])
            ok = np.isfinite(fd_all) & np.isfinite(z_all) & (z_all < 1) & (fd_all > 0)
            wn = 2 * np.pi * fd_all[ok] / np.sqrt(1 - z_all[ok] ** 2)
            lam = -z_all[ok] * wn + 2j * np.pi * fd_all[ok]
            d = np.abs(lam_ref[None, :] - lam[:, None]).min(axis=1) / np.abs(lam)
            r.update(modes_pole_check=float(d.max()) if len(d) else None, modes_poles=int(ok.sum()))
    # modes --below F: F between the 10th and 11th undamped modes (from scipy eigh).
    w2 = linalg.eigh(mt["K"], mt["M"], eigvals_only=True)
    f_und = np.sqrt(np.maximum(w2, 0)) / (2 * np.pi)
    if lam_ref is None:
        r["undamped_check_src"] = "eigh only"
    k10 = min(10, ndof - 1)
    F = 0.5 * (f_und[k10 - 1] + f_und[k10]) if ndof > 1 else f_und[0] * 1.01
    t_b, out, _, _, _ = interleaved(jt([exe, "modes", str(path), "--below", f"{F}Hz", "--format", "csv"]), None)
    fd = csv_column(out, "damped_hz")
    zeta = csv_column(out, "damping_ratio")
    fu = np.sort(csv_column(out, "undamped_hz"))
    r.update(below_s=t_b, below_modes=len(fd), below_hz=F,
             below_undamped_check=float(np.max(np.abs(fu - f_und[:len(fu)]) / f_und[len(fu) - 1])))
    if lam_ref is not None:
        # poles of the modes below F (from damped frequency and damping ratio) against the full
        # eigen-solution of numpy (closest pole).
        worst = 0.0
        for f_d, z in zip(fd, zeta):
            wn = 2 * np.pi * f_d / np.sqrt(1 - z * z)
            lam = complex(-z * wn, 2 * np.pi * f_d)
            worst = max(worst, float(np.min(np.abs(lam_ref - lam)) / abs(lam)))
        r["below_check"] = worst
    # frf: road under every contact (in phase left/right, delayed by x), 1,000 log frequencies.
    freqs = np.logspace(np.log10(0.1), np.log10(30.0), 1000)
    t_f, out, t_pf, yp, _ = interleaved(
        jt([exe, "frf", str(path), "--input", "road", "--speed", "20", "--output", out_ch,
            "--points", "1000", "--format", "json"]),
        lambda: peer_frf(mt, freqs, out_index, 20.0))
    jf = json.loads(out)
    c = jf["outputs"][out_ch]
    yj = np.array(c["real"]) + 1j * np.array(c["imag"])
    r.update(frf_s=t_f, scipy_frf_s=t_pf, frf_method=jf.get("method"),
             frf_check=float(np.max(np.abs(yj - yp)) / np.max(np.abs(yp))))
    # simulate: 10 s at 1 ms, sine road of 10 m wavelength, 10 mm, at 20 m/s; every contact on
    # the same sine, delayed by its distance behind the first (jounce's sine is defined before
    # the start too: no lead-in).
    dt, dur, lam_r, amp, V = 1e-3, 10.0, 10.0, 0.01, 20.0
    steps = int(round(dur / dt))
    tau = road_delays(mt, V)
    kr = 2 * np.pi / lam_r
    road = lambda t: (amp * np.sin(kr * V * (t - tau)), amp * kr * V * np.cos(kr * V * (t - tau)))
    t_s, out, t_ps, yn, _ = interleaved(
        jt([exe, "simulate", str(path), "--road", f"sine:wavelength={lam_r}m,amplitude={amp * 1000}mm",
            "--speed", f"{V}", "--duration", f"{dur}", "--dt", f"{dt}", "--output", out_ch,
            "--format", "json"]),
        lambda: peer_newmark(mt, dt, steps, road, out_index))
    js = json.loads(out)
    st = js["outputs"][out_ch]
    # summary statistics of the output against the peer's trace, relative to its peak (jounce's
    # `exact` is the exact discretisation; Newmark has its period error, so equal only to it)
    # (the far end of the 1,000-body chain has not moved yet after 10 s: a peak of 0)
    peak = float(np.abs(yn).max())
    rms_p = float(np.sqrt(np.mean(yn ** 2)))
    diff = max(abs(st["rms"] - rms_p), abs(st["max"] - yn.max()), abs(st["min"] - yn.min()))
    r.update(simulate_s=t_s, simulate_method=js.get("method"), scipy_newmark_s=t_ps,
             simulate_peak=peak, simulate_check=diff / peak if peak > 0 else diff)
    return r


def main():
    ensure_environment()
    from threadpoolctl import threadpool_info

    args = sys.argv[1:]
    opt = lambda k, d: args[args.index(k) + 1] if k in args else d
    sizes = [int(s) for s in opt("--sizes", "10,30,100,300,1000,2000").split(",")]
    modes_max = int(opt("--modes-max", "2000"))
    peer_modes_max = int(opt("--peer-modes-max", str(modes_max)))
    REPEAT[0] = int(opt("--repeat", "1"))
    family = opt("--family", "chain")
    families = ["chain", "ladder"] if family == "both" else [family]
    # JOUNCE_EXE: another build of the CLI (e.g. a base commit's, for a before/after run)
    exe = os.environ.get("JOUNCE_EXE") or jounce_binary()
    results_path = HERE / "w6_results.json"
    rows = []
    if "--append" in args and results_path.exists():
        rows = json.loads(results_path.read_text())["rows"]
    with tempfile.TemporaryDirectory() as tmp:
        for fam in families:
            for n in sizes:
                r = run_size(exe, fam, n, tmp, modes_max, peer_modes_max)
                r["date"] = time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime())
                r["load_average"] = os.getloadavg()
                rows = [x for x in rows if (x.get("family", "chain"), x["n"]) != (fam, r["n"])] + [r]
                print(json.dumps(r), file=sys.stderr)
    rows.sort(key=lambda x: (x.get("family", "chain"), x["n"]))
    fams = sorted({x.get("family", "chain") for x in rows})
    series = {}
    for fam in fams:
        for key, label in SERIES:
            pts = [(x["n"], x[key]) for x in rows if x.get("family", "chain") == fam and x.get(key)]
            if pts:
                series[label if len(fams) == 1 else f"{label}, {fam}"] = pts
    fits = {name: fit_exponent(pts) for name, pts in series.items()}
    svg_plot(series, fits, HERE / "w6_scaling.svg", "W6: time against model size (log-log)")
    blas = [f"{i.get('internal_api')} {i.get('version')} threads={i.get('num_threads')}" for i in threadpool_info()]
    result = {"rows": rows, "fits": fits, "blas": blas, "date": time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime()),
              "cpu": os.cpu_count()}
    results_path.write_text(json.dumps(result, indent=1) + "\n")
    # Markdown table.
    print("| family | N | modes | scipy | modes --below | frf | scipy splu | simulate | scipy Newmark | matrices | RSS MB |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    f = lambda v: "—" if v is None else f"{v:.3g} s"
    for r in rows:
        print(f"| {r.get('family', 'chain')} | {r['n']} | {f(r.get('modes_s'))} | {f(r.get('scipy_modes_s'))} | {f(r.get('below_s'))} | "
              f"{f(r.get('frf_s'))} | {f(r.get('scipy_frf_s'))} | {f(r.get('simulate_s'))} ({r.get('simulate_method')}) | "
              f"{f(r.get('scipy_newmark_s'))} | {f(r.get('matrices_s'))} | {r['matrices_rss_mb']:.0f} |")
    print()
    print("| family | N | modes vs eigh | modes poles vs eig | --below poles vs eig | --below undamped vs eigh | frf vs splu | simulate vs Newmark |")
    print("|---|---|---|---|---|---|---|---|")
    g = lambda v: "—" if v is None else f"{v:.1e}"
    for r in rows:
        print(f"| {r.get('family', 'chain')} | {r['n']} | {g(r.get('modes_check'))} | {g(r.get('modes_pole_check'))} | {g(r.get('below_check'))} | "
              f"{g(r.get('below_undamped_check'))} | {g(r.get('frf_check'))} | {g(r.get('simulate_check'))} |")
    print()
    for name, k in fits.items():
        if k is not None:
            print(f"- fitted exponent, {name}: {k:.2f}")
    print("BLAS:", "; ".join(blas))


if __name__ == "__main__":
    main()
