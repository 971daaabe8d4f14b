"""Chains of cells from Python: equality with the command line, array shapes, errors."""

import json
import os
import pathlib
import subprocess

import numpy as np
import pytest

import turgor

ROOT = pathlib.Path(__file__).resolve().parents[3]
CLI = os.environ.get("TURGOR_CLI", str(ROOT / "target" / "debug" / "turgor"))


@pytest.mark.skipif(not os.path.exists(CLI), reason="the turgor binary is built by `cargo test`")
def test_chain_equals_the_command_line_bit_for_bit():
    out = subprocess.run(
        [CLI, "chain", "--cells", "3", "--shared-walls", "single", "--moment", "1e-3", "--format", "json"],
        check=True,
        capture_output=True,
        text=True,
    )
    cli = json.loads(out.stdout)
    cell = turgor.Cell.symmetric(0.5, 1e-4, np.pi / 4)
    # μ̂ = M/(Y L_L): M = μ̂ 𝒜 in units L = Y = 1.
    py = turgor.Chain(cell, 3, shared_walls="single").solve(0.1, couple=1e-3 * 0.5)
    assert py["rotation"] == cli["rotation"]
    assert py["error_estimate"] == cli["error_estimate"]
    assert list(py["cells"]["w_hat"]) == [c["w_hat"] for c in cli["cells"]]
    assert list(py["walls"]["phi"]) == [w["phi"] for w in cli["walls"]]
    assert py["reaction"]["couple_hat"] == cli["reaction"]["couple_hat"]


def test_chain_sweep_arrays():
    cell = turgor.Cell.symmetric(0.5, 1e-4, np.pi / 4)
    chain = turgor.Chain(cell, 2)
    s = chain.sweep([1e-3, 1e-2])
    assert s["w_hat"].shape == (2, 2)
    assert s["rotation"].shape == (2,)
    assert s["status"] == ["ok", "ok"]
    # A uniform double-walled chain under pressure alone is N copies of the cell.
    eq = turgor.solve(cell, 1e-2)
    assert abs(s["w_hat"][1, 0] - eq.w_hat) < 1e-8


def test_chain_order_selects_the_scheme():
    # MIRK6 (order=6, or None at the default error_tol 1e-9) and the 4th-order outputs agree
    # within their estimates; another order is an error naming it.
    cell = turgor.Cell.symmetric(0.5, 1e-4, np.pi / 4)
    chain = turgor.Chain(cell, 2, shared_walls="single")
    six, four = chain.solve(0.1, couple=5e-4), chain.solve(0.1, couple=5e-4, order=4)
    assert chain.solve(0.1, couple=5e-4, order=6)["rotation"] == six["rotation"]
    assert abs(six["rotation"] - four["rotation"]) <= six["error_estimate"] + four["error_estimate"]
    assert six["error_estimate"] < four["error_estimate"]
    with pytest.raises(ValueError, match="order"):
        chain.solve(0.1, order=5)


def test_chain_errors_name_the_parameter():
    cell = turgor.Cell.symmetric(0.5, 1e-4, np.pi / 4)
    with pytest.raises(ValueError, match="cells"):
        turgor.Chain(cell, 0)
    with pytest.raises(ValueError, match="flaccid, straight"):
        turgor.Chain(cell, 2, natural="bent")
    with pytest.raises(ValueError, match="double, single"):
        turgor.Chain(cell, 2, shared_walls="triple")
    with pytest.raises(ValueError, match="pressure"):
        turgor.Chain(cell, 2).solve(-1.0)
    with pytest.raises(ValueError):
        turgor.Chain(cell, 2).solve([0.1])  # one pressure for two cells


def test_chain_from_cells_and_config(tmp_path):
    cells = [turgor.Cell.symmetric(0.5, 1e-4, t) for t in (0.5, 0.7, 0.9)]
    chain = turgor.Chain.from_cells(cells, shared_walls="single")
    assert len(chain) == 3
    r = chain.solve([0.05, 0.06, 0.07])
    assert len(r["cells"]["kappa_hat"]) == 3 and len(r["walls"]["x_hat"]) == 4
    cfg = ROOT / "examples" / "moss.toml"
    moss = turgor.Chain.from_config(cfg, cells=2)
    assert len(moss) == 2 and moss.config_load["pressures"][0] > 0


def test_a_chain_past_its_fold_says_where():
    # 2 cells at 𝒫 = 0.01 under μ̂ = 1 (the CLI test's case): the end loads' continuation
    # stops at the fold, τ = 0.015555 of the couple (`turgor trace --cells 2`: μ̂ = 1.5555481e-2).
    cell = turgor.Cell.symmetric(0.5, 1e-4, np.pi / 4)
    with pytest.raises(turgor.ConvergenceError) as info:
        turgor.Chain(cell, 2).solve(0.01, couple=1.0 * 0.5)
    e = info.value
    assert e.fold is not None and e.reached <= e.fold
    assert abs(e.fold - 1.5555481e-2) < 1e-8
    assert "folds (snap-through)" in e.suggestion
