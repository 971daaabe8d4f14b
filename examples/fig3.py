"""Reproduce the data of the paper's Fig. 3 from Python and plot it (if matplotlib is there).

    python examples/fig3.py [output.png]

B̂_eff against 𝒫 for 𝒜 = 1/2, ℬ = 10⁻⁴ and Θ ∈ {π/2, 3π/8, π/4, π/8, 0}, with the flaccid
and turgid asymptotes.
"""

import sys
import time

import numpy as np

import turgor

THETAS = [np.pi / 2, 3 * np.pi / 8, np.pi / 4, np.pi / 8, 0.0]
LABELS = ["π/2", "3π/8", "π/4", "π/8", "0"]


def fig3_data(points: int = 61) -> dict[float, dict[str, np.ndarray]]:
    pressures = np.logspace(-6, 0, points)
    return {theta: turgor.sweep(turgor.Cell.symmetric(0.5, 1e-4, theta), pressures) for theta in THETAS}


def main() -> None:
    start = time.perf_counter()
    data = fig3_data()
    elapsed = time.perf_counter() - start
    print(f"Fig. 3 sweep (5 Θ × 61 𝒫) in {elapsed:.3f} s")
    for theta, label in zip(THETAS, LABELS):
        d = data[theta]
        print(f"Θ = {label:5s} B̂_eff(𝒫=1e-6) = {d['b_eff_hat'][0]:.6f}  B̂_eff(𝒫=1) = {d['b_eff_hat'][-1]:.6f}  "
              f"max error estimate {d['error_estimate'].max():.1e}")
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("matplotlib is not installed: no plot (pip install matplotlib)")
        return
    out = sys.argv[1] if len(sys.argv) > 1 else "fig3.png"
    fig, ax = plt.subplots(figsize=(7, 5))
    colours = plt.cm.viridis_r(np.linspace(0, 1, len(THETAS)))
    for theta, label, colour in zip(THETAS, LABELS, colours):
        d = data[theta]
        ax.loglog(d["pressure"], d["b_eff_hat"], "o", ms=3, color=colour, label=f"Θ = {label}")
        b0 = turgor.flaccid_bending_modulus(theta, 0.5, 1e-4)
        ax.plot([1e-6, 1e-2], [b0, b0], "-", color=colour)
        turgid = [turgor.turgid_bending_modulus_hat(w, t, 0.5, p)
                  for w, t, p in zip(d["w_hat"], d["t_hat"], d["pressure"]) if p >= 1e-3]
        ax.plot(d["pressure"][d["pressure"] >= 1e-3], turgid, "k-", lw=0.8)
    ax.set_xlabel("𝒫 = pL/Y")
    ax.set_ylabel("B̂_eff")
    ax.legend()
    fig.savefig(out, dpi=120)
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
