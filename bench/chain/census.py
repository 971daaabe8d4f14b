#!/usr/bin/env python3
"""A correctness census of turgor's chains against the independent scipy peer.

Draws random chains (fixed seed) over a box of parameters — N = 1…5 (`--cells`), double and
single shared walls, flaccid and straight natural curvature, 𝒜 0.3–1, ℬ 1e-5–1e-3
(`--bending`), Θ 0.5–π/2, 𝒫 1e-4–0.3 (`--pressure`), a couple μ̂ up to ±3e-3 on about half,
gravity 𝒢 up to 1e-3 on a third of the symmetric cells (`--gravity LO HI`: on all of them,
log-uniformly); asymmetric cells and end forces through chain
configs (TOML, SI numbers with L̄ = 1 m, Ȳ = 1 N/m), and with `--pressures K` K chains with a
pressure per cell (not uniform: turgor continues them from the flaccid chain) — and solves each with `turgor chain …
--error-tol 1e-10` and with bench/peer/chain_peer.py (tol 1e-8, good to ~1e-11). Every
shared output is compared; a case disagrees when the largest difference exceeds max(1e-7,
100 × turgor's estimate). turgor's outputs are also checked for internal consistency (tip,
rotation, mean curvature, widths and curvatures from the walls, the clamp's force and couple
balance, mirror symmetry and uniformity where they hold).

    bench/chain/census                 # 95 cases (80 symmetric, 10 asymmetric, 5 end forces)
    bench/chain/census --cases 10 2 2  # fewer
    bench/chain/census --cases 16 4 2 --bending 1e-7 1e-5 --seed 17  # thin walls (small ℬ)
    bench/chain/census --cases 0 0 0 --pressures 12 --seed 19  # a pressure per cell
    bench/chain/census --cases 20 0 0 --bending 1e-7 1e-4 --pressure 1e-6 1e-2 \
        --gravity 1e-3 0.3 --seed 20  # floppy chains under their weight

Writes target/chain-census/results.jsonl (one record per case) and prints a summary; exits 1
if any case disagrees, fails in turgor only, or fails a check.
"""

import argparse
import json
import math
import os
import random
import shlex
import subprocess
import sys
import time

ROOT = os.path.normpath(os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", ".."))
PEER = os.path.join(ROOT, "bench", "peer", "chain_peer.py")
ENV = dict(os.environ, OMP_NUM_THREADS="1", OPENBLAS_NUM_THREADS="1", MKL_NUM_THREADS="1")
PEER_TOL = 1e-8
TURGOR = PY = OUT = None  # set by main()
BENDING = (1e-5, 1e-3)  # the range of ℬ drawn (--bending)
CELLS = (1, 5)  # the range of N drawn (--cells)
PRESSURES = (1e-4, 0.3)  # the range of 𝒫 drawn (--pressure)
GRAVITY = None  # (LO, HI): every symmetric chain under 𝒢 drawn log-uniformly (--gravity)
PROPORTIONAL = False  # the peer's end loads ramped together, as turgor's (--proportional)


def peer_module():
    """bench/peer/chain_peer.py as a module (needs numpy and scipy, as the peer does)."""
    if "chain_peer" not in sys.modules:
        sys.path.insert(0, os.path.dirname(PEER))
    import chain_peer
    return chain_peer


def run(cmd, timeout):
    t0 = time.perf_counter()
    try:
        p = subprocess.run(cmd, capture_output=True, text=True, env=ENV, timeout=timeout)
        rc, so, se = p.returncode, p.stdout, p.stderr
    except subprocess.TimeoutExpired:
        rc, so, se = "timeout", "", "timeout"
    rec = {"rc": rc, "seconds": round(time.perf_counter() - t0, 4),
           "stderr": se.strip()[-2000:], "cmd": " ".join(shlex.quote(x) for x in cmd)}
    out = None
    if rc == 0:
        try:
            out = json.loads(so)
        except ValueError as e:
            rec["parse_error"] = str(e)
    rec["ok"] = out is not None
    return rec, out


def flatten(o, p=""):
    if isinstance(o, dict):
        for k, v in o.items():
            yield from flatten(v, f"{p}.{k}" if p else k)
    elif isinstance(o, list):
        for i, v in enumerate(o):
            yield from flatten(v, f"{p}[{i}]")
    elif o is None:
        yield p, float("nan")
    elif isinstance(o, (int, float)) and not isinstance(o, bool):
        yield p, float(o)


SKIP = {"seconds", "nodes"}


def compare(a, b):
    """Max |a − b| over every numeric key of the peer's output b (shape keys of turgor)."""
    A, B = dict(flatten(a)), dict(flatten(b))
    missing = [k for k in B if k not in A and k.split(".")[-1] not in SKIP]
    worst = (0.0, None, None, None)
    nan = []
    for k, vb in B.items():
        if k.split(".")[-1] in SKIP or k not in A:
            continue
        va = A[k]
        if not (math.isfinite(va) and math.isfinite(vb)):
            nan.append(k)
            continue
        d = abs(va - vb)
        if d > worst[0] or worst[1] is None:
            worst = (d, k, va, vb)
    return {"max_diff": worst[0], "key": worst[1], "turgor": worst[2], "peer": worst[3],
            "missing_in_turgor": missing, "nonfinite": nan, "n_keys": len(B)}


def physical_checks(o, c):
    """Internal consistency and plausibility of one turgor output (absolute tolerances)."""
    bad = []
    N, a = c["N"], c["aspect"]
    vals = [v for _, v in flatten(o)]
    if any(not math.isfinite(v) for v in vals):
        bad.append("non-finite value")
    cells, walls = o.get("cells", []), o.get("walls", [])
    if len(cells) != N or len(walls) != N + 1:
        bad.append(f"lengths cells={len(cells)} walls={len(walls)}")
        return bad
    for j, cl in enumerate(cells):
        if not (cl["w_hat"] > 0 and cl["area_hat"] > 0 and cl["strain_max"] >= -1e-12):
            bad.append(f"cell {j} non-positive w/area/strain")
    for i, w in enumerate(walls):
        if not w["t_hat"] > 0:
            bad.append(f"wall {i} t_hat <= 0")
    if abs(walls[0]["x_hat"]) + abs(walls[0]["z_hat"]) + abs(walls[0]["phi"]) > 0:
        bad.append("wall 0 not clamped at the origin")
    tol = 1e-9
    chk = []
    chk.append(("tip_x", o["tip_x_hat"] - walls[-1]["x_hat"]))
    chk.append(("tip_z", o["tip_z_hat"] - walls[-1]["z_hat"]))
    chk.append(("rotation", o["rotation"] - (walls[0]["phi"] - walls[-1]["phi"])))
    chk.append(("area_mean", o["area_hat"] - sum(x["area_hat"] for x in cells) / N))
    sw = sum(x["w_hat"] for x in cells)
    chk.append(("mean_kappa", o["mean_kappa_hat"] - a * o["rotation"] / sw))
    for j, cl in enumerate(cells):
        dx = walls[j + 1]["x_hat"] - walls[j]["x_hat"]
        dz = walls[j + 1]["z_hat"] - walls[j]["z_hat"]
        chk.append((f"w[{j}]", cl["w_hat"] - math.hypot(dx, dz)))
        D = walls[j]["phi"] - walls[j + 1]["phi"]
        chk.append((f"kappa[{j}]", cl["kappa_hat"] - a * 2 * math.sin(D / 2) / cl["w_hat"]))
    G, Fx, Fz, mu = c["G"], c["Fx"], c["Fz"], c["mu"]
    A_tot = sum(x["area_hat"] for x in cells) * a
    chk.append(("balance_fx", o["reaction"]["force_x_hat"] + Fx))
    chk.append(("balance_fz", o["reaction"]["force_z_hat"] - (-Fz + G * A_tot)))
    if G == 0:
        # couple: M = μ̂ L_L, over Ȳ L_L, minus the end force's moment about the clamp
        cx, cz = o["tip_x_hat"], o["tip_z_hat"]
        chk.append(("balance_couple", o["reaction"]["couple_hat"]
                    - (mu - (cx * Fz - cz * Fx) / a)))
    if c.get("asym") is None and mu == 0 and G == 0 and Fx == 0 and Fz == 0:
        # a top/bottom-symmetric cell: the chain is mirror-symmetric, no rotation
        chk.append(("symmetric_rotation", o["rotation"]))
        chk.append(("symmetric_tip_z", o["tip_z_hat"]))
    if (c.get("asym") is None and c["shared"] == "double" and G == 0 and Fx == 0 and Fz == 0
            and N > 1 and not c.get("Ps")):
        # a uniform double-walled chain: N identical cells
        for j in range(1, N):
            for k in ("w_hat", "area_hat", "kappa_hat", "strain_max"):
                chk.append((f"uniform_{k}[{j}]", cells[j][k] - cells[0][k]))
    est = o.get("error_estimate", 0.0) or 0.0
    lim = max(tol, 100 * est)
    for name, v in chk:
        if not abs(v) <= lim:
            bad.append(f"{name}: {v:.3e}")
    return bad


def turgor_cmd(c):
    if c.get("config"):
        base = [TURGOR, "chain", "--config", c["config"]]
    else:
        base = [TURGOR, "chain", "--cells", str(c["N"]), "--aspect", repr(c["aspect"]),
                "--bending", repr(c["bending"]), "--theta", repr(c["theta"]),
                "--pressure", repr(c["P"]), f"--moment={c['mu']!r}",
                f"--gravity={c['G']!r}", "--shared-walls", c["shared"],
                "--natural", c["natural"]]
    return base + ["--format", "json", "--error-tol", "1e-10", "--quiet"]


def peer_cmd(c, tol, sign=1.0):
    pressure = ",".join(repr(p) for p in c["Ps"]) if c.get("Ps") else repr(c["P"])
    cmd = [PY, PEER, "--cells", str(c["N"]), "--aspect", repr(c["aspect"]),
           "--bending", repr(c["bending"]), "--theta", repr(c["theta"]),
           "--pressure", pressure, f"--moment={sign * c['mu']!r}",
           f"--gravity={sign * c['G']!r}", "--shared-walls", c["shared"],
           "--natural", c["natural"], "--tol", repr(tol)]
    if c.get("asym"):
        cmd += ["--asym", ",".join(f"{k}={v!r}" for k, v in c["asym"].items())]
    if c["Fx"] or c["Fz"]:
        cmd += [f"--end-force={c['Fx']!r},{c['Fz']!r}"]
    if PROPORTIONAL:
        cmd += ["--proportional"]
    return cmd


def write_config(c, path):
    """The peer's cell, symmetric_cell(aspect, bending, theta, asym) of
    bench/peer/chain_peer.py (one definition of the asymmetric cell for both codes), in SI
    numbers with L̄ = 1 m, Ȳ = 1 N/m: per surface wall h = √(12 B/Y), E = Y/h, its L and Θ;
    the lateral walls E_L h_L = Y_L, L_L; p = 𝒫 (Pa), couple = μ̂ L_L (N), force = F̂ (N/m),
    g = 1, ρ_c = 𝒢."""
    cell = peer_module().symmetric_cell(c["aspect"], c["bending"], c["theta"], c.get("asym"))

    def wall(w):
        h = math.sqrt(12 * w.B / w.Y)
        return f"E = {w.Y / h!r}\nh = {h!r}\nL = {w.L!r}\ntheta = {w.Theta!r}\n\n"

    h_l = 0.01
    s = (f'[chain]\ncells = {c["N"]}\nshared_walls = "{c["shared"]}"\n'
         f'natural = "{c["natural"]}"\n\n'
         f"[top]\n{wall(cell.top)}[bottom]\n{wall(cell.bottom)}"
         f"[lateral]\nE = {cell.Y_L / h_l!r}\nh = {h_l!r}\nL = {cell.L_L!r}\n\n"
         f"[load]\np = {c['P']!r}\ncouple = {c['mu'] * c['aspect']!r}\n"
         f"force_x = {float(c['Fx'])!r}\nforce_z = {float(c['Fz'])!r}\n")
    if c["G"]:
        s += f"\n[gravity]\ng = 1.0\ncontent_density = {c['G']!r}\n"
    for j, p in enumerate(c.get("Ps") or [], start=1):
        s += f"\n[[cell]]\nindex = {j}\np = {p!r}\n"
    with open(path, "w") as f:
        f.write(s)


def loguni(rng, lo, hi):
    return math.exp(rng.uniform(math.log(lo), math.log(hi)))


def draw(rng, kind, idx):
    c = {"id": f"{kind}{idx:03d}", "kind": kind,
         "N": rng.randint(*CELLS),
         "shared": rng.choice(["double", "single"]),
         "natural": rng.choice(["flaccid", "straight"]),
         "aspect": round(rng.uniform(0.3, 1.0), 6),
         "bending": float(f"{loguni(rng, *BENDING):.6g}"),
         "theta": round(rng.uniform(0.5, math.pi / 2), 6),
         "P": float(f"{loguni(rng, *PRESSURES):.6g}"),
         "mu": 0.0, "G": 0.0, "Fx": 0.0, "Fz": 0.0, "asym": None}
    if rng.random() < 0.5:
        c["mu"] = round(rng.uniform(-3e-3, 3e-3), 9)
    if kind == "sym" and GRAVITY is not None:
        c["G"] = float(f"{loguni(rng, *GRAVITY):.6g}")
    elif kind == "sym" and rng.random() < 1 / 3:
        c["G"] = float(f"{rng.uniform(0, 1e-3):.6g}")
    if kind in ("asym", "force") and (kind == "asym" or rng.random() < 0.5):
        while True:
            a = {"R_E": round(loguni(rng, 0.5, 2.0), 6), "R_h": round(rng.uniform(0.8, 1.25), 6),
                 "R_L": round(rng.uniform(0.8, 1.25), 6),
                 "R_Theta": round(rng.uniform(0.7, 1.4), 6)}
            tp = 2 * c["theta"] / (1 + a["R_Theta"])
            if max(tp, a["R_Theta"] * tp) <= math.pi / 2:
                break
        c["asym"] = a
    if kind == "force":
        c["Fx"] = round(rng.uniform(-3e-4, 3e-4), 9)
        c["Fz"] = round(rng.uniform(-3e-4, 3e-4), 9)
    if kind == "press":
        # per-cell pressures, 0.3–3 × 𝒫 each: not a uniform chain, so turgor takes the
        # continuation from the flaccid chain, not its periodic-cell start
        c["N"] = max(c["N"], 2)
        c["Ps"] = [float(f"{c['P'] * loguni(rng, 0.3, 3.0):.6g}") for _ in range(c["N"])]
    if kind in ("asym", "force", "press"):
        c["config"] = os.path.join(OUT, "configs", f"{c['id']}.toml")
        write_config(c, c["config"])
    return c


def one_case(c):
    trec, tout = run(turgor_cmd(c), 300)
    prec, pout = run(peer_cmd(c, PEER_TOL), 900)
    rec = {"case": c, "turgor": trec, "peer": prec, "flags": []}
    if tout is not None:
        rec["error_estimate"] = tout.get("error_estimate")
        rec["checks"] = physical_checks(tout, c)
        if rec["checks"]:
            rec["flags"].append("TURGOR_CHECK")
    if not trec["ok"]:
        crash = "panicked" in trec["stderr"] or (isinstance(trec["rc"], int) and trec["rc"] < 0)
        rec["flags"].append("TURGOR_CRASH" if crash else
                            "TURGOR_FAIL" + ("_PEER_OK" if prec["ok"] else "_PEER_FAIL"))
    if tout is not None and pout is not None:
        cmp = compare(tout, pout)
        cmp["threshold"] = max(1e-7, 100 * (rec["error_estimate"] or 0.0))
        rec["compare"] = cmp
        if cmp["nonfinite"] or cmp["missing_in_turgor"] or cmp["max_diff"] > cmp["threshold"]:
            rec["flags"].append("DISAGREEMENT")
    return rec


def main():
    global TURGOR, PY, OUT, BENDING, CELLS, PRESSURES, GRAVITY, PROPORTIONAL
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cases", type=int, nargs=3, default=[80, 10, 5],
                    metavar=("SYMMETRIC", "ASYMMETRIC", "FORCE"))
    ap.add_argument("--pressures", type=int, default=0, metavar="K",
                    help="also K chains with a pressure per cell (0.3–3 × 𝒫 each), drawn after "
                         "the others (default 0)")
    ap.add_argument("--seed", type=int, default=16)
    ap.add_argument("--bending", type=float, nargs=2, default=list(BENDING), metavar=("LO", "HI"),
                    help="the range of ℬ drawn, log-uniformly (default 1e-5 1e-3)")
    ap.add_argument("--cells", type=int, nargs=2, default=list(CELLS), metavar=("LO", "HI"),
                    help="the range of N drawn, uniformly (default 1 5)")
    ap.add_argument("--pressure", type=float, nargs=2, default=list(PRESSURES),
                    metavar=("LO", "HI"), help="the range of 𝒫 drawn, log-uniformly "
                                                "(default 1e-4 0.3)")
    ap.add_argument("--gravity", type=float, nargs=2, metavar=("LO", "HI"),
                    help="every symmetric chain under a 𝒢 drawn log-uniformly in this range "
                         "(default: a third of them, uniformly up to 1e-3)")
    ap.add_argument("--proportional", action="store_true",
                    help="the peer ramps the couple, gravity and end force together, along "
                         "turgor's path (default: one after the other), so that both stop at "
                         "the same fold")
    ap.add_argument("--turgor", default=os.path.join(ROOT, "target", "release", "turgor"))
    ap.add_argument("--python", default=sys.executable, help="python with scipy, for the peer")
    ap.add_argument("--out", default=os.path.join(ROOT, "target", "chain-census"))
    a = ap.parse_args()
    if not 1 <= a.cells[0] <= a.cells[1]:
        ap.error(f"--cells {a.cells[0]} {a.cells[1]}: need 1 <= LO <= HI")
    if not 0 < a.bending[0] <= a.bending[1] <= 1:
        ap.error(f"--bending {a.bending[0]} {a.bending[1]}: need 0 < LO <= HI <= 1")
    if not 0 < a.pressure[0] <= a.pressure[1]:
        ap.error(f"--pressure {a.pressure[0]} {a.pressure[1]}: need 0 < LO <= HI")
    if a.gravity is not None and not 0 < a.gravity[0] <= a.gravity[1]:
        ap.error(f"--gravity {a.gravity[0]} {a.gravity[1]}: need 0 < LO <= HI")
    if a.pressures < 0:
        ap.error(f"--pressures {a.pressures}: need K >= 0")
    TURGOR, PY, OUT, BENDING, CELLS = a.turgor, a.python, a.out, tuple(a.bending), tuple(a.cells)
    PRESSURES, GRAVITY = tuple(a.pressure), a.gravity and tuple(a.gravity)
    PROPORTIONAL = a.proportional
    os.makedirs(os.path.join(OUT, "configs"), exist_ok=True)
    rng = random.Random(a.seed)
    n_sym, n_asym, n_force = a.cases
    cases = [draw(rng, "sym", i) for i in range(n_sym)]
    cases += [draw(rng, "asym", i) for i in range(n_asym)]
    cases += [draw(rng, "force", i) for i in range(n_force)]
    cases += [draw(rng, "press", i) for i in range(a.pressures)]
    recs = []
    with open(os.path.join(OUT, "results.jsonl"), "w") as f:
        for c in cases:
            r = one_case(c)
            recs.append(r)
            f.write(json.dumps(r) + "\n")
            f.flush()
            cm = r.get("compare", {})
            print(f"{c['id']}: N={c['N']} {c['shared']} {c['natural']} G={c['G']} mu={c['mu']} "
                  f"F=({c['Fx']}, {c['Fz']}) max diff {cm.get('max_diff', float('nan')):.1e} "
                  f"({cm.get('key')}) {' '.join(r['flags'])}", file=sys.stderr, flush=True)
    compared = [r for r in recs if "compare" in r]
    both_fail = [r for r in recs if "TURGOR_FAIL_PEER_FAIL" in r["flags"]]
    bad = [r for r in recs if set(r["flags"]) - {"TURGOR_FAIL_PEER_FAIL"}]
    print(f"{len(recs)} cases: {len(compared)} compared, worst difference "
          f"{max((r['compare']['max_diff'] for r in compared), default=float('nan')):.1e}; "
          f"{len(both_fail)} fail in both codes; {len(bad)} flagged")
    for r in bad:
        print(f"  {r['case']['id']} {r['flags']}\n    turgor: {r['turgor']['cmd']}\n"
              f"    peer:   {r['peer']['cmd']}")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
