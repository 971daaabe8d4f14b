"""A peer implementation of turgor's symmetric cell on scipy.integrate.solve_bvp.

This is the script a researcher would write today (docs/model.md §1–3, the same closure as
turgor): 8 states (x, z, θ, m for the top and bottom half walls on s ∈ [0, 1]), 3 unknown
parameters (w, φ, t), natural continuation in pressure from the flaccid arcs (each solution
seeds the next), and B̂_eff by a central finite difference in the moment. Units L = Y = 1.

    python bench/peer/peer.py solve  THETA P      → JSON of one state (from the flaccid state)
    python bench/peer/peer.py sweep               → the Fig. 3 sweep (5 Θ × 61 𝒫), timed
    python bench/peer/peer.py moment THETA P MU   → JSON of one state under the moment μ̂ = MU
                                                    (continuation in 𝒫, then in μ̂, 20 steps)

Optional flags (anywhere after the command; without them every command behaves and prints
exactly as above), for bench/peer/cell_census.py; --aspect, --bending and --extra apply to
`solve` and `moment`:

    --aspect A        𝒜 = L_L/L (default 0.5)
    --bending B       ℬ = B/(Y L²) (default 1e-4; overrides `solve`'s optional 4th argument)
    --tol T           solve_bvp's tol (default TOL = 1e-6)
    --max-nodes N     solve_bvp's max_nodes (default MAX_NODES = 200000)
    --mu-fd H         the finite-difference moment μ̂ of B̂_eff (default MU_HAT = 1e-6)
    --richardson      B̂_eff from central differences at μ̂ = ±H and ±2H, extrapolated
                      (Richardson: the O(H²) error removed, 4 solves instead of 2)
    --points N        the area's trapezoidal rule on N uniform points of the interpolant
                      (default POINTS = 20001; its error is ~1e-9 relative for thin walls)
    --extra           also print strain_max (max |α − 1| over both walls, on the N points
                      of the area's quadrature) and kappa_eff_hat (𝒜 · 2 sin φ / ŵ)

μ̂ is turgor's, μ/(Y L_L) = μ/(Y 𝒜 L): the moment in the equations (units L = Y = 1) is
μ = 𝒜 μ̂.
"""

import json
import math
import sys
import time

import numpy as np
from scipy.integrate import solve_bvp

TOL = 1e-6          # solve_bvp's relative residual tolerance
MAX_NODES = 200_000
MU_HAT = 1e-6       # finite-difference moment for B̂_eff


class Cell:
    def __init__(self, aspect, bending, theta):
        self.a, self.b, self.theta = aspect, bending, theta

    def forces(self, p, w, phi, t, mu):
        sp, cp = math.sin(phi), math.cos(phi)
        d = 2.0 * mu / t - p * w * sp
        tt = [0.5 * (p * t * cp + s * d / cp) for s in (1.0, -1.0)]
        nn = [s * p * w / 2.0 + p * t / 2.0 * sp for s in (1.0, -1.0)]
        return tt, nn

    def fun(self, p, mu):
        c = 0.5  # half wall length
        def f(s, y, params):
            w, phi, t = params
            tt, nn = self.forces(p, w, phi, t, mu)
            out = np.empty_like(y)
            for i, sigma in enumerate((1.0, -1.0)):
                x, z, th, m = y[4 * i: 4 * i + 4]
                st, ct = np.sin(th), np.cos(th)
                q = tt[i] * ct + nn[i] * st + sigma * p * (z * ct - x * st)
                g = tt[i] * st - nn[i] * ct + sigma * p * (x * ct + z * st)
                alpha = 1.0 + q
                out[4 * i] = c * alpha * ct
                out[4 * i + 1] = c * alpha * st
                out[4 * i + 2] = c * m / self.b
                out[4 * i + 3] = c * alpha * g
            return out
        return f

    def bc(self, p, mu):
        beta = math.pi / 2 - self.theta
        def g(ya, yb, params):
            w, phi, t = params
            tl = p * w / (2 * math.cos(phi)) - mu * math.tan(phi) / t
            return np.array([
                ya[0], ya[1], ya[2] - beta - phi,
                ya[4], ya[5], ya[6] + beta - phi,
                yb[2], yb[6],
                yb[0] - w / 2 - t / 2 * math.sin(phi),
                yb[4] - w / 2 + t / 2 * math.sin(phi),
                t - self.a * (1 + tl),
            ])
        return g

    def flaccid(self, nodes=21):
        s = np.linspace(0, 1, nodes)
        y = np.zeros((8, nodes))
        beta = math.pi / 2 - self.theta
        for i, sigma in enumerate((1.0, -1.0)):
            th0 = sigma * beta
            th = th0 * (1 - s)
            if abs(th0) < 1e-12:
                y[4 * i] = 0.5 * s
            else:
                y[4 * i] = 0.5 * (math.sin(th0) - np.sin(th)) / th0
                y[4 * i + 1] = 0.5 * (np.cos(th) - math.cos(th0)) / th0
            y[4 * i + 2] = th
            y[4 * i + 3] = -self.b * th0 / 0.5
        w = 2 * y[0, -1]
        return s, y, np.array([w, 0.0, self.a])

    def solve(self, p, mu, guess):
        s, y, params = guess
        sol = solve_bvp(self.fun(p, mu), self.bc(p, mu), s, y, params, tol=TOL, max_nodes=MAX_NODES)
        if sol.status != 0:
            raise RuntimeError(f"solve_bvp failed at p={p}, mu={mu}: {sol.message}")
        return sol

    def outputs(self, p, sol, mu=0.0):
        w, phi, t = sol.p
        s = np.linspace(0, 1, POINTS)
        y = sol.sol(s)
        dy = sol.sol(s, 1)
        corner = [-w / 2 - t / 2 * math.sin(phi), -w / 2 + t / 2 * math.sin(phi)]
        integrand = (corner[1] + y[4]) * dy[5] - (corner[0] + y[0]) * dy[1]
        area = 2 * (w * t * math.cos(phi) / 2 + np.trapezoid(integrand, s))
        out = {"phi": phi, "w_hat": w, "t_hat": t / self.a, "area_hat": area / self.a}
        if EXTRA:
            tt, nn = self.forces(p, w, phi, t, mu)
            strain = 0.0
            for i, sigma in enumerate((1.0, -1.0)):
                x, z, th = y[4 * i: 4 * i + 3]
                q = tt[i] * np.cos(th) + nn[i] * np.sin(th) + sigma * p * (z * np.cos(th) - x * np.sin(th))
                strain = max(strain, float(np.max(np.abs(q))))
            out["strain_max"] = strain
            out["kappa_eff_hat"] = self.a * 2 * math.sin(phi) / w
        return out

    def state(self, p, guess):
        """One state with B̂_eff by a central difference in μ̂ (μ = 𝒜 μ̂)."""
        sol = self.solve(p, 0.0, guess)
        out = self.outputs(p, sol)
        g = (sol.x, sol.y, sol.p)
        up = self.solve(p, MU_HAT * self.a, g)
        down = self.solve(p, -MU_HAT * self.a, g)
        dphi = (up.p[1] - down.p[1]) / (2 * MU_HAT)
        if RICHARDSON:
            up2 = self.solve(p, 2 * MU_HAT * self.a, g)
            down2 = self.solve(p, -2 * MU_HAT * self.a, g)
            dphi = (4 * dphi - (up2.p[1] - down2.p[1]) / (4 * MU_HAT)) / 3
        out["b_eff_hat"] = out["w_hat"] / (self.a * dphi)
        return out, g


def continue_to(cell, pressures):
    """Natural continuation from the flaccid arcs through `pressures`."""
    guess = cell.flaccid()
    rows = []
    for p in pressures:
        out, guess = cell.state(p, guess)
        out["pressure"] = p
        rows.append(out)
    return rows


EXTRA = False       # --extra: also strain_max and kappa_eff_hat
RICHARDSON = False  # --richardson: B̂_eff's difference extrapolated from steps MU_HAT, 2 MU_HAT
POINTS = 20001      # --points: the area's trapezoidal rule (and strain_max's samples) on s ∈ [0, 1]
FLAGS = {"--aspect": float, "--bending": float, "--tol": float, "--max-nodes": int,
         "--mu-fd": float, "--richardson": None, "--points": int, "--extra": None}


def take_flags(argv):
    """argv without the optional flags (module docstring), and the flags' values."""
    rest, opts, i = [], {}, 0
    while i < len(argv):
        a = argv[i]
        key, _, val = a.partition("=")
        if key in FLAGS:
            if FLAGS[key] is None:
                opts[key] = True
            else:
                if not val:
                    i += 1
                    if i >= len(argv):
                        sys.exit(f"peer.py: {key} needs a value")
                    val = argv[i]
                opts[key] = FLAGS[key](val)
        else:
            rest.append(a)
        i += 1
    return rest, opts


def main():
    global TOL, MAX_NODES, MU_HAT, EXTRA, RICHARDSON, POINTS
    sys.argv, opts = take_flags(sys.argv)
    TOL = opts.get("--tol", TOL)
    MAX_NODES = opts.get("--max-nodes", MAX_NODES)
    MU_HAT = opts.get("--mu-fd", MU_HAT)
    EXTRA = opts.get("--extra", False)
    RICHARDSON = opts.get("--richardson", False)
    POINTS = opts.get("--points", POINTS)
    aspect = opts.get("--aspect", 0.5)
    bending = opts.get("--bending", 1e-4)
    if sys.argv[1] == "solve":
        theta, p = float(sys.argv[2]), float(sys.argv[3])
        if "--bending" not in opts and len(sys.argv) > 4:
            bending = float(sys.argv[4])
        cell = Cell(aspect, bending, theta)
        # Continuation from 1e-6 in ~10 log steps per decade, as a user script would.
        steps = [0.0] if p == 0 else list(np.logspace(-6, math.log10(p), max(2, int(10 * (math.log10(p) + 6)) + 1)))
        t0 = time.perf_counter()
        guess = cell.flaccid()
        for q in steps[:-1]:
            guess = (lambda s: (s.x, s.y, s.p))(cell.solve(q, 0.0, guess))
        out, _ = cell.state(steps[-1], guess)
        out["seconds"] = time.perf_counter() - t0
        print(json.dumps(out))
    elif sys.argv[1] == "sweep":
        thetas = [math.pi / 2, 3 * math.pi / 8, math.pi / 4, math.pi / 8, 0.0]
        pressures = list(np.logspace(-6, 0, 61))
        t0 = time.perf_counter()
        rows = {str(th): continue_to(Cell(0.5, 1e-4, th), pressures) for th in thetas}
        print(json.dumps({"seconds": time.perf_counter() - t0, "rows": rows}))
    elif sys.argv[1] == "moment":
        theta, p, mu_hat = (float(v) for v in sys.argv[2:5])
        cell = Cell(aspect, bending, theta)
        guess = cell.flaccid()
        for q in np.logspace(-6, math.log10(p), 40):
            guess = (lambda s: (s.x, s.y, s.p))(cell.solve(q, 0.0, guess))
        for m in np.linspace(0.0, mu_hat * cell.a, 21)[1:]:
            sol = cell.solve(p, m, guess)
            guess = (sol.x, sol.y, sol.p)
        print(json.dumps(cell.outputs(p, sol, mu_hat * cell.a)))
    elif sys.argv[1] == "step":
        cell = Cell(0.5, 1e-4, math.pi / 4)
        p0, p1 = 10 ** -1.1, 0.1
        guess = cell.flaccid()
        for q in np.logspace(-6, -1.1, 50):
            guess = (lambda s: (s.x, s.y, s.p))(cell.solve(q, 0.0, guess))
        t0 = time.perf_counter()
        reps = 5
        for _ in range(reps):
            cell.solve(p1, 0.0, guess)
        print(json.dumps({"seconds": (time.perf_counter() - t0) / reps}))


if __name__ == "__main__":
    main()
