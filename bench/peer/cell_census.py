#!/usr/bin/env python3
"""A correctness census of turgor's single cell (`turgor solve`) against the scipy peer.

Draws random symmetric cells (top and bottom walls alike, the paper's closure; fixed seed):
𝒜 = L_L/L uniform in [0.3, 1], ℬ log-uniform in [1e-6, 1e-3] (`--bending`), Θ uniform in
[0.3, π/2], 𝒫 log-uniform in [1e-4, 0.5] (`--pressure`), and on every other case a moment μ̂
(turgor's μ/(Y L_L), which is also the peer's MU) of random sign and magnitude log-uniform in
[1e-4, 5e-3] (`--moment`; the largest are past the fold of the softest cells). Each case is
solved by

* turgor: `turgor solve --aspect … --bending … --theta … --pressure … --moment=… --format json
  --error-tol 1e-10` (the 6th-order outputs and their error estimate), and
* the peer, bench/peer/peer.py (scipy solve_bvp, its own natural continuation from the flaccid
  arcs): `peer.py solve THETA P` at μ̂ = 0, `peer.py moment THETA P MU` otherwise, with
  `--aspect --bending --tol 1e-8 --extra --richardson --points 200001` (B̂_eff by a central
  difference in μ̂ at ±1e-6 and ±2e-6, Richardson-extrapolated; the area's trapezoidal rule on
  200001 points; strain_max = max |α − 1| on the same points; κ̂_eff = 𝒜 · 2 sin φ / ŵ).

Compared are the outputs both give: φ, ŵ, t̂, Â, ε_max, κ̂_eff and, at μ̂ = 0, B̂_eff, by
their relative difference |t − p| / max(|t|, |p|) (at μ̂ = 0 φ and κ̂_eff vanish by symmetry,
turgor's exactly: there their difference is absolute). A case disagrees when the largest
exceeds max(`--threshold`, 100 × turgor's error_estimate), default threshold 1e-8, set from
the peer's own accuracy: against its tol-1e-10 run (`--check-peer`, 93 cases of seed 1) the
peer at tol 1e-8 is within ~1e-8 on φ, ŵ, t̂, Â, ε_max, κ̂_eff, but up to 5.7e-7 off on B̂_eff
of soft cells (small 𝒫 and ℬ); its difference quotient is noisy at the 1e-8 level at any tol
(3e-8 at tol 1e-10 on 4 of 50 cells, where other steps --mu-fd agree with turgor to 1e-11),
and its 200001-point area is ~5e-10 off on thin-walled turgid cells. So every case above the
threshold is judged again against the peer at tol 1e-10 and counts as agreeing
(AGREE_WITH_PEER_REF) if turgor is within the threshold of that; the summary also counts the
cases above 1e-7 and 1e-6. Failures are classified: turgor only (the important one), the
peer only, both. For every case above the threshold and every failure the census also runs,
to tell which code is right: the peer at tol 1e-10 (as a reference), turgor at `--tol 1e-6
--error-tol 1e-12`, and for failures under a moment `turgor solve --fold-moment` at μ̂ = 0
(the symmetric cell's branch folds at ±μ̂_fold, so |μ̂| beyond it has no equilibrium on the
natural branch), the μ̂ of the peer's failed step (its 20 moment steps bracket its fold), and,
past the fold, both codes at 0.99 × μ̂_fold (the peer at both tolerances), where the response
is most sensitive.

    target/bench-venv/bin/python bench/peer/cell_census.py                 # 60 cases, seed 1
    target/bench-venv/bin/python bench/peer/cell_census.py --cases 100 --check-peer 100
    target/bench-venv/bin/python bench/peer/cell_census.py --cases 10 --seed 2

Runs one process at a time, the peer single-threaded (OMP/OPENBLAS threads 1) with a timeout.
Writes OUT/results.jsonl (one record per case: the case, both command lines, both outputs,
the comparison, flags, follow-ups) and prints a summary; exits 1 if any case disagrees or
fails in turgor only.
"""

import argparse
import hashlib
import json
import math
import os
import random
import re
import shlex
import subprocess
import sys
import time

ROOT = os.path.normpath(os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", ".."))
PEER = os.path.join(ROOT, "bench", "peer", "peer.py")
ENV = dict(os.environ, OMP_NUM_THREADS="1", OPENBLAS_NUM_THREADS="1", MKL_NUM_THREADS="1")
PEER_TOL = 1e-8
PEER_REF_TOL = 1e-10   # the follow-ups' and --check-peer's reference
PEER_FLAGS = ["--extra", "--richardson", "--points", "200001"]
TURGOR_ERROR_TOL = "1e-10"
TURGOR_TIGHT = ["--tol", "1e-6"]   # with --error-tol 1e-12: the follow-ups' turgor
KEYS = ["phi", "w_hat", "t_hat", "area_hat", "strain_max", "kappa_eff_hat", "b_eff_hat"]
ZERO_AT_MU0 = ("phi", "kappa_eff_hat")  # zero by symmetry at μ̂ = 0: compared absolutely
INPUTS = {"aspect": "aspect", "bending": "bending", "theta": "theta", "pressure": "P",
          "moment": "mu"}
TURGOR = PY = None  # set by main()
TIMEOUT = 120.0


def run(cmd, timeout):
    """Run one command (retrying while the turgor binary is being replaced); its record and
    parsed JSON output (None unless it exited 0 with JSON)."""
    for attempt in range(10):
        t0 = time.perf_counter()
        try:
            p = subprocess.run(cmd, capture_output=True, text=True, env=ENV, timeout=timeout)
            rc, so, se = p.returncode, p.stdout, p.stderr
        except subprocess.TimeoutExpired:
            rc, so, se = "timeout", "", f"timeout after {timeout} s"
        except OSError as e:  # the binary absent or busy while someone rebuilds it
            if attempt < 9:
                time.sleep(5)
                continue
            rc, so, se = "oserror", "", str(e)
        break
    rec = {"rc": rc, "seconds": round(time.perf_counter() - t0, 3),
           "stderr": se.strip()[-3000:], "cmd": " ".join(shlex.quote(x) for x in cmd)}
    if cmd[0] == TURGOR:
        st = os.stat(TURGOR)
        rec["binary_mtime"] = st.st_mtime
    out = None
    if rc == 0:
        try:
            out = json.loads(so)
        except ValueError as e:
            rec["parse_error"] = str(e)
    rec["ok"] = out is not None
    if out is not None:
        rec["out"] = out
    return rec, out


def turgor_cmd(c, extra=(), error_tol=TURGOR_ERROR_TOL):
    return [TURGOR, "solve", "--aspect", repr(c["aspect"]), "--bending", repr(c["bending"]),
            "--theta", repr(c["theta"]), "--pressure", repr(c["P"]),
            f"--moment={c['mu']!r}", "--format", "json", "--error-tol", error_tol] + list(extra)


def peer_cmd(c, tol):
    if c["mu"] == 0:
        head = [PY, PEER, "solve", repr(c["theta"]), repr(c["P"])]
    else:
        head = [PY, PEER, "moment", repr(c["theta"]), repr(c["P"]), repr(c["mu"])]
    return head + ["--aspect", repr(c["aspect"]), "--bending", repr(c["bending"]),
                   "--tol", repr(tol)] + PEER_FLAGS


def compare(t, p, mu):
    """Relative differences of the shared outputs (absolute for φ and κ̂_eff at μ̂ = 0, which
    vanish by symmetry); the worst and all of them."""
    diffs = {}
    for k in KEYS:
        if k not in t or k not in p:
            continue
        a, b = float(t[k]), float(p[k])
        if not (math.isfinite(a) and math.isfinite(b)):
            diffs[k] = float("inf")
            continue
        den = 1.0 if (mu == 0 and k in ZERO_AT_MU0) else max(abs(a), abs(b))
        diffs[k] = abs(a - b) / den if den > 0 else 0.0
    worst = max(diffs, key=diffs.get) if diffs else None
    return {"max_rel": diffs[worst] if worst else float("nan"), "key": worst,
            "turgor": t.get(worst), "peer": p.get(worst), "rel": diffs}


def input_echo(t, c):
    """turgor's echo of the inputs, relative to what was asked (a sanity check)."""
    bad = []
    for k, ck in INPUTS.items():
        if k in t and abs(t[k] - c[ck]) > 1e-12 * max(abs(c[ck]), 1e-300) + 1e-300:
            bad.append(f"{k} {t[k]!r} != {c[ck]!r}")
    return bad


def loguni(rng, lo, hi):
    return math.exp(rng.uniform(math.log(lo), math.log(hi)))


def draw(rng, i, box):
    c = {"id": f"cell{i:03d}",
         "aspect": round(rng.uniform(0.3, 1.0), 6),
         "bending": float(f"{loguni(rng, *box['bending']):.6g}"),
         "theta": round(rng.uniform(0.3, math.pi / 2), 6),
         "P": float(f"{loguni(rng, *box['pressure']):.6g}"),
         "mu": 0.0}
    sign = rng.choice([1.0, -1.0])
    mag = float(f"{loguni(rng, *box['moment']):.6g}")
    if i % 2 == 1:
        c["mu"] = sign * mag
    return c


def peer_failed_at(rec, c):
    """μ̂ of the peer's failed solve (its continuation's step), from its error message."""
    m = re.findall(r"failed at p=([-+.\deE]+), mu=([-+.\deE]+):", rec["stderr"])
    return float(m[-1][1]) / c["aspect"] if m else None


def follow_up(c, rec, ref=None):
    """Which code is right: the peer at PEER_REF_TOL (`ref`, that run if already made), turgor
    at tighter tolerances, and for failures under a moment the cell's fold moment and both
    codes at 0.99 × the fold moment."""
    fu = {}
    prec, pout = ref or run(peer_cmd(c, PEER_REF_TOL), 3 * TIMEOUT)
    fu["peer_ref"] = prec
    trec, tout = run(turgor_cmd(c, TURGOR_TIGHT, "1e-12"), TIMEOUT)
    fu["turgor_tight"] = trec
    t0, p0, mu = rec["turgor"].get("out"), rec["peer"].get("out"), c["mu"]
    if pout is not None:
        if t0 is not None:
            fu["turgor_vs_peer_ref"] = compare(t0, pout, mu)
        if p0 is not None:
            fu["peer_vs_peer_ref"] = compare(p0, pout, mu)
        if tout is not None:
            fu["turgor_tight_vs_peer_ref"] = compare(tout, pout, mu)
    if tout is not None and t0 is not None:
        fu["turgor_vs_turgor_tight"] = compare(t0, tout, mu)
    if (not rec["turgor"]["ok"] or not rec["peer"]["ok"]) and c["mu"] != 0:
        fc = dict(c, mu=0.0)
        frec, fout = run(turgor_cmd(fc, ["--fold-moment"]), TIMEOUT)
        fold = (fout or {}).get("fold_moment_hat")
        fu["fold"] = {"cmd": frec["cmd"], "ok": frec["ok"], "stderr": frec["stderr"][-500:],
                      "fold_moment_hat": fold,
                      "fold_moment_note": (fout or {}).get("fold_moment_note")}
        for name, r in (("turgor", rec["turgor"]), ("peer", rec["peer"]),
                        ("peer_ref", fu["peer_ref"])):
            if not r["ok"]:
                # the peer's moment steps are μ̂/20 apart: it failed between that and one less
                fu[f"{name}_failed_at_mu_hat"] = peer_failed_at(r, c) if name != "turgor" else None
        if fold and abs(c["mu"]) > fold:
            near = dict(c, mu=math.copysign(float(f"{0.99 * fold:.9g}"), c["mu"]))
            ntrec, ntout = run(turgor_cmd(near), TIMEOUT)
            nprec, npout = run(peer_cmd(near, PEER_TOL), TIMEOUT)
            nrrec, nrout = run(peer_cmd(near, PEER_REF_TOL), 3 * TIMEOUT)
            fu["near_fold"] = nf = {"mu": near["mu"], "turgor": ntrec, "peer": nprec,
                                    "peer_ref": nrrec}
            if ntout is not None and npout is not None:
                nf["compare"] = compare(ntout, npout, near["mu"])
            if ntout is not None and nrout is not None:
                nf["compare_ref"] = compare(ntout, nrout, near["mu"])
    return fu


def one_case(c, threshold, check_peer):
    trec, tout = run(turgor_cmd(c), TIMEOUT)
    prec, pout = run(peer_cmd(c, PEER_TOL), TIMEOUT)
    rec = {"case": c, "turgor": trec, "peer": prec, "flags": []}
    if tout is not None:
        rec["error_estimate"] = tout.get("error_estimate")
        echo = input_echo(tout, c)
        if echo:
            rec["input_echo"] = echo
    if not trec["ok"]:
        crash = "panicked" in trec["stderr"] or (isinstance(trec["rc"], int) and trec["rc"] < 0)
        if crash:
            rec["flags"].append("TURGOR_CRASH")
        rec["flags"].append("TURGOR_FAIL_PEER_OK" if prec["ok"] else "BOTH_FAIL")
    elif not prec["ok"]:
        rec["flags"].append("PEER_FAIL_TURGOR_OK")
    ref = None
    if check_peer and pout is not None:
        ref = rrec, rout = run(peer_cmd(c, PEER_REF_TOL), 3 * TIMEOUT)
        rec["peer_check"] = {"peer_ref": rrec}
        if rout is not None:
            rec["peer_check"]["peer_vs_peer_ref"] = compare(pout, rout, c["mu"])
            if tout is not None:
                rec["peer_check"]["turgor_vs_peer_ref"] = compare(tout, rout, c["mu"])
    if tout is not None and pout is not None:
        cmp = compare(tout, pout, c["mu"])
        cmp["threshold"] = max(threshold, 100 * (rec["error_estimate"] or 0.0))
        rec["compare"] = cmp
        if not cmp["max_rel"] <= cmp["threshold"]:
            rec["flags"].append("DISAGREE")
    if rec["flags"]:
        rec["follow_up"] = fu = follow_up(c, rec, ref)
        ref = fu.get("turgor_vs_peer_ref")
        if "DISAGREE" in rec["flags"] and ref and ref["max_rel"] <= rec["compare"]["threshold"]:
            # the peer at tol 1e-8 was the one off: turgor agrees with its tol-1e-10 run
            rec["flags"].remove("DISAGREE")
            rec["flags"].append("AGREE_WITH_PEER_REF")
    return rec


def fmt_out(o):
    if not o:
        return "-"
    return " ".join(f"{k}={o[k]:.12g}" for k in KEYS + ["error_estimate"] if k in o)


def main():
    global TURGOR, PY, TIMEOUT
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cases", type=int, default=60)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--bending", type=float, nargs=2, default=[1e-6, 1e-3], metavar=("LO", "HI"),
                    help="the range of ℬ, log-uniform (default 1e-6 1e-3)")
    ap.add_argument("--pressure", type=float, nargs=2, default=[1e-4, 0.5],
                    metavar=("LO", "HI"), help="the range of 𝒫, log-uniform (default 1e-4 0.5)")
    ap.add_argument("--moment", type=float, nargs=2, default=[1e-4, 5e-3], metavar=("LO", "HI"),
                    help="the range of |μ̂| on every other case, log-uniform, random sign "
                         "(default 1e-4 5e-3)")
    ap.add_argument("--threshold", type=float, default=1e-8,
                    help="a case disagrees above max(THRESHOLD, 100 × turgor's estimate) "
                         "(default 1e-8)")
    ap.add_argument("--check-peer", type=int, default=0, metavar="K",
                    help="on the first K cases also run the peer at tol 1e-10 and report its "
                         "own error at tol 1e-8 (default 0)")
    ap.add_argument("--timeout", type=float, default=120.0,
                    help="seconds per run (the peer's reference runs get 3×; default 120)")
    ap.add_argument("--turgor", default=os.path.join(ROOT, "target", "release", "turgor"))
    ap.add_argument("--python", default=sys.executable, help="python with scipy, for the peer")
    ap.add_argument("--out", default=os.path.join(ROOT, "target", "cell-census"))
    a = ap.parse_args()
    for name in ("bending", "pressure", "moment"):
        lo, hi = getattr(a, name)
        if not 0 < lo <= hi:
            ap.error(f"--{name} {lo} {hi}: need 0 < LO <= HI")
    TURGOR, PY, TIMEOUT = a.turgor, a.python, a.timeout
    os.makedirs(a.out, exist_ok=True)
    rng = random.Random(a.seed)
    box = {"bending": a.bending, "pressure": a.pressure, "moment": a.moment}
    cases = [draw(rng, i, box) for i in range(a.cases)]
    recs = []
    with open(os.path.join(a.out, "results.jsonl"), "w") as f:
        for i, c in enumerate(cases):
            r = one_case(c, a.threshold, i < a.check_peer)
            recs.append(r)
            f.write(json.dumps(r) + "\n")
            f.flush()
            cm = r.get("compare", {})
            print(f"{c['id']}: A={c['aspect']} B={c['bending']:.3g} Θ={c['theta']} "
                  f"P={c['P']:.3g} μ̂={c['mu']:.3g}  max rel {cm.get('max_rel', float('nan')):.1e}"
                  f" ({cm.get('key')}) est {r.get('error_estimate') or float('nan'):.1e}  "
                  f"t {r['turgor']['seconds']:.2f}s p {r['peer']['seconds']:.1f}s "
                  f"{' '.join(r['flags'])}", file=sys.stderr, flush=True)
    count = lambda flag: [r for r in recs if flag in r["flags"]]
    with open(TURGOR, "rb") as fb:
        sha = hashlib.sha256(fb.read()).hexdigest()[:16]
    mtimes = sorted({r["turgor"].get("binary_mtime") for r in recs} - {None})
    print(f"turgor {TURGOR} (sha256 {sha}…, mtime {time.ctime(os.stat(TURGOR).st_mtime)}"
          f"{'; REPLACED during the run: ' + str(len(mtimes)) + ' versions' if len(mtimes) > 1 else ''})")
    compared = [r for r in recs if "compare" in r]
    agree = [r for r in compared if "DISAGREE" not in r["flags"]]
    # against the peer at tol 1e-10 where that was run (cases above the threshold), else 1e-8
    final = lambda r: r.get("follow_up", {}).get("turgor_vs_peer_ref", r["compare"])
    worst = max(agree, key=lambda r: final(r)["max_rel"], default=None)
    print(f"{len(recs)} cases ({sum(1 for c in cases if c['mu'])} under a moment); threshold "
          f"max({a.threshold:g}, 100 × estimate); peer tol {PEER_TOL:g}")
    print(f"  agree {len(agree)}, disagree {len(count('DISAGREE'))}, turgor-only fail "
          f"{len(count('TURGOR_FAIL_PEER_OK'))}, peer-only fail "
          f"{len(count('PEER_FAIL_TURGOR_OK'))}, both fail {len(count('BOTH_FAIL'))}, "
          f"turgor crashes {len(count('TURGOR_CRASH'))}")
    print(f"  of the agreeing, {len(count('AGREE_WITH_PEER_REF'))} only with the peer at tol "
          f"{PEER_REF_TOL:g} (its tol-{PEER_TOL:g} run off by more than the threshold)")
    print(f"  final differences above 1e-6: "
          f"{sum(1 for r in compared if final(r)['max_rel'] > 1e-6)}, above 1e-7: "
          f"{sum(1 for r in compared if final(r)['max_rel'] > 1e-7)} (of {len(compared)})")
    if worst:
        w = final(worst)
        print(f"  worst agreeing: {worst['case']['id']} {w['max_rel']:.2e} on {w['key']} "
              f"(turgor {w['turgor']!r}, peer {w['peer']!r}, estimate "
              f"{worst.get('error_estimate')!r})")
        for k in KEYS:
            v = [final(r)["rel"][k] for r in agree if k in final(r)["rel"]]
            if v:
                print(f"    {k:14s} max {max(v):.2e} over {len(v)}")
    checks = [r["peer_check"]["peer_vs_peer_ref"] for r in recs
              if "peer_vs_peer_ref" in r.get("peer_check", {})]
    if checks:
        m = max(checks, key=lambda x: x["max_rel"])
        print(f"  the peer's own error (tol {PEER_TOL:g} vs {PEER_REF_TOL:g}) on {len(checks)} "
              f"cases: max {m['max_rel']:.2e} on {m['key']}")
        tr = [r for r in recs if "turgor_vs_peer_ref" in r.get("peer_check", {})]
        m = max(tr, key=lambda r: r["peer_check"]["turgor_vs_peer_ref"]["max_rel"])
        mc = m["peer_check"]["turgor_vs_peer_ref"]
        print(f"  turgor against the peer at tol {PEER_REF_TOL:g} on {len(tr)} cases: max "
              f"{mc['max_rel']:.2e} on {mc['key']} ({m['case']['id']}, estimate "
              f"{m.get('error_estimate')!r})")
        for k in KEYS:
            v = [r["peer_check"]["turgor_vs_peer_ref"]["rel"][k] for r in tr
                 if k in r["peer_check"]["turgor_vs_peer_ref"]["rel"]]
            if v:
                print(f"    {k:14s} max {max(v):.2e} over {len(v)}")
    echo = [r for r in recs if r.get("input_echo")]
    for r in echo:
        print(f"  {r['case']['id']} input echo: {r['input_echo']}")
    for r in recs:
        if not r["flags"]:
            continue
        print(f"  {r['case']['id']} {r['flags']}\n    turgor: {r['turgor']['cmd']}\n"
              f"      {fmt_out(r['turgor'].get('out')) if r['turgor']['ok'] else r['turgor']['stderr'][-400:]}\n"
              f"    peer:   {r['peer']['cmd']}\n"
              f"      {fmt_out(r['peer'].get('out')) if r['peer']['ok'] else r['peer']['stderr'][-400:]}")
        fu = r.get("follow_up", {})
        for k in ("turgor_vs_peer_ref", "peer_vs_peer_ref", "turgor_tight_vs_peer_ref",
                  "turgor_vs_turgor_tight"):
            if k in fu:
                print(f"    {k}: {fu[k]['max_rel']:.2e} on {fu[k]['key']}")
        for k in ("peer_ref", "turgor_tight"):
            if k in fu and not fu[k]["ok"]:
                print(f"    {k} failed: {fu[k]['stderr'][-300:]}")
        if "fold" in fu:
            print(f"    fold moment at μ̂ = 0: {fu['fold']['fold_moment_hat']!r} "
                  f"{fu['fold']['fold_moment_note'] or ''}")
        for k in ("peer_failed_at_mu_hat", "peer_ref_failed_at_mu_hat"):
            if fu.get(k) is not None:
                print(f"    {k}: {fu[k]:.6e} (its previous step {fu[k] - r['case']['mu'] / 20:.6e})")
        if "near_fold" in fu:
            nf = fu["near_fold"]
            ok = (f"turgor ok {nf['turgor']['ok']}, peer ok {nf['peer']['ok']}, "
                  f"peer at tol {PEER_REF_TOL:g} ok {nf['peer_ref']['ok']}")
            for k, tol in (("compare", PEER_TOL), ("compare_ref", PEER_REF_TOL)):
                if k in nf:
                    ok += f"; against the peer at tol {tol:g} {nf[k]['max_rel']:.2e} on {nf[k]['key']}"
            print(f"    at μ̂ = {nf['mu']!r} (0.99 × fold): {ok}")
    bad = count("DISAGREE") + count("TURGOR_FAIL_PEER_OK") + count("TURGOR_CRASH")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
