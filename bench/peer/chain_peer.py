"""An independent peer of turgor's chains of N cells on scipy.integrate.solve_bvp.

The model is docs/model.md §8: a row of N cells along x, lateral walls
i = 0…N (straight, rigid in bending, extensible), two extensible Kirchhoff surface walls per cell
written with their internal force n = (n_x, n_z) and moment m as states, every junction a free
body in force and moment equilibrium, wall 0 clamped (c_0 = 0, φ_0 = 0), an end couple M (and
optionally a force) at wall N, gravity through the cells' hydrostatic contents.

It is written as ONE stacked first-order system for solve_bvp, the way a researcher would write
it today:

* the 2N surface walls are mapped to a common s ∈ [0, 1] (S = s L), 6 states each
  (x, z, θ, n_x, n_z, m): 12N states on one mesh;
* the lateral-wall unknowns are solve_bvp's unknown parameters
  p = [t_0, R_x, R_z, C, (c_x, c_z, φ, t)_1, …, (c_x, c_z, φ, t)_N] (4N + 4);
* the boundary conditions are each rod's clamp conditions (6 per rod) and each lateral wall's
  force and moment balance and Hooke law (4 per wall): 12N + 4N + 4 = n + k.

Dimensionless: lengths over L̄ (mean surface-wall length), forces over Ȳ (mean surface-wall
stretching modulus): 𝒫 = p L̄/Ȳ, μ̂ = M/(Ȳ L_L), 𝒢 = ρ_c g L̄²/Ȳ.

Start: the stress-free flaccid chain (each cell the flaccid periodic cell's circular arcs,
rigidly placed, each rotated by the flaccid Δ = 2φ₀ of the previous ones), then natural
continuation in pressure (log steps, each solution seeding the next, a failed step halved), then
in the couple, then in gravity. The analytic Jacobian of the ODE is supplied; the Jacobian of the
boundary conditions is by forward differences in one vectorised call.

    python chain_peer.py --cells 4 --aspect 0.5 --bending 1e-4 --theta 0.785 --pressure 0.1 \
        --moment 0 --gravity 0 --shared-walls single --natural flaccid --tol 1e-8 \
        [--asym R_E=2,R_L=1.2] [--actuator E_Pa pressure_Pa] [--time]
    python chain_peer.py --selftest          # the self-checks (a)–(d) and more
    python chain_peer.py --selftest --quick  # the same without the tol 1e-10 solves and (g)
    python chain_peer.py --reference         # the reference numbers (JSON lines)
    python chain_peer.py --timings           # wall times of the device and symmetric chains

The JSON keys are docs/model.md §8.5's: cells (w_hat, area_hat, kappa_hat, strain_max), walls (x_hat,
z_hat, phi, t_hat), rotation, tip_x_hat, tip_z_hat, area_hat, reaction (force_x_hat, force_z_hat,
couple_hat), mean_kappa_hat; for the actuator (a chain in physical units) also, as issue 16's
config chains, per cell w (m), area (m²), kappa (1/m) and mean_kappa (1/m).
"""

import argparse
import json
import math
import re
import time

import numpy as np
from scipy.integrate import solve_bvp
from scipy.optimize import brentq

PI = math.pi
MAX_NODES = 20_000


# --------------------------------------------------------------------------------------------
# Walls and cells (dimensionless: L̄ = 1, Ȳ = 1)
# --------------------------------------------------------------------------------------------

class Wall:
    """A surface wall: reference length L, stretching modulus Y, bending modulus B, clamp
    angle Θ (exterior angle to the lateral wall)."""

    def __init__(self, L, Y, B, Theta):
        self.L, self.Y, self.B, self.Theta = float(L), float(Y), float(B), float(Theta)


class CellSpec:
    """One cell: top and bottom surface walls, relaxed lateral length L_L and the end walls'
    stretching modulus Y_L."""

    def __init__(self, top, bottom, L_L, Y_L):
        self.top, self.bottom, self.L_L, self.Y_L = top, bottom, float(L_L), float(Y_L)

    # The flaccid periodic cell (docs/model.md §3.3, §6): circular arcs from θ_σ(0) to −θ_σ(0),
    # θ_σ(0) = σ(π/2 − Θ_σ) + φ₀, t = L_L, and the corners' geometry
    #   L₊ sinc θ₊(0) = w + L_L sin φ₀,   L₋ sinc θ₋(0) = w − L_L sin φ₀.
    def flaccid(self):
        tp, bt, LL = self.top, self.bottom, self.L_L

        def th0(phi):
            return (PI / 2 - tp.Theta) + phi, -(PI / 2 - bt.Theta) + phi

        def f(phi):
            a, b = th0(phi)
            return LL * math.sin(phi) - 0.5 * (tp.L * sinc(a) - bt.L * sinc(b))

        if abs(f(0.0)) < 1e-15:
            phi0 = 0.0
        else:
            # the root nearest 0: widen a bracket symmetrically
            lo, hi, d = 0.0, 0.0, 0.05
            while True:
                lo, hi = -d, d
                if f(lo) * f(0.0) <= 0:
                    phi0 = brentq(f, lo, 0.0, xtol=1e-15, rtol=1e-15)
                    break
                if f(hi) * f(0.0) <= 0:
                    phi0 = brentq(f, 0.0, hi, xtol=1e-15, rtol=1e-15)
                    break
                d += 0.05
                if d > 1.5:
                    raise RuntimeError("no flaccid cell")
        a, b = th0(phi0)
        w0 = 0.5 * (tp.L * sinc(a) + bt.L * sinc(b))
        # natural curvatures of the flaccid arcs, per reference length
        kap = (-a / (tp.L / 2), -b / (bt.L / 2))
        return phi0, w0, (a, b), kap


def sinc(a):
    return 1.0 if abs(a) < 1e-300 else math.sin(a) / a


def arc(theta0, kappa, L, s):
    """Arc from the origin with θ(0) = θ0, θ' = κ, over S = sL: (x, z, θ)."""
    S = L * s
    th = theta0 + kappa * S
    if abs(kappa) * L < 1e-12:
        return S * math.cos(theta0), S * math.sin(theta0), th
    return (np.sin(th) - math.sin(theta0)) / kappa, -(np.cos(th) - math.cos(theta0)) / kappa, th


def symmetric_cell(aspect, bending, theta, asym=None):
    """The symmetric cell (𝒜, ℬ, Θ) with L = Y = Y_L = 1, B = ℬ, L_L = 𝒜; optionally with the
    paper's §III asymmetries, keeping the averages of the Fig. 5 caption (as turgor's
    paper::asymmetric_cell does for one asymmetry): L₊ = 2/(1 + R_L), L₋ = R_L L₊;
    h₋ = R_h h₊ with (ℬ₊ + ℬ₋)/2 = ℬ, ℬ± = h±²/(12 L±²); Y₋ = R_E R_h Y₊, (Y₊ + Y₋)/2 = 1;
    B± = Y± h±²/12; Θ₊ = 2Θ/(1 + R_Θ), Θ₋ = R_Θ Θ₊; Y_L = 1, L_L = 𝒜."""
    r = {"R_E": 1.0, "R_h": 1.0, "R_L": 1.0, "R_Theta": 1.0}
    if asym:
        r.update(asym)
    lp = 2.0 / (1.0 + r["R_L"])
    lm = r["R_L"] * lp
    hp = math.sqrt(24.0 * bending / (1.0 / lp ** 2 + r["R_h"] ** 2 / lm ** 2))
    hm = r["R_h"] * hp
    yp = 2.0 / (1.0 + r["R_E"] * r["R_h"])
    ym = r["R_E"] * r["R_h"] * yp
    tp = 2.0 * theta / (1.0 + r["R_Theta"])
    tm = r["R_Theta"] * tp
    top = Wall(lp, yp, yp * hp ** 2 / 12.0, tp)
    bottom = Wall(lm, ym, ym * hm ** 2 / 12.0, tm)
    return CellSpec(top, bottom, aspect, 1.0)


ACTUATOR = {"L_L": 10e-3, "L": 20e-3, "h": 1e-3, "Theta_top": 0.0, "Theta_bottom": PI / 2}


def actuator_cell():
    """The §V device's cell: L_L = 10 mm, L± = 20 mm, h = 1 mm for all walls, one E,
    Θ₊ = 0, Θ₋ = π/2. Dimensionless (L̄ = 20 mm, Ȳ = E h): L± = 1, Y = Y_L = 1,
    B = h²/(12 L̄²), L_L = 1/2. E only enters through 𝒫 = p L̄/(E h)."""
    Lbar, h = ACTUATOR["L"], ACTUATOR["h"]
    B = h ** 2 / (12.0 * Lbar ** 2)
    top = Wall(1.0, 1.0, B, ACTUATOR["Theta_top"])
    bottom = Wall(1.0, 1.0, B, ACTUATOR["Theta_bottom"])
    return CellSpec(top, bottom, ACTUATOR["L_L"] / Lbar, 1.0)


def actuator_pressure_hat(E, p):
    return p * ACTUATOR["L"] / (E * ACTUATOR["h"])


# --------------------------------------------------------------------------------------------
# The chain as one stacked solve_bvp system
# --------------------------------------------------------------------------------------------

class Chain:
    """A chain of cells (a list of CellSpec, all with the same L_L), shared walls 'double'
    (2 Y_L) or 'single' (Y_L), natural curvature 'flaccid' or 'straight'."""

    def __init__(self, cells, shared="double", natural="flaccid"):
        self.cells = list(cells)
        self.N = N = len(self.cells)
        if N < 1:
            raise ValueError("cells: N ≥ 1")
        self.L_L = self.cells[0].L_L
        if any(abs(c.L_L - self.L_L) > 0 for c in self.cells):
            raise ValueError("all lateral walls have the same relaxed length")
        if shared not in ("double", "single") or natural not in ("flaccid", "straight"):
            raise ValueError("shared walls double|single, natural flaccid|straight")
        self.shared, self.natural = shared, natural
        self.secant = True
        self._last_sol = None
        self.steps_taken = self.steps_rejected = 0
        # lateral moduli: end walls the cells' Y_L; a shared wall the sum of its two cells'
        # half-walls (double) or one wall (single: the mean of the two cells' Y_L)
        YL = np.empty(N + 1)
        YL[0], YL[N] = self.cells[0].Y_L, self.cells[-1].Y_L
        for i in range(1, N):
            a, b = self.cells[i - 1].Y_L, self.cells[i].Y_L
            YL[i] = a + b if shared == "double" else 0.5 * (a + b)
        self.YL = YL
        # per-rod constants, rod r = 2j (top of cell j) and 2j + 1 (bottom), j = 0…N−1
        R = 2 * N
        self.Lr, self.Yr, self.Br, self.Thr = (np.empty(R) for _ in range(4))
        self.sig = np.tile([1.0, -1.0], N)
        self.kap = np.zeros(R)
        self.flac = []
        for j, c in enumerate(self.cells):
            fl = c.flaccid()
            self.flac.append(fl)
            for q, wall in enumerate((c.top, c.bottom)):
                r = 2 * j + q
                self.Lr[r], self.Yr[r], self.Br[r], self.Thr[r] = wall.L, wall.Y, wall.B, wall.Theta
                if natural == "flaccid":
                    self.kap[r] = fl[3][q]
        self.n = 12 * N
        self.k = 4 * N + 4
        col = lambda a: a[:, None]
        self._L, self._Y, self._B = col(self.Lr), col(self.Yr), col(self.Br)
        self._kap, self._sig = col(self.kap), col(self.sig)

    # ---- parameters --------------------------------------------------------------------
    def walls_from_p(self, p):
        """(c_x, c_z, φ, t) of walls 0…N (arrays, with any trailing batch axes of p)."""
        N = self.N
        sh = p.shape[1:]
        cx = np.zeros((N + 1,) + sh)
        cz = np.zeros((N + 1,) + sh)
        phi = np.zeros((N + 1,) + sh)
        t = np.empty((N + 1,) + sh)
        t[0] = p[0]
        w = p[4:].reshape((N, 4) + sh)
        cx[1:], cz[1:], phi[1:], t[1:] = w[:, 0], w[:, 1], w[:, 2], w[:, 3]
        return cx, cz, phi, t

    # ---- the ODE -----------------------------------------------------------------------
    def rod_pressure(self, z, p, load):
        """Pressure on each rod's points: P_j − 𝒢 (z − z_j), z_j = (c_{j−1,z} + c_{j,z})/2."""
        P = load["P"]  # per cell, (N,)
        G = load["G"]
        Pr = np.repeat(P, 2)[:, None]
        if G == 0.0:
            return Pr + 0.0 * z
        _, cz, _, _ = self.walls_from_p(p)
        zc = 0.5 * (cz[:-1] + cz[1:])
        return Pr - G * (z - np.repeat(zc, 2)[:, None])

    def make_fun(self, load):
        N, R = self.N, 2 * self.N
        L, Y, B, kap, sig = self._L, self._Y, self._B, self._kap, self._sig
        G = load["G"]

        def fun(s, y, p):
            m_ = y.shape[1]
            Y3 = y.reshape(R, 6, m_)
            z, th, nx, nz, mm = Y3[:, 1], Y3[:, 2], Y3[:, 3], Y3[:, 4], Y3[:, 5]
            st, ct = np.sin(th), np.cos(th)
            alpha = 1.0 + (nx * ct + nz * st) / Y
            pr = self.rod_pressure(z, p, load)
            out = np.empty_like(Y3)
            La = L * alpha
            out[:, 0] = La * ct
            out[:, 1] = La * st
            out[:, 2] = L * (mm / B + kap)
            spa = sig * pr * La
            out[:, 3] = spa * st
            out[:, 4] = -spa * ct
            out[:, 5] = La * (nx * st - nz * ct)
            return out.reshape(12 * N, m_)

        def fun_jac(s, y, p):
            m_ = y.shape[1]
            Y3 = y.reshape(R, 6, m_)
            z, th, nx, nz, mm = Y3[:, 1], Y3[:, 2], Y3[:, 3], Y3[:, 4], Y3[:, 5]
            st, ct = np.sin(th), np.cos(th)
            q = nx * ct + nz * st
            g = nx * st - nz * ct
            alpha = 1.0 + q / Y
            a_th, a_nx, a_nz = -g / Y, ct / Y, st / Y
            pr = self.rod_pressure(z, p, load)
            J = np.zeros((R, 6, 6, m_))
            # x' = L α cos θ
            J[:, 0, 2] = L * (a_th * ct - alpha * st)
            J[:, 0, 3] = L * a_nx * ct
            J[:, 0, 4] = L * a_nz * ct
            # z' = L α sin θ
            J[:, 1, 2] = L * (a_th * st + alpha * ct)
            J[:, 1, 3] = L * a_nx * st
            J[:, 1, 4] = L * a_nz * st
            # θ' = L (m/B + κ)
            J[:, 2, 5] = L / B + 0.0 * mm
            # n_x' = L σ p α sin θ
            sp = L * sig * pr
            J[:, 3, 2] = sp * (a_th * st + alpha * ct)
            J[:, 3, 3] = sp * a_nx * st
            J[:, 3, 4] = sp * a_nz * st
            # n_z' = −L σ p α cos θ
            J[:, 4, 2] = -sp * (a_th * ct - alpha * st)
            J[:, 4, 3] = -sp * a_nx * ct
            J[:, 4, 4] = -sp * a_nz * ct
            if G != 0.0:
                J[:, 3, 1] = L * sig * alpha * st * (-G)
                J[:, 4, 1] = -L * sig * alpha * ct * (-G)
            # m' = L α (n_x sin θ − n_z cos θ)
            J[:, 5, 2] = L * (a_th * g + alpha * q)
            J[:, 5, 3] = L * (a_nx * g + alpha * st)
            J[:, 5, 4] = L * (a_nz * g - alpha * ct)
            dfdy = np.zeros((12 * N, 12 * N, m_))
            for r in range(R):
                dfdy[6 * r:6 * r + 6, 6 * r:6 * r + 6] = J[r]
            dfdp = np.zeros((12 * N, self.k, m_))
            if G != 0.0:
                # ∂p_rod/∂c_{j−1,z} = ∂p_rod/∂c_{j,z} = 𝒢/2 (c_0 is fixed)
                for r in range(R):
                    j = r // 2
                    La = (L[r] * sig[r] * alpha[r])
                    d_nx = La * st[r] * (G / 2)
                    d_nz = -La * ct[r] * (G / 2)
                    for wall in (j, j + 1):
                        if wall >= 1:
                            col = 4 + 4 * (wall - 1) + 1
                            dfdp[6 * r + 3, col] += d_nx
                            dfdp[6 * r + 4, col] += d_nz
            return dfdy, dfdp

        return fun, fun_jac

    # ---- boundary conditions -----------------------------------------------------------
    def bc_core(self, ya, yb, p, load):
        """Residuals (n + k, batch…): per rod its 6 clamp conditions, then per wall i = 0…N
        its force balance (x, z), CCW moment balance about c_i and Hooke law."""
        N = self.N
        sh = ya.shape[1:]
        A = ya.reshape((2 * N, 6) + sh)
        Bv = yb.reshape((2 * N, 6) + sh)
        cx, cz, phi, t = self.walls_from_p(p)
        sph, cph = np.sin(phi), np.cos(phi)
        dx, dz = -sph, cph                 # d_i = (−sin φ, cos φ); e_i = (cos φ, sin φ)
        ax, az = cx + 0.5 * t * dx, cz + 0.5 * t * dz
        bx, bz = cx - 0.5 * t * dx, cz - 0.5 * t * dz
        psi = PI / 2 + phi
        ex = lambda a: a.reshape(a.shape + (1,) * len(sh))
        Thp, Thm = ex(self.Thr[0::2]), ex(self.Thr[1::2])
        rod = np.empty((2 * N, 6) + sh)
        T, Bo = slice(0, None, 2), slice(1, None, 2)
        # top: r(0) = a_{j−1}, θ(0) = ψ_{j−1} − Θ₊; r(L) = a_j, θ(L) = ψ_j − π + Θ₊
        rod[T, 0] = A[T, 0] - ax[:-1]
        rod[T, 1] = A[T, 1] - az[:-1]
        rod[T, 2] = A[T, 2] - (psi[:-1] - Thp)
        rod[T, 3] = Bv[T, 0] - ax[1:]
        rod[T, 4] = Bv[T, 1] - az[1:]
        rod[T, 5] = Bv[T, 2] - (psi[1:] - PI + Thp)
        # bottom: r(0) = b_{j−1}, θ(0) = ψ_{j−1} − π + Θ₋; r(L) = b_j, θ(L) = ψ_j − Θ₋
        rod[Bo, 0] = A[Bo, 0] - bx[:-1]
        rod[Bo, 1] = A[Bo, 1] - bz[:-1]
        rod[Bo, 2] = A[Bo, 2] - (psi[:-1] - PI + Thm)
        rod[Bo, 3] = Bv[Bo, 0] - bx[1:]
        rod[Bo, 4] = Bv[Bo, 1] - bz[1:]
        rod[Bo, 5] = Bv[Bo, 2] - (psi[1:] - Thm)

        Fx = np.zeros((N + 1,) + sh)
        Fz = np.zeros((N + 1,) + sh)
        Mo = np.zeros((N + 1,) + sh)
        Tt = np.zeros((N + 1,) + sh)
        h = 0.5 * t
        cross_d = lambda i, nx_, nz_: dx[i] * nz_ - dz[i] * nx_   # d_i × n
        E, S = slice(1, None), slice(0, -1)   # walls where a rod ends / starts
        # rods ending at wall i (cell i, i = 1…N): force −n(L) at a_i (top) / b_i (bottom),
        # couple −m(L)
        ntx, ntz, mt = Bv[T, 3], Bv[T, 4], Bv[T, 5]
        nbx, nbz, mb = Bv[Bo, 3], Bv[Bo, 4], Bv[Bo, 5]
        Fx[E] -= ntx + nbx
        Fz[E] -= ntz + nbz
        Mo[E] += -h[E] * cross_d(E, ntx, ntz) + h[E] * cross_d(E, nbx, nbz) - mt - mb
        Tt[E] -= dx[E] * ntx + dz[E] * ntz
        # rods starting at wall i (cell i + 1, i = 0…N−1): force +n(0), couple +m(0)
        ntx, ntz, mt = A[T, 3], A[T, 4], A[T, 5]
        nbx, nbz, mb = A[Bo, 3], A[Bo, 4], A[Bo, 5]
        Fx[S] += ntx + nbx
        Fz[S] += ntz + nbz
        Mo[S] += h[S] * cross_d(S, ntx, ntz) - h[S] * cross_d(S, nbx, nbz) + mt + mb
        Tt[S] += dx[S] * ntx + dz[S] * ntz
        # fluid: the cell on the left of wall i pushes it along +e_i with t p(c_i) and the
        # couple +𝒢 t³ cos φ/12; the cell on its right along −e_i, couple −𝒢 t³ cos φ/12
        P, G = ex(np.asarray(load["P"], float)), load["G"]
        pL = P - G * 0.5 * (cz[1:] - cz[:-1])      # cell i at the height of c_i (i = 1…N)
        pR = P + G * 0.5 * (cz[1:] - cz[:-1])      # cell i + 1 at the height of c_i (i = 0…N−1)
        Fx[E] += t[E] * pL * cph[E]
        Fz[E] += t[E] * pL * sph[E]
        Mo[E] += G * t[E] ** 3 * cph[E] / 12.0
        Fx[S] -= t[S] * pR * cph[S]
        Fz[S] -= t[S] * pR * sph[S]
        Mo[S] -= G * t[S] ** 3 * cph[S] / 12.0
        # clamp reaction on wall 0, end loads on wall N
        Fx[0] += p[1]
        Fz[0] += p[2]
        Mo[0] += p[3]
        Mo[N] -= load["M"]
        Fx[N] += load.get("Fx", 0.0)
        Fz[N] += load.get("Fz", 0.0)
        hooke = t - self.L_L * (1.0 + Tt / ex(self.YL))
        junc = np.stack([Fx, Fz, Mo, hooke], axis=1)  # (N+1, 4, …)
        return np.concatenate([rod.reshape((12 * N,) + sh), junc.reshape((4 * N + 4,) + sh)])

    def make_bc(self, load):
        n = self.n

        def bc(ya, yb, p):
            return self.bc_core(ya, yb, p, load)

        def bc_jac(ya, yb, p):
            # forward differences, all 2n + k columns in one vectorised evaluation
            v = np.concatenate([ya, yb, p])
            hstep = 1.49e-8 * np.maximum(1.0, np.abs(v))
            K = v.size
            V = v[:, None] + np.concatenate([np.zeros((K, 1)), np.diag(hstep)], axis=1)
            r = self.bc_core(V[:n], V[n:2 * n], V[2 * n:], load)
            D = (r[:, 1:] - r[:, :1]) / hstep
            return D[:, :n], D[:, n:2 * n], D[:, 2 * n:]

        return bc, bc_jac

    # ---- the flaccid start -------------------------------------------------------------
    def flaccid_guess(self, nodes=21):
        """Each cell the flaccid periodic cell's arcs, rigidly placed: cell j's left wall at
        the tilt φ_{j−1} reached so far, rotated by ρ_j = φ_{j−1} − φ₀⁽ʲ⁾, the next wall at
        φ_j = φ_{j−1} − 2φ₀⁽ʲ⁾."""
        N, LL = self.N, self.L_L
        s = np.linspace(0.0, 1.0, nodes)
        y = np.zeros((12 * N, nodes))
        p = np.zeros(self.k)
        c = np.zeros(2)
        phiw = 0.0
        p[0] = LL
        for j, cell in enumerate(self.cells):
            phi0, w0, (a0, b0), kap = self.flac[j]
            rho = phiw - phi0
            Rm = np.array([[math.cos(rho), -math.sin(rho)], [math.sin(rho), math.cos(rho)]])
            left = np.array([-w0 / 2, 0.0])
            corners = {0: left + 0.5 * LL * np.array([-math.sin(phi0), math.cos(phi0)]),
                       1: left - 0.5 * LL * np.array([-math.sin(phi0), math.cos(phi0)])}
            for q, (wall, th0) in enumerate(((cell.top, a0), (cell.bottom, b0))):
                r = 2 * j + q
                x, z, th = arc(th0, kap[q], wall.L, s)
                P = corners[q][:, None] + np.vstack([x + 0 * s, z + 0 * s])
                Q = c[:, None] + Rm @ (P - left[:, None])
                y[6 * r] = Q[0]
                y[6 * r + 1] = Q[1]
                y[6 * r + 2] = th + rho
                y[6 * r + 5] = wall.B * (kap[q] - self.kap[r])   # m = B(θ' − κ)
            c = c + Rm @ np.array([w0, 0.0])
            phiw = phiw - 2 * phi0
            p[4 + 4 * j: 8 + 4 * j] = [c[0], c[1], phiw, LL]
        # the clamp couple that holds a straight-natural flaccid chain (0 if flaccid natural)
        p[3] = -(y[5, 0] + y[11, 0])
        return s, y, p

    # ---- solving -----------------------------------------------------------------------
    def max_nodes(self):
        """solve_bvp's dense n×n node blocks: keep n² m (memory of its global Jacobian and LU)
        below ~3e7."""
        return int(min(MAX_NODES, 3e7 / self.n ** 2))

    def solve_once(self, load, guess, tol, max_nodes=None):
        fun, fun_jac = self.make_fun(load)
        bc, bc_jac = self.make_bc(load)
        s, y, p = guess
        # bc_tol: the junction balances to 1e-3 tol (solve_bvp's default, tol, lets Newton
        # stop with junction residuals up to tol — visible in finite differences of outputs)
        sol = solve_bvp(fun, bc, s, y, p, fun_jac=fun_jac, bc_jac=bc_jac, tol=tol,
                        bc_tol=max(1e-3 * tol, 1e-14),
                        max_nodes=min(max_nodes or MAX_NODES, self.max_nodes()))
        ok = sol.status == 0
        if ok:
            _, _, phi, t = self.walls_from_p(sol.p)
            ok = bool(np.all(t > 0) and np.all(np.isfinite(sol.p)))
        return sol, ok

    def solve_fixed_mesh(self, load, guess, tol=1e-8):
        """Newton on the guess's mesh only (no refinement): a smooth function of the loads,
        for finite differences (status 1, "nodes exceeded", is then expected)."""
        fun, fun_jac = self.make_fun(load)
        bc, bc_jac = self.make_bc(load)
        m = len(guess[0])
        sol = solve_bvp(fun, bc, *guess, fun_jac=fun_jac, bc_jac=bc_jac, tol=tol,
                        bc_tol=1e-14, max_nodes=m)
        if sol.status not in (0, 1) or len(sol.x) != m:
            raise RuntimeError(f"fixed-mesh solve: {sol.message}")
        return sol

    def solve(self, pressure, moment=0.0, gravity=0.0, tol=1e-8, force=(0.0, 0.0),
              path_tol=None, per_decade=5, p_start=1e-3, steps=2, guess=None,
              proportional=False):
        """Flaccid chain → pressure (log steps from p_start·𝒫, per_decade a decade) → couple
        M (= μ̂ L_L, `steps` linear steps) → gravity 𝒢 → end force, all at `path_tol`
        (default max(tol, 1e-4)); with `proportional` the couple, gravity and end force
        together, as fractions τ of theirs (turgor's path): solve_bvp only ever adds nodes, so a continuation at the
        final tolerance carries every intermediate state's refinement (and the node explosions
        of poorly converged steps) to the end. Then one solve at `tol` from the last state.
        `pressure`: one 𝒫 or one per cell. A failed step is halved."""
        ptol = max(tol, 1e-4) if path_tol is None else path_tol
        P = np.broadcast_to(np.asarray(pressure, float), (self.N,)).copy()
        M = moment * self.L_L
        load = {"P": 0.0 * P, "M": 0.0, "G": 0.0, "Fx": 0.0, "Fz": 0.0}
        g = guess if guess is not None else self.flaccid_guess()
        sol, ok = self.solve_once(load, g, ptol)
        if not ok:
            raise RuntimeError(f"flaccid solve failed: {sol.message}")
        g = (sol.x, sol.y, sol.p)
        if np.max(np.abs(P)) > 0:
            lam = list(np.logspace(math.log10(p_start), 0.0,
                                   max(2, int(round(per_decade * -math.log10(p_start))) + 1)))
            g, sol = self._path(lambda l: {**load, "P": l * P}, 0.0, lam, g, ptol)
        load = {**load, "P": P}
        ramp = list(np.linspace(0, 1, steps + 1)[1:])
        final = {**load, "M": M, "G": gravity, "Fx": force[0], "Fz": force[1]}
        if proportional and any(final[k] != 0.0 for k in ("M", "G", "Fx", "Fz")):
            g, sol = self._path(lambda l: {**load, "M": l * M, "G": l * gravity,
                                           "Fx": l * force[0], "Fz": l * force[1]},
                                0.0, ramp, g, ptol)
            load = final
            M, gravity, force = 0.0, 0.0, (0.0, 0.0)  # applied: no more steps below
        if M != 0.0:
            g, sol = self._path(lambda l: {**load, "M": l * M}, 0.0, ramp, g, ptol)
        load = {**load, "M": final["M"]}
        if gravity != 0.0:
            g, sol = self._path(lambda l: {**load, "G": l * gravity}, 0.0, ramp, g, ptol)
        load = {**load, "G": final["G"]}
        if force[0] != 0.0 or force[1] != 0.0:
            g, sol = self._path(lambda l: {**load, "Fx": l * force[0], "Fz": l * force[1]},
                                0.0, ramp, g, ptol)
        load = final
        if tol < ptol:
            sol, ok = self.solve_once(load, g, tol)
            if not ok:
                raise RuntimeError(f"final solve at tol {tol} failed: {sol.message}")
        return sol, load

    def sweep(self, pressures, tol=1e-8, **kw):
        """States at increasing pressures along one continuation path (each state then solved
        at `tol` from the path's state). Returns [(sol, load)]."""
        out = []
        g = None
        prev = 0.0
        for q in pressures:
            if q == 0.0:
                sol, load = self.solve(0.0, tol=tol, **kw)
            elif g is None:
                sol, load = self.solve(q, tol=tol, **kw)
            else:
                ptol = max(tol, 1e-4)
                P = np.full(self.N, 1.0)
                base = {"P": 0.0 * P, "M": 0.0, "G": 0.0, "Fx": 0.0, "Fz": 0.0}
                lam = list(np.geomspace(prev, q, 3)[1:])
                g, sol = self._path(lambda l: {**base, "P": l * P}, prev, lam, g, ptol)
                load = {**base, "P": q * P}
                if tol < ptol:
                    sol, ok = self.solve_once(load, g, tol)
                    if not ok:
                        raise RuntimeError(f"final solve failed at {q}")
            if q > 0:
                g = self._path_state
                prev = q
            out.append((sol, load))
        return out

    def _path(self, make_load, l0, targets, g, tol, min_step=1e-4, growth=2.5):
        """Continuation through the load factors `targets`: each state seeds the next, with a
        secant predictor once two states are known (the previous state's change, scaled to
        the step, added to it on its mesh); a step that fails is halved (geometrically for
        log steps). A step too long for Newton shows as an exploding mesh (solve_bvp refines
        on an unconverged residual, tripling intervals, and never removes nodes): the growth
        of the mesh in one step is capped at `growth`× and a step that hits the cap fails."""
        lcur, prev = l0, None
        sol = None
        queue = list(targets)
        while queue:
            lt = queue[0]
            guess = g
            if self.secant and prev is not None:
                lp, solp = prev
                r = (lt - lcur) / (lcur - lp)
                yp = solp.sol(g[0])
                guess = (g[0], g[1] + r * (g[1] - yp), g[2] + r * (g[2] - solp.p))
            trial, ok = self.solve_once(make_load(lt), guess, tol,
                                        max_nodes=int(growth * len(g[0]) + 40))
            if ok:
                prev = (lcur, self._last_sol) if self._last_sol is not None else None
                sol, g, lcur = trial, (trial.x, trial.y, trial.p), lt
                self._last_sol = trial
                self._path_state = g
                queue.pop(0)
                self.steps_taken += 1
            else:
                self.steps_rejected += 1
                mid = math.sqrt(lcur * lt) if lcur > 0 and lt > 0 else 0.5 * (lcur + lt)
                if abs(lt - lcur) < min_step * max(abs(lt), 1e-300):
                    raise RuntimeError(f"continuation failed at {lt} (reached {lcur}): "
                                       f"{trial.message}")
                queue.insert(0, mid)
        self._last_sol = None
        if sol is None:  # nothing to do
            raise RuntimeError("empty path")
        return g, sol

    # ---- outputs -----------------------------------------------------------------------
    def outputs(self, sol, load):
        N, LL = self.N, self.L_L
        cx, cz, phi, t = self.walls_from_p(sol.p)
        dx, dz = -np.sin(phi), np.cos(phi)
        ax, az = cx + 0.5 * t * dx, cz + 0.5 * t * dz
        bx, bz = cx - 0.5 * t * dx, cz - 0.5 * t * dz
        # Gauss–Legendre on every mesh interval of the C¹ cubic interpolant: the shoelace
        # integrand x z' − z x' is of degree 5, integrated exactly by 3 points; x² z' (the
        # centroid) of degree 8 by 5 points.
        xg, wg = np.polynomial.legendre.leggauss(5)
        xm = sol.x
        hI = np.diff(xm)
        sg = (xm[:-1, None] + 0.5 * hI[:, None] * (xg[None, :] + 1)).ravel()
        wq = (0.5 * hI[:, None] * wg[None, :]).ravel()
        Yg = sol.sol(sg)
        dYg = sol.sol(sg, 1)
        cells = []
        areas, mx = np.empty(N), np.empty(N)
        for j in range(N):
            I, Jx, smax = [], [], 0.0
            for q in (0, 1):
                r = 2 * j + q
                x, z, th, nx, nz = (Yg[6 * r + i] for i in range(5))
                xs, zs = dYg[6 * r], dYg[6 * r + 1]
                I.append(np.dot(wq, x * zs - z * xs))
                Jx.append(np.dot(wq, 0.5 * x * x * zs))          # ∫ x²/2 dz
                # strain: at the Gauss points and the nodes
                al = (nx * np.cos(th) + nz * np.sin(th)) / self.Yr[r]
                yn = sol.y[6 * r: 6 * r + 6]
                aln = (yn[3] * np.cos(yn[2]) + yn[4] * np.sin(yn[2])) / self.Yr[r]
                smax = max(smax, float(np.max(np.abs(al))), float(np.max(np.abs(aln))))
            L_, R_ = j, j + 1
            cr = lambda px, pz, qx, qz: px * qz - pz * qx
            area = 0.5 * (I[1] - I[0] + cr(bx[R_], bz[R_], ax[R_], az[R_])
                          + cr(ax[L_], az[L_], bx[L_], bz[L_]))
            seg = lambda px, pz, qx, qz: (qz - pz) * (px * px + px * qx + qx * qx) / 6.0
            mom = (Jx[1] - Jx[0] + seg(bx[R_], bz[R_], ax[R_], az[R_])
                   + seg(ax[L_], az[L_], bx[L_], bz[L_]))            # ∬ x dA
            areas[j], mx[j] = area, mom
            w = math.hypot(cx[R_] - cx[L_], cz[R_] - cz[L_])
            Dl = phi[L_] - phi[R_]
            cells.append({"w_hat": w, "area_hat": area / LL,
                          "kappa_hat": LL * 2 * math.sin(Dl / 2) / w, "strain_max": smax})
        walls = [{"x_hat": float(cx[i]), "z_hat": float(cz[i]), "phi": float(phi[i]),
                  "t_hat": float(t[i] / LL)} for i in range(N + 1)]
        beta = float(phi[0] - phi[N])
        out = {
            "cells": cells,
            "walls": walls,
            "rotation": beta,
            "tip_x_hat": float(cx[N]),
            "tip_z_hat": float(cz[N]),
            "area_hat": float(areas.sum() / (N * LL)),
            "reaction": {"force_x_hat": float(sol.p[1]), "force_z_hat": float(sol.p[2]),
                         "couple_hat": float(sol.p[3] / LL)},
            "mean_kappa_hat": LL * beta / sum(c["w_hat"] for c in cells),
        }
        self._last = {"areas": areas, "moments_x": mx, "nodes": len(sol.x)}
        return out


# --------------------------------------------------------------------------------------------
# The periodic energy-consistent cell (docs/model.md §2, §3.2–3.3), for the self-checks
# --------------------------------------------------------------------------------------------

class PeriodicCell:
    """Half walls on s ∈ [0, 1] (S = s L_σ/2), states (x, z, θ, m) per wall from the clamp at
    the left lateral wall (centre (−w/2, 0), tilt +φ); unknowns w, φ, t, D = T₊ − T₋;
    T_σ = ½(p t cos φ + σ D), N_σ = σ p (w/2 + σ (t/2) sin φ), n = (T_σ + σ p z, N_σ − σ p x);
    moment balance μ = (t/2)[p w sin φ + D cos φ] − m₊(0) − m₋(0); Hooke
    t = L_L (1 + (p w cos φ − D sin φ)/(2 Y_L))."""

    def __init__(self, cell, natural="flaccid", YL_factor=1.0):
        self.c = cell
        self.YL = cell.Y_L * YL_factor
        self.fl = cell.flaccid()
        self.kap = self.fl[3] if natural == "flaccid" else (0.0, 0.0)
        self.walls = (cell.top, cell.bottom)

    def _nt(self, p, w, phi, t, D):
        sp, cp = math.sin(phi), math.cos(phi)
        T = [0.5 * (p * t * cp + sg * D) for sg in (1.0, -1.0)]
        Nn = [sg * p * (w / 2 + sg * t / 2 * sp) for sg in (1.0, -1.0)]
        return T, Nn

    def fun(self, p):
        def f(s, y, par):
            w, phi, t, D = par
            T, Nn = self._nt(p, w, phi, t, D)
            out = np.empty_like(y)
            for i, sg in enumerate((1.0, -1.0)):
                W = self.walls[i]
                c = W.L / 2
                x, z, th, m = y[4 * i:4 * i + 4]
                st, ct = np.sin(th), np.cos(th)
                nx = T[i] + sg * p * z
                nz = Nn[i] - sg * p * x
                al = 1.0 + (nx * ct + nz * st) / W.Y
                out[4 * i] = c * al * ct
                out[4 * i + 1] = c * al * st
                out[4 * i + 2] = c * (m / W.B + self.kap[i])
                out[4 * i + 3] = c * al * (nx * st - nz * ct)
            return out
        return f

    def bc(self, p, mu):
        def g(ya, yb, par):
            w, phi, t, D = par
            r = []
            for i, sg in enumerate((1.0, -1.0)):
                Th = self.walls[i].Theta
                r += [ya[4 * i], ya[4 * i + 1], ya[4 * i + 2] - (sg * (PI / 2 - Th) + phi),
                      yb[4 * i + 2], yb[4 * i] - (w / 2 + sg * t / 2 * math.sin(phi))]
            r.append(t - self.c.L_L * (1 + (p * w * math.cos(phi) - D * math.sin(phi))
                                       / (2 * self.YL)))
            r.append(mu - 0.5 * t * (p * w * math.sin(phi) + D * math.cos(phi))
                     + ya[3] + ya[7])
            return np.array(r)
        return g

    def flaccid_guess(self, nodes=21):
        phi0, w0, th0, kap = self.fl
        s = np.linspace(0, 1, nodes)
        y = np.zeros((8, nodes))
        for i, W in enumerate(self.walls):
            x, z, th = arc(th0[i], kap[i], W.L / 2, s)
            y[4 * i], y[4 * i + 1], y[4 * i + 2] = x + 0 * s, z + 0 * s, th
            y[4 * i + 3] = W.B * (kap[i] - self.kap[i])
        return s, y, np.array([w0, phi0, self.c.L_L, 0.0])

    def _solve(self, p, mu, g, tol):
        sol = solve_bvp(self.fun(p), self.bc(p, mu), *g, tol=tol, bc_tol=max(1e-3 * tol, 1e-14),
                        max_nodes=MAX_NODES)
        if sol.status != 0:
            raise RuntimeError(f"periodic cell: {sol.message} at p={p}, mu={mu}")
        return sol, (sol.x, sol.y, sol.p)

    def solve(self, pressure, mu=0.0, tol=1e-8, p_start=1e-4, per_decade=4, steps=4,
              path_tol=None):
        """Flaccid arcs → pressure (log steps) → moment (linear steps) at `path_tol`
        (default max(tol, 1e-4)), then one solve at `tol`."""
        ptol = max(tol, 1e-4) if path_tol is None else path_tol
        sol, g = self._solve(0.0, 0.0, self.flaccid_guess(), ptol)
        if pressure > 0:
            for q in pressure * np.logspace(math.log10(p_start), 0.0,
                                            int(round(per_decade * -math.log10(p_start))) + 1):
                sol, g = self._solve(q, 0.0, g, ptol)
        for m_ in (np.linspace(0, mu, steps + 1)[1:] if mu != 0 else []):
            sol, g = self._solve(pressure, m_, g, ptol)
        self.state = (pressure, mu, g)
        if tol < ptol:
            sol, g = self._solve(pressure, mu, g, tol)
        return sol

    def moment_response(self, sol, tol, dmu=1e-6):
        """B_eff = (dκ_eff/dμ)⁻¹ by a central difference (κ_eff = 2 sin φ/w), dimensionless
        (Ȳ L̄²)."""
        p, mu, _ = self.state
        g = (sol.x, sol.y, sol.p)
        k = []
        for d in (dmu, -dmu):
            s, _ = self._solve(p, mu + d, g, tol)
            w, phi = s.p[0], s.p[1]
            k.append(2 * math.sin(phi) / w)
        return 2 * dmu / (k[0] - k[1])

    def outputs(self, sol):
        w, phi, t, D = sol.p
        a = np.array([-w / 2 - t / 2 * math.sin(phi), t / 2 * math.cos(phi)])
        b = np.array([-w / 2 + t / 2 * math.sin(phi), -t / 2 * math.cos(phi)])
        xg, wg = np.polynomial.legendre.leggauss(5)
        hI = np.diff(sol.x)
        sg = (sol.x[:-1, None] + 0.5 * hI[:, None] * (xg[None, :] + 1)).ravel()
        wq = (0.5 * hI[:, None] * wg[None, :]).ravel()
        Y, dY = sol.sol(sg), sol.sol(sg, 1)
        I = []
        for i, corner in enumerate((a, b)):
            x, z = corner[0] + Y[4 * i], corner[1] + Y[4 * i + 1]
            I.append(np.dot(wq, x * dY[4 * i + 1] - z * dY[4 * i]))
        cr = a[0] * b[1] - a[1] * b[0]
        half = 0.5 * (I[1] - I[0] + cr)
        return {"phi": phi, "w_hat": w, "t_hat": t / self.c.L_L, "D": D,
                "area_hat": 2 * half / self.c.L_L}


# --------------------------------------------------------------------------------------------
# Command line
# --------------------------------------------------------------------------------------------

def parse_angle(v):
    s = str(v).strip().replace("π", "pi").replace(" ", "")
    m = re.fullmatch(r"([0-9.eE+-]*)\*?pi(?:/([0-9.eE+-]+))?", s)
    if m:
        num = float(m.group(1)) if m.group(1) not in ("", "+") else 1.0
        return num * PI / (float(m.group(2)) if m.group(2) else 1.0)
    if s.endswith("deg"):
        return float(s[:-3]) * PI / 180
    return float(s)


def parse_asym(s):
    out = {}
    if not s:
        return out
    for item in s.split(","):
        k, v = item.split("=")
        k = k.strip().replace("Θ", "Theta").replace("R_theta", "R_Theta")
        if k not in ("R_E", "R_h", "R_L", "R_Theta"):
            raise ValueError(f"--asym: unknown {k} (R_E, R_h, R_L, R_Theta)")
        out[k] = float(v)
    return out


def build(args):
    if args.actuator:
        E, dp = (float(v) for v in args.actuator)
        cell = actuator_cell()
        shared = args.shared_walls or "single"
        pressure = actuator_pressure_hat(E, dp)
    else:
        cell = symmetric_cell(args.aspect, args.bending, parse_angle(args.theta),
                              parse_asym(args.asym))
        shared = args.shared_walls or "double"
        pressure = [float(v) for v in str(args.pressure).split(",")]
        pressure = pressure[0] if len(pressure) == 1 else pressure
    chain = Chain([cell] * args.cells, shared=shared, natural=args.natural)
    return chain, pressure


def run(args):
    chain, pressure = build(args)
    force = tuple(float(v) for v in args.end_force.split(",")) if args.end_force else (0., 0.)
    t0 = time.perf_counter()
    sol, load = chain.solve(pressure, args.moment, args.gravity, tol=args.tol, force=force,
                            proportional=args.proportional)
    out = chain.outputs(sol, load)
    dt = time.perf_counter() - t0
    if args.actuator:
        Lbar, LL = ACTUATOR["L"], ACTUATOR["L_L"]
        for c in out["cells"]:
            c["w"] = c["w_hat"] * Lbar
            c["area"] = c["area_hat"] * LL * Lbar
            c["kappa"] = c["kappa_hat"] / LL
        out["mean_kappa"] = out["mean_kappa_hat"] / LL
    if args.time:
        out["seconds"] = dt
        out["nodes"] = len(sol.x)
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--cells", type=int, default=4)
    ap.add_argument("--aspect", type=float, default=0.5)
    ap.add_argument("--bending", type=float, default=1e-4)
    ap.add_argument("--theta", default="pi/4")
    ap.add_argument("--pressure", default="0.1", help="𝒫, or one per cell (comma-separated)")
    ap.add_argument("--moment", type=float, default=0.0,
                    help="μ̂ = M/(Ȳ L_L), dimensionless (also with --actuator)")
    ap.add_argument("--gravity", type=float, default=0.0,
                    help="𝒢 = ρ_c g L̄²/Ȳ, dimensionless (also with --actuator)")
    ap.add_argument("--end-force", default=None, help="F_x,F_z at wall N, over Ȳ")
    ap.add_argument("--shared-walls", choices=("double", "single"), default=None,
                    help="default double (single for --actuator)")
    ap.add_argument("--natural", choices=("flaccid", "straight"), default="flaccid")
    ap.add_argument("--tol", type=float, default=1e-8)
    ap.add_argument("--proportional", action="store_true",
                    help="the couple, gravity and end force ramped together (turgor's path), "
                         "not one after the other")
    ap.add_argument("--asym", default=None, help="e.g. R_E=2,R_L=1.2 (R_E, R_h, R_L, R_Theta)")
    ap.add_argument("--actuator", nargs=2, metavar=("E_Pa", "PRESSURE_Pa"), default=None,
                    help="the §V device's cells (L_L = 10 mm, L± = 20 mm, h = 1 mm, Θ₊ = 0, "
                         "Θ₋ = π/2, Young's modulus E) at the pressure Δp, both in Pa; "
                         "shared walls single unless --shared-walls is given")
    ap.add_argument("--time", action="store_true")
    ap.add_argument("--selftest", action="store_true")
    ap.add_argument("--reference", action="store_true")
    ap.add_argument("--timings", action="store_true")
    ap.add_argument("--quick", action="store_true", help="with --selftest: skip the slow parts")
    args = ap.parse_args(argv)
    if args.selftest:
        return selftest(args.quick)
    if args.reference:
        return reference()
    if args.timings:
        return timings()
    print(json.dumps(run(args), indent=1))


def flatten(o):
    """Every number of an output dict, in a fixed order (for differences)."""
    v = [o["rotation"], o["tip_x_hat"], o["tip_z_hat"], o["area_hat"], o["mean_kappa_hat"],
         o["reaction"]["force_x_hat"], o["reaction"]["force_z_hat"], o["reaction"]["couple_hat"]]
    for c in o["cells"]:
        v += [c["w_hat"], c["area_hat"], c["kappa_hat"], c["strain_max"]]
    for w in o["walls"]:
        v += [w["x_hat"], w["z_hat"], w["phi"], w["t_hat"]]
    return np.array(v, float)


def global_balance(ch, sol, load):
    """Reaction on wall 0 against the loads: R = −F + (0, 𝒢 ΣA_j),
    C = M + 𝒢 Σ ∬x dA_j − c_N × F (the weights ρ_c g A_j at the centroids). Returns the
    differences (force x, force z, couple) and the expected values."""
    o = ch.outputs(sol, load)
    A, MX = ch._last["areas"], ch._last["moments_x"]
    G, Fx, Fz, M = load["G"], load.get("Fx", 0.0), load.get("Fz", 0.0), load["M"]
    cx, cz = o["tip_x_hat"], o["tip_z_hat"]
    ex = np.array([-Fx, -Fz + G * A.sum(), M + G * MX.sum() - (cx * Fz - cz * Fx)])
    got = np.array(sol.p[1:4])
    return got - ex, ex


def _timed(f, *a, **k):
    t0 = time.perf_counter()
    r = f(*a, **k)
    return r, time.perf_counter() - t0


def selftest(quick=False):
    sym = symmetric_cell(0.5, 1e-4, PI / 4)
    pr = lambda *a: print(*a, flush=True)
    worst = {}

    pr("(a) N = 1 with a couple against the periodic consistent cell (μ = M), tol 1e-8")
    pr("    β − 2φ, w, Â, t̂ (both walls): chain − cell; reaction force and couple − M")
    cases = [("symmetric 𝒜=½ ℬ=1e-4 Θ=π/4, 𝒫=0.1 μ̂=1e-3, flaccid", sym, "flaccid", 0.1, 1e-3),
             ("symmetric, 𝒫=0.1 μ̂=0.02, straight", sym, "straight", 0.1, 2e-2),
             ("R_L=1.2 Θ=π/4, 𝒫=0.1 μ̂=1e-3, flaccid",
              symmetric_cell(0.5, 1e-4, PI / 4, {"R_L": 1.2}), "flaccid", 0.1, 1e-3),
             ("R_E=2 Θ=3π/8, 𝒫=0.05 μ̂=1e-3, straight",
              symmetric_cell(0.5, 1e-4, 3 * PI / 8, {"R_E": 2.0}), "straight", 0.05, 1e-3),
             ("R_Θ=0.5 Θ=π/4, 𝒫=0.01 μ̂=-1e-3, flaccid",
              symmetric_cell(0.5, 1e-4, PI / 4, {"R_Theta": 0.5}), "flaccid", 0.01, -1e-3),
             ("actuator (Θ₊=0, Θ₋=π/2), 8 kPa at E=0.8 MPa, μ̂=0", actuator_cell(), "flaccid",
              actuator_pressure_hat(0.8e6, 8e3), 0.0)]
    for name, cell, nat, P, mu in cases:
        pc = PeriodicCell(cell, nat)
        po = pc.outputs(pc.solve(P, mu * cell.L_L, tol=1e-8))
        ch = Chain([cell], natural=nat)
        sol, load = ch.solve(P, mu, tol=1e-8)
        o = ch.outputs(sol, load)
        d = [o["rotation"] - 2 * po["phi"], o["cells"][0]["w_hat"] - po["w_hat"],
             o["cells"][0]["area_hat"] - po["area_hat"], o["walls"][0]["t_hat"] - po["t_hat"],
             o["walls"][1]["t_hat"] - po["t_hat"]]
        r = [o["reaction"]["force_x_hat"], o["reaction"]["force_z_hat"],
             o["reaction"]["couple_hat"] - mu]
        pr(f"  {name}: φ_cell = {po['phi']:.6f}, β = {o['rotation']:.9f}")
        pr("    diffs β−2φ {:.1e}  w {:.1e}  Â {:.1e}  t̂₀ {:.1e}  t̂₁ {:.1e} | R {:.1e} {:.1e}, "
           "C−M {:.1e}".format(*d, *r))
        worst["a"] = max(worst.get("a", 0), max(abs(x) for x in d))

    pr("(a') flaccid Θ = π/2: consistent B̂_eff⁰ = 1 + 4ℬ/𝒜² (docs/model.md §6), by central "
       "differences in μ")
    cell = symmetric_cell(0.5, 1e-4, PI / 2)
    pc = PeriodicCell(cell)
    s = pc.solve(0.0, 0.0, tol=1e-8)
    Bc = pc.moment_response(s, 1e-8) / (cell.L_L ** 2 / 2)
    ks = []
    for mu in (1e-6, -1e-6):
        ch = Chain([cell])
        o = ch.outputs(*ch.solve(0.0, mu / cell.L_L, tol=1e-8))
        ks.append(2 * math.sin(o["rotation"] / 2) / o["cells"][0]["w_hat"])
    Bn = (2e-6 / (ks[0] - ks[1])) / (cell.L_L ** 2 / 2)
    pr(f"    exact {1 + 4e-4 / 0.25:.10f}, periodic cell {Bc:.10f}, chain N=1 {Bn:.10f}")

    pr("(b) uniform double-walled chain = N copies of the consistent cell, tol 1e-8")
    for name, cell, nat, P, mu, N in [
            ("symmetric, 𝒫=0.1 μ̂=1e-3, flaccid", sym, "flaccid", 0.1, 1e-3, 4),
            ("R_L=1.2, 𝒫=0.1 μ̂=1e-2, flaccid",
             symmetric_cell(0.5, 1e-4, PI / 4, {"R_L": 1.2}), "flaccid", 0.1, 1e-2, 3),
            ("R_E=2 Θ=3π/8, 𝒫=0.05 μ̂=1e-3, straight",
             symmetric_cell(0.5, 1e-4, 3 * PI / 8, {"R_E": 2.0}), "straight", 0.05, 1e-3, 3)]:
        pc = PeriodicCell(cell, nat)
        po = pc.outputs(pc.solve(P, mu * cell.L_L, tol=1e-8))
        ch = Chain([cell] * N, natural=nat, shared="double")
        sol, load = ch.solve(P, mu, tol=1e-8)
        o = ch.outputs(sol, load)
        D = [o["walls"][j]["phi"] - o["walls"][j + 1]["phi"] for j in range(N)]
        d = [max(abs(x - 2 * po["phi"]) for x in D),
             max(abs(c["w_hat"] - po["w_hat"]) for c in o["cells"]),
             max(abs(c["area_hat"] - po["area_hat"]) for c in o["cells"]),
             max(abs(w["t_hat"] - po["t_hat"]) for w in o["walls"])]
        pr(f"  N={N} {name}: max over cells/walls |Δ_j−2φ| {d[0]:.1e}  |w_j−w| {d[1]:.1e}  "
           f"|Â_j−Â| {d[2]:.1e}  |t̂_i−t̂| {d[3]:.1e}")
        worst["b"] = max(worst.get("b", 0), max(d))

    pr("(c) global equilibrium + (d) tol 1e-8 → 1e-10")
    runs = {}
    for name, mk, args in [
            ("N=4 symmetric single, 𝒫=0.1 μ̂=1e-3 𝒢=1e-3, F=(1e-4,−2e-4)",
             lambda: Chain([sym] * 4, shared="single"),
             dict(pressure=0.1, moment=1e-3, gravity=1e-3, force=(1e-4, -2e-4))),
            ("N=4 actuator device, 8 kPa (E = 0.8 MPa)",
             lambda: Chain([actuator_cell()] * 4, shared="single"),
             dict(pressure=actuator_pressure_hat(0.8e6, 8e3)))]:
        for tol in ((1e-8,) if quick else (1e-8, 1e-10)):
            ch = mk()
            (sol, load), dt = _timed(ch.solve, tol=tol, **args)
            o = ch.outputs(sol, load)
            d, ex = global_balance(ch, sol, load)
            runs[(name, tol)] = o
            pr(f"  {name}, tol {tol:g} ({len(sol.x)} nodes, {dt:.1f} s): reaction − expected "
               f"= ({d[0]:.1e}, {d[1]:.1e}, {d[2]:.1e}), expected ({ex[0]:.6g}, {ex[1]:.6g}, "
               f"{ex[2]:.6g})")
        if not quick:
            a_, b_ = flatten(runs[(name, 1e-8)]), flatten(runs[(name, 1e-10)])
            rel = np.abs(a_ - b_) / np.maximum(np.abs(b_), 1e-300)
            big = np.abs(b_) > 1e-6
            pr(f"    (d) tol 1e-8 vs 1e-10: max |Δ| over all {a_.size} outputs {np.max(np.abs(a_ - b_)):.1e}, "
               f"max relative (|x| > 1e-6) {np.max(rel[big]):.1e}")

    pr("(e) reciprocity ∂A_total/∂M|_p = ∂β/∂p|_M: central differences (on the state's mesh) "
       "at steps h and h/2 (h = 8e-4 in 𝒫, 8e-5 in M), Richardson-extrapolated; tol 1e-9")
    for name, cell, N, shared in [("N = 3 single, R_L = 1.2", symmetric_cell(
            0.5, 1e-4, PI / 4, {"R_L": 1.2}), 3, "single"),
            ("N = 2 double, symmetric", sym, 2, "double")]:
        ch = Chain([cell] * N, shared=shared)
        sol, load = ch.solve(0.1, 1e-3, tol=1e-9)
        g = (sol.x, sol.y, sol.p)

        def ev(l):
            s = ch.solve_fixed_mesh(l, g, 1e-9)
            o = ch.outputs(s, l)
            return o["rotation"], ch._last["areas"].sum()

        D = {}
        for f in (2.0, 1.0):
            dP, dM = 4e-4 * f, 4e-5 * f
            bp, bm = ev({**load, "P": load["P"] + dP}), ev({**load, "P": load["P"] - dP})
            ap, am = ev({**load, "M": load["M"] + dM}), ev({**load, "M": load["M"] - dM})
            D[f] = ((ap[1] - am[1]) / (2 * dM), (bp[0] - bm[0]) / (2 * dP))
        dA_dM = (4 * D[1.0][0] - D[2.0][0]) / 3
        db_dp = (4 * D[1.0][1] - D[2.0][1]) / 3
        pr(f"  {name}, 𝒫 = 0.1, μ̂ = 1e-3: ∂A/∂M = {dA_dM:.10f}, ∂β/∂p = {db_dp:.10f}, "
           f"ratio − 1 = {dA_dM / db_dp - 1:.1e} (plain central differences at h: "
           f"{D[1.0][0] / D[1.0][1] - 1:.1e})")

    pr("(f) mirror symmetry: symmetric chain, no couple, no gravity (N = 3 single, 𝒫 = 0.1)")
    ch = Chain([sym] * 3, shared="single")
    o = ch.outputs(*ch.solve(0.1, tol=1e-8))
    pr(f"    max |κ̂_j| {max(abs(c['kappa_hat']) for c in o['cells']):.1e}, "
       f"|β| {abs(o['rotation']):.1e}, |tip z| {abs(o['tip_z_hat']):.1e}, "
       f"|w₁ − w₃| {abs(o['cells'][0]['w_hat'] - o['cells'][2]['w_hat']):.1e}")

    if not quick:
        pr("(g) end effects: single-walled chain, N = 8, μ̂ = 1e-3, against the periodic "
           "consistent cell with Y_L/2 (tol 1e-8)")
        for P in (0.1, 0.01):
            pc = PeriodicCell(sym, YL_factor=0.5)
            po = pc.outputs(pc.solve(P, 1e-3 * sym.L_L, tol=1e-8))
            kap = 2 * math.sin(po["phi"]) / po["w_hat"] * sym.L_L
            ch = Chain([sym] * 8, shared="single")
            o = ch.outputs(*ch.solve(P, 1e-3, tol=1e-8))
            dw = [abs(c["w_hat"] - po["w_hat"]) for c in o["cells"]]
            dk = [abs(c["kappa_hat"] - kap) for c in o["cells"]]
            pr(f"  𝒫 = {P}: periodic(Y_L/2) ŵ = {po['w_hat']:.10f}, κ̂ = {kap:.10f}")
            pr("    |ŵ_j − ŵ|: " + " ".join(f"{x:.1e}" for x in dw))
            pr("    |κ̂_j − κ̂|: " + " ".join(f"{x:.1e}" for x in dk))
    pr("worst |chain − cell|: (a) {:.1e}, (b) {:.1e}".format(worst["a"], worst["b"]))


def reference():
    pr = lambda *a: print(*a, flush=True)
    sym = symmetric_cell(0.5, 1e-4, PI / 4)
    tol = 1e-8
    pr(f"# Reference numbers, tol {tol:g} (each: continuation at 1e-4, then a solve at tol)")
    pr("## symmetric 𝒜=½ ℬ=1e-4 Θ=π/4, 𝒫 = 0.1, μ̂ = 1e-3, natural flaccid")
    for shared in ("single", "double"):
        for N in (1, 2, 4):
            ch = Chain([sym] * N, shared=shared)
            (sol, load), dt = _timed(ch.solve, 0.1, 1e-3, tol=tol)
            o = ch.outputs(sol, load)
            pr(json.dumps({"N": N, "shared": shared, "nodes": len(sol.x), "seconds": dt, **o}))
    pr("## actuator device N = 4, single shared walls, E = 0.8 MPa, natural flaccid")
    ch = Chain([actuator_cell()] * 4, shared="single")
    pcell = PeriodicCell(actuator_cell())
    dps = [0.0, 2e3, 4e3, 5.87e3, 8e3, 8.13e3]
    res = ch.sweep([actuator_pressure_hat(0.8e6, q) for q in dps], tol=tol)
    for q, (sol, load) in zip(dps, res):
        o = ch.outputs(sol, load)
        po = pcell.outputs(pcell.solve(actuator_pressure_hat(0.8e6, q), tol=tol))
        kp = 2 * math.sin(po["phi"]) / po["w_hat"] / ACTUATOR["L"]
        pr(json.dumps({"dp_Pa": q, "mean_kappa": o["mean_kappa_hat"] / ACTUATOR["L_L"],
                       "cell_kappa": [c["kappa_hat"] / ACTUATOR["L_L"] for c in o["cells"]],
                       "periodic_consistent_kappa": kp, "nodes": len(sol.x), **o}))
    pr("## 10-cell symmetric chain, 𝒫 = 0.1, 𝒢 = 1e-5")
    for shared in ("double", "single"):
        for t_ in (1e-7, 1e-8):
            ch = Chain([sym] * 10, shared=shared)
            (sol, load), dt = _timed(ch.solve, 0.1, 0.0, 1e-5, tol=t_)
            o = ch.outputs(sol, load)
            d, ex = global_balance(ch, sol, load)
            pr(json.dumps({"N": 10, "shared": shared, "tol": t_, "nodes": len(sol.x),
                           "seconds": dt, "balance_error": list(d), **o}))


def timings(reps=3):
    """Wall time of one whole solve (flaccid → state, continuation included) at tol 1e-6 and
    1e-8, median of `reps` runs, and how far the 1e-6 outputs are from the 1e-8 ones."""
    pr = lambda *a: print(*a, flush=True)
    pr("## wall time, flaccid → state (continuation included), median of runs")
    for label, mk, args in [
            ("device 8 kPa (single)", lambda N: Chain([actuator_cell()] * N, shared="single"),
             dict(pressure=actuator_pressure_hat(0.8e6, 8e3))),
            ("symmetric 𝒫=0.1 (double)",
             lambda N: Chain([symmetric_cell(0.5, 1e-4, PI / 4)] * N, shared="double"),
             dict(pressure=0.1))]:
        for N in (2, 4, 6):
            outs = {}
            for tol in (1e-6, 1e-8):
                ts = []
                for _ in range(reps if N < 6 else max(1, reps - 1)):
                    ch = mk(N)
                    (sol, load), dt = _timed(ch.solve, tol=tol, **args)
                    ts.append(dt)
                outs[tol] = flatten(ch.outputs(sol, load))
                pr(json.dumps({"case": label, "N": N, "tol": tol, "nodes": len(sol.x),
                               "seconds": sorted(ts)[len(ts) // 2], "all": ts,
                               "steps": ch.steps_taken, "rejected": ch.steps_rejected}))
            d = np.abs(outs[1e-6] - outs[1e-8])
            pr(f"   {label} N={N}: tol 1e-6 vs 1e-8, max |Δ| {d.max():.1e}, max relative "
               f"(|x| > 1e-6) {np.max(d[np.abs(outs[1e-8]) > 1e-6] / np.abs(outs[1e-8][np.abs(outs[1e-8]) > 1e-6])):.1e}")


if __name__ == "__main__":
    main()
