"""turgor: mechanics of pressurized cellular sheets.

Solves the two-dimensional pressurized cell of Chandler et al., "Mechanics of pressurized
cellular sheets" (the model written out in the repository's docs/model.md), with a Rust
collocation solver: every result carries a global error estimate, and the effective bending
modulus is an exact derivative.

Cells:
    Cell.symmetric(aspect, bending, theta)    the paper's symmetric cell, dimensionless
                                              (units L = 1, Y = E h = 1: pressures are 𝒫)
    Cell(top=SurfaceWall(E=, h=, L=, theta=), bottom=..., lateral=LateralWall(E=, h=, L=))
                                              a general cell in SI units
    Cell.plant_cell(), Cell.actuator(E=1e6), Cell.from_config(path)
                                              (with the config's [model] as .closure, .natural)
    Chain(cell, n, shared_walls="double", natural="flaccid"), Chain.from_cells([...]),
    Chain.from_config(path)                   chains of cells (docs/model.md §8):
                                              chain.solve(pressure, couple, force, g=...)
                                              and chain.sweep(pressures, ...) -> dicts
Solving:
    solve(cell, pressure, moment=0.0)  -> Equilibrium (attributes as the CLI's JSON keys)
    sweep(cell, pressures, moment=0.0) -> dict of numpy arrays (GIL released)
    both take closure="paper"|"consistent" and natural="flaccid"|"straight" (docs/model.md
    §3; the defaults are the paper's model; a keyword left out is the cell's, from its config)
    reciprocity(eq)                    -> Maxwell reciprocity: dict with the two sides, ratio
Folds (docs/model.md §9):
    trace(cell, vary, pressure, moment=0.0, range=None, direction=1, max_points=400,
          max_folds=None)              -> dict of numpy arrays: the branch through folds in
                                          vary="moment" (μ̂) or "pressure" (𝒫), with
                                          arclength, fold, unstable_directions, folds, stop
    fold_moment(cell, pressure, details=False) -> μ̂ at the first fold from μ = 0, or None
                                          (details=True: a dict with the note and warnings)
    both also as Cell methods (cell.trace(...), cell.fold_moment(...)); model and solver
    keywords as in solve
    scan(cells, pressures, client=None, out=None) -> pandas DataFrame: a table of cells,
                                              one path each, on threads or a Dask cluster,
                                              resumable Parquet output (needs pandas)
Asymptotics:
    theta_max, flaccid_width, flaccid_area, flaccid_bending_modulus (closure=...),
    turgid_bending_modulus, turgid_bending_modulus_hat, membrane_limit, flaccid_response
Errors:
    ValueError for bad input (naming the parameter), ConvergenceError (a RuntimeError with
    .pressure_reached) when the solver cannot reach the load.
"""

from ._turgor import (
    Cell,
    Chain,
    ConvergenceError,
    Equilibrium,
    LateralWall,
    SurfaceWall,
    __version__,
    flaccid_area,
    flaccid_bending_modulus,
    flaccid_response,
    flaccid_width,
    fold_moment,
    membrane_limit,
    reciprocity,
    solve,
    sweep,
    theta_max,
    trace,
    turgid_bending_modulus,
    turgid_bending_modulus_hat,
)

__all__ = [
    "Cell",
    "Chain",
    "ConvergenceError",
    "Equilibrium",
    "LateralWall",
    "SurfaceWall",
    "__version__",
    "flaccid_area",
    "flaccid_bending_modulus",
    "flaccid_response",
    "flaccid_width",
    "fold_moment",
    "membrane_limit",
    "reciprocity",
    "solve",
    "sweep",
    "theta_max",
    "trace",
    "turgid_bending_modulus",
    "turgid_bending_modulus_hat",
    "scan",
]


def __getattr__(name: str):
    # turgor.scan is imported on first use: `import turgor` needs neither pandas nor dask.
    if name == "scan":
        from ._scan import scan

        globals()["scan"] = scan
        return scan
    raise AttributeError(f"module 'turgor' has no attribute {name!r}")


def __dir__():
    return sorted(set(globals()) | {"scan"})
