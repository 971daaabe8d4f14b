"""Type stubs of turgor (see the package docstring)."""

from os import PathLike
from typing import Any, Literal, Mapping, Sequence, TypedDict, overload

import pandas

import numpy as np
import numpy.typing as npt

__version__: str

ClosureName = Literal["paper", "consistent"]
"""The closing relations (docs/model.md §3): "paper" (the paper's, the default) or
"consistent" (every wall in equilibrium: a model with an energy). Names are case-insensitive."""
NaturalName = Literal["flaccid", "straight"]
"""The surface walls' natural curvature for the consistent closure (docs/model.md §3.3):
"flaccid" (stress-free flaccid arcs, the default) or "straight". No effect with "paper"."""

VaryName = Literal["moment", "pressure"]
"""The load a trace varies: "moment" (μ̂ = μ/(Ȳ L_L) at fixed pressure) or "pressure" (𝒫 at
fixed moment). Case-insensitive."""

class TraceFold(TypedDict):
    """A located fold of a trace (the `folds` of the CLI's `turgor trace --format json`)."""

    load_hat: float
    """The load at the fold: μ̂ or 𝒫."""
    point: int
    """Its index in the trace's columns (the CLI's key)."""
    index: int
    """The same as `point`."""
    kind: Literal["max", "min"]
    """A maximum or a minimum of the load along the branch."""
    past_contact: bool
    """True if the walls touch or cross there: the model's fold, not the cell's."""
    warnings: list[str]
    """The validity checks of the fold's state."""

class FoldMomentDetails(TypedDict):
    """`fold_moment(..., details=True)`: the keys of `turgor solve --fold-moment`."""

    fold_moment_hat: float | None
    """μ̂ = μ/(Ȳ L_L) at the first fold from μ = 0, or None."""
    fold_warnings: list[str]
    """The validity checks of the fold's state (empty without a fold)."""
    fold_moment_note: str | None
    """Why there is no fold (how far the search went), else None."""
    fold_state: dict[str, float] | None
    """The fold state's outputs (as `Equilibrium.as_dict()`), or None."""

class ConvergenceError(RuntimeError):
    """The solver could not follow the equilibrium branch to the requested load."""

    reached: float
    """The last dimensionless load (𝒫, or the moment μ/(Ȳ L̄)) with a converged solution."""
    pressure_reached: float
    """The same as `reached` (the older name)."""
    target: float
    """The dimensionless load asked for."""
    attempted: float
    """The load of the last, failed step."""
    what: str
    """Which load was being continued."""
    suggestion: str
    """What to try (says when the branch folds or the cell inflates without bound)."""
    fold: float | None
    """Where the branch folds, when the continuation stopped at a fold that was located
    (pseudo-arclength), in the units of `reached`: a cell's moment μ/(Ȳ L̄); for a chain the
    fraction τ of its end loads (couple, force, gravity) at the fold. None otherwise."""

class SurfaceWall:
    """A surface wall: Young's modulus E (Pa), thickness h (m), relaxed length L (m), exterior
    clamping angle theta in [0, π/2] (rad)."""

    def __init__(self, *, E: float, h: float, L: float, theta: float) -> None: ...
    @property
    def E(self) -> float: ...
    @property
    def h(self) -> float: ...
    @property
    def L(self) -> float: ...
    @property
    def theta(self) -> float: ...

class LateralWall:
    """A lateral wall: Young's modulus E (Pa), thickness h (m), relaxed length L (m)."""

    def __init__(self, *, E: float, h: float, L: float) -> None: ...
    @property
    def E(self) -> float: ...
    @property
    def h(self) -> float: ...
    @property
    def L(self) -> float: ...

class Cell:
    """A pressurized cell (SI units), optionally with the model to solve it with (`closure`,
    `natural`; a solve's keywords override them, each None falls back to the default). Raises
    ValueError naming a bad property."""

    def __init__(
        self,
        *,
        top: SurfaceWall,
        bottom: SurfaceWall,
        lateral: LateralWall,
        closure: ClosureName | None = None,
        natural: NaturalName | None = None,
    ) -> None: ...
    @staticmethod
    def symmetric(aspect: float, bending: float, theta: float) -> Cell:
        """The paper's symmetric cell: 𝒜 = L_L/L > 0, ℬ = h²/(12 L²) in (0, 1], Θ in [0, π/2].
        Built in units L = 1, Y = E h = 1, so pressures are 𝒫 = pL/Y and moments 𝒜 μ̂."""
    @staticmethod
    def from_config(path: str | PathLike[str]) -> Cell:
        """The cell of a TOML config file ([top], [bottom], [lateral]; [load] and [sweep] are
        ignored), with the model of its optional [model] table as `closure` and `natural`
        (None for a key the file does not set): `solve(Cell.from_config(path), p)` solves the
        model the file asks for, as `turgor solve --config path` does."""
    @staticmethod
    def plant_cell() -> Cell:
        """The plant cell of paper §IV.A (turgor 0.65 MPa)."""
    @staticmethod
    def actuator(E: float = 1.0e6) -> Cell:
        """The 3D-printed actuator of paper §V with elastomer modulus E (Pa)."""
    @property
    def top(self) -> SurfaceWall: ...
    @property
    def bottom(self) -> SurfaceWall: ...
    @property
    def lateral(self) -> LateralWall: ...
    @property
    def is_symmetric(self) -> bool: ...
    @property
    def aspect(self) -> float: ...
    @property
    def closure(self) -> ClosureName | None:
        """The closure this cell asks for (from its config's [model] table), or None."""
    @property
    def natural(self) -> NaturalName | None:
        """The natural curvature this cell asks for, or None."""
    def pressure_hat(self, p: float) -> float:
        """𝒫 = p L̄ / Ȳ for a pressure p (Pa)."""
    def pressure_from_hat(self, p_hat: float) -> float:
        """The pressure (Pa) of a dimensionless 𝒫."""
    def flipped(self) -> Cell:
        """The same cell with top and bottom exchanged."""
    def trace(
        self,
        vary: VaryName,
        pressure: float,
        moment: float = 0.0,
        *,
        range: tuple[float, float] | None = None,
        direction: float = 1,
        max_points: int = 400,
        max_folds: int | None = None,
        tol: float = 1e-4,
        max_nodes: int = 20000,
        error_tol: float = 1e-9,
        order: int | None = None,
        closure: ClosureName | None = None,
        natural: NaturalName | None = None,
    ) -> dict[str, Any]:
        """`turgor.trace(self, ...)`."""
    @overload
    def fold_moment(
        self,
        pressure: float,
        *,
        details: Literal[False] = False,
        tol: float = 1e-4,
        max_nodes: int = 20000,
        error_tol: float = 1e-9,
        order: int | None = None,
        closure: ClosureName | None = None,
        natural: NaturalName | None = None,
    ) -> float | None: ...
    @overload
    def fold_moment(
        self,
        pressure: float,
        *,
        details: Literal[True],
        tol: float = 1e-4,
        max_nodes: int = 20000,
        error_tol: float = 1e-9,
        order: int | None = None,
        closure: ClosureName | None = None,
        natural: NaturalName | None = None,
    ) -> FoldMomentDetails:
        """`turgor.fold_moment(self, ...)`."""

class Chain:
    """A chain of N cells (docs/model.md §8): end walls, shared walls, gravity, end loads.

    Chain(cell, n, shared_walls="double", natural="flaccid") repeats one cell;
    Chain.from_cells(cells, ...) takes one Cell per cell; Chain.from_config(path, ...) reads
    a chain TOML (or a single-cell TOML repeated `cells` times), its load in `config_load`.
    Chains always use the consistent closure.
    """

    def __init__(
        self, cell: Cell, n: int, shared_walls: str = "double", natural: str = "flaccid"
    ) -> None: ...
    @staticmethod
    def from_cells(
        cells: Sequence[Cell], shared_walls: str = "double", natural: str = "flaccid"
    ) -> Chain: ...
    @staticmethod
    def from_config(
        path: str | PathLike[str],
        cells: int = 4,
        shared_walls: str = "double",
        natural: str = "flaccid",
    ) -> Chain: ...
    @property
    def config_load(self) -> dict[str, Any] | None: ...
    def __len__(self) -> int: ...
    def solve(
        self,
        pressure: float | Sequence[float],
        couple: float = 0.0,
        force: tuple[float, float] = (0.0, 0.0),
        *,
        g: float = 0.0,
        content_density: float = 0.0,
        wall_density: float = 0.0,
        tol: float = 1e-4,
        max_nodes: int = 20_000,
        error_tol: float = 1e-9,
        order: int | None = None,
    ) -> dict[str, Any]:
        """One state: the `turgor chain` JSON keys (`cells`, `walls` as dicts of arrays);
        `order` 4 for the 4th-order outputs, 6 for MIRK6's, None (the default): 6 (for a
        chain at every error_tol; a single cell's None is 6 only when error_tol < 3e-8)."""
    def sweep(
        self,
        pressures: Sequence[float],
        couple: float = 0.0,
        force: tuple[float, float] = (0.0, 0.0),
        *,
        g: float = 0.0,
        content_density: float = 0.0,
        wall_density: float = 0.0,
        tol: float = 1e-4,
        max_nodes: int = 20_000,
        error_tol: float = 1e-9,
        order: int | None = None,
    ) -> dict[str, Any]:
        """Uniform pressures along one path: arrays over states ((states × N) per cell)."""

class Equilibrium:
    """A converged equilibrium (docs/model.md §5), with the model it was solved with."""

    @property
    def closure(self) -> ClosureName:
        """The closing relations solved."""
    @property
    def natural(self) -> NaturalName:
        """The natural curvature of the model solved (no effect with the paper's closure)."""
    @property
    def pressure(self) -> float:
        """𝒫 = p L̄/Ȳ."""
    @property
    def moment(self) -> float:
        """μ̂ = μ/(Ȳ L_L)."""
    @property
    def phi(self) -> float:
        """Lateral-wall angle φ (rad)."""
    @property
    def t_hat(self) -> float:
        """t̂ = t/L_L."""
    @property
    def w_hat(self) -> float:
        """ŵ = w/L̄."""
    @property
    def area_hat(self) -> float:
        """Â = area/(L_L L̄)."""
    @property
    def strain_max(self) -> float:
        """ε_max = max |α − 1| over both surface walls."""
    @property
    def kappa_eff_hat(self) -> float:
        """κ̂_eff = L_L κ_eff."""
    @property
    def b_eff_hat(self) -> float | None:
        """B̂_eff = B_eff/(Y L_L²/2), symmetric cells at zero moment only."""
    @property
    def error_estimate(self) -> float:
        """Estimated error (relative for ŵ, t̂, Â, B̂_eff; absolute for φ, κ̂_eff, ε_max)."""
    @property
    def p(self) -> float:
        """Pressure (Pa)."""
    @property
    def mu(self) -> float:
        """Applied moment per unit depth (N)."""
    @property
    def w(self) -> float:
        """Cell width (m)."""
    @property
    def t(self) -> float:
        """Lateral-wall length (m)."""
    @property
    def area(self) -> float:
        """Enclosed area per unit depth (m²)."""
    @property
    def kappa_eff(self) -> float:
        """Effective curvature 2 sin φ / w (1/m)."""
    @property
    def b_eff(self) -> float | None:
        """B_eff = (dκ_eff/dμ)⁻¹ at zero moment (N·m per unit depth)."""
    @property
    def k2d_hat(self) -> float | None:
        """K̂_2D = K_2D L̄/Ȳ (zero moment only)."""
    @property
    def k2d(self) -> float | None:
        """Effective bulk modulus K_2D = A (dA/dp)⁻¹ (Pa), zero moment only."""
    @property
    def y_eff_hat(self) -> float | None:
        """Ŷ_eff = Y_eff/Ȳ (zero moment only)."""
    @property
    def y_eff(self) -> float | None:
        """Effective stretching modulus Y_eff = w (dw/dτ)⁻¹ (N/m), zero moment only."""
    @property
    def tension(self) -> tuple[float, float]:
        """Horizontal forces (T₊, T₋) (N/m)."""
    @property
    def shear(self) -> tuple[float, float]:
        """Vertical forces (N₊, N₋) (N/m)."""
    @property
    def lateral_tension(self) -> float:
        """Lateral-wall tension T̃ (N/m)."""
    @property
    def nodes(self) -> int: ...
    @property
    def cell(self) -> Cell:
        """The cell as given to `solve` (its own `closure`/`natural` may be None: the model
        solved is `Equilibrium.closure`/`.natural`)."""
    def as_dict(self) -> dict[str, float]:
        """All scalar outputs (the CLI's JSON keys)."""
    def shape(self) -> dict[str, npt.NDArray[np.float64]]:
        """Wall profiles: top_/bottom_ s, x, z, theta, alpha, moment; left_/right_lateral (2×2)."""
    def svg(self, *, numbers: bool = True, width: float = 460.0) -> str:
        """The outline to scale with its key numbers and warnings, as SVG (the drawing of
        `turgor serve`); notebooks show it through _repr_svg_ / _repr_html_."""
    def _repr_svg_(self) -> str: ...
    def _repr_html_(self) -> str: ...

def solve(
    cell: Cell,
    pressure: float,
    moment: float = 0.0,
    *,
    tol: float = 1e-4,
    max_nodes: int = 20000,
    error_tol: float = 1e-9,
    order: int | None = None,
    closure: ClosureName | None = None,
    natural: NaturalName | None = None,
) -> Equilibrium:
    """Solve one equilibrium at pressure (Pa; 𝒫 for Cell.symmetric) and moment (N per unit
    depth). `error_tol` is the target of the reported error estimate (the mesh is bisected
    until it is met); `error_tol=3e-7` is 1.5-2x faster with errors still below 3e-7.
    `order`: 6 (MIRK6) or 4 (Lobatto IIIA) for the reported values; None: 6 when
    error_tol < 3e-8. `closure` ("paper" or "consistent") and `natural` ("flaccid" or
    "straight"; no effect with "paper") choose the model (docs/model.md §3); each one left
    None is the cell's (`Cell.from_config`), else the default ("paper", "flaccid"). Raises
    ValueError for bad input (naming the parameter; for `closure`/`natural`, the valid
    values) and ConvergenceError if the load is not reached."""

def sweep(
    cell: Cell,
    pressures: Sequence[float] | npt.NDArray[np.float64],
    moment: float = 0.0,
    *,
    tol: float = 1e-4,
    max_nodes: int = 20000,
    error_tol: float = 1e-9,
    order: int | None = None,
    closure: ClosureName | None = None,
    natural: NaturalName | None = None,
) -> dict[str, npt.NDArray[np.float64] | list[str]]:
    """Solve at each (non-decreasing) pressure along one continuation path, GIL released.
    `closure` and `natural` choose the model as in `solve`.
    Returns float64 arrays keyed like the CLI's CSV columns, and `status`: "ok" per row, or
    why the row has no equilibrium (with a moment: the moment lies beyond the fold of the
    loaded branch at that pressure; its values are then NaN). Raises ConvergenceError if the
    pressure continuation itself stops, or if no row has an equilibrium."""

def trace(
    cell: Cell,
    vary: VaryName,
    pressure: float,
    moment: float = 0.0,
    *,
    range: tuple[float, float] | None = None,
    direction: float = 1,
    max_points: int = 400,
    max_folds: int | None = None,
    tol: float = 1e-4,
    max_nodes: int = 20000,
    error_tol: float = 1e-9,
    order: int | None = None,
    closure: ClosureName | None = None,
    natural: NaturalName | None = None,
) -> dict[str, Any]:
    """Follow the equilibrium branch of `cell` through folds (pseudo-arclength continuation,
    docs/model.md §9; `turgor trace`) in the load `vary`: "moment" (μ̂ = μ/(Ȳ L_L) at the
    fixed `pressure`) or "pressure" (𝒫 at the fixed `moment`). The start is the state at
    `pressure` (Pa; 𝒫 for Cell.symmetric) and `moment` (N per unit depth; 𝒜μ̂ for
    Cell.symmetric), reached as `solve` reaches it. The first step changes the load by the
    sign of `direction` (+1 or -1). The trace ends when the dimensionless load (μ̂ or 𝒫, also
    for SI cells) leaves `range` (default (-1, 1) for the moment, (0, 1) for the pressure;
    it must contain the start), after `max_points` states (in [2, 100000], folds included)
    or after `max_folds` folds (>= 1; with the state past the last), or where the branch
    cannot be followed (then `complete` is False and `stop` says where and why). Model and
    solver keywords as in `solve`. The GIL is released; Ctrl-C raises KeyboardInterrupt.

    Returns a dict (the keys of `turgor trace --format json`), one entry per state in order
    of arclength:
      - float64 numpy columns as `sweep`'s: pressure (𝒫), moment (μ̂), phi, t_hat, w_hat,
        area_hat, strain_max, kappa_eff_hat, error_estimate, p, mu, w, t, area, kappa_eff,
        tension_top, tension_bottom, shear_top, shear_bottom, lateral_tension, nodes (no
        moduli: they are infinite at folds);
      - arclength (float64): the pseudo-arclength from the start;
      - unstable_directions (float64): the number of unstable directions under load control
        (consistent closure: 0 at the start, changing by one at each fold); NaN where it is
        undefined (the paper's closure has no energy) or could not be followed
        (`stability_note` says why). Compare with `== 0`, or `.astype(int)` once
        `stability_note is None`;
      - fold (list): "max"/"min" at a located fold of the load, else None;
      - warnings (list of lists of str): each state's validity checks;
    and `folds` (list of TraceFold: load_hat, point/index, kind, past_contact, warnings),
    `vary`, `stop` (why the trace ended), `complete` (bool) and `stability_note` (str or
    None). Raises ValueError for bad input (naming the parameter) and ConvergenceError if
    the start is not reached."""

@overload
def fold_moment(
    cell: Cell,
    pressure: float,
    *,
    details: Literal[False] = False,
    tol: float = 1e-4,
    max_nodes: int = 20000,
    error_tol: float = 1e-9,
    order: int | None = None,
    closure: ClosureName | None = None,
    natural: NaturalName | None = None,
) -> float | None: ...
@overload
def fold_moment(
    cell: Cell,
    pressure: float,
    *,
    details: Literal[True],
    tol: float = 1e-4,
    max_nodes: int = 20000,
    error_tol: float = 1e-9,
    order: int | None = None,
    closure: ClosureName | None = None,
    natural: NaturalName | None = None,
) -> FoldMomentDetails:
    """The fold moment of `cell` at `pressure` (Pa; 𝒫 for Cell.symmetric): μ̂ = μ/(Ȳ L_L) at
    the first fold of the branch from μ = 0 towards positive μ, the largest moment the cell
    carries on its natural branch (`turgor solve --fold-moment`, key `fold_moment_hat`),
    searched up to μ̂ = 1. Returns the float, or None if there is no fold there (or the
    branch leaves the admissible set first). `details=True` returns a dict instead, with
    `fold_moment_hat`, `fold_warnings`, `fold_moment_note` (why there is no fold) and
    `fold_state`. Model and solver keywords as in `solve`; the GIL is released; Ctrl-C
    raises KeyboardInterrupt."""

def theta_max(aspect: float) -> float:
    """Θ_max: root of sin Θ = 𝒜(π/2 − Θ) (paper eq. 7)."""

def flaccid_width(theta: float) -> float:
    """ŵ₀ = sin β/β, β = π/2 − Θ."""

def flaccid_area(theta: float, aspect: float) -> float:
    """Flaccid Â₀(Θ, 𝒜)."""

def flaccid_bending_modulus(
    theta: float, aspect: float, bending: float, *, closure: ClosureName = "paper"
) -> float:
    """Flaccid B̂_eff⁰(Θ, 𝒜, ℬ): the paper's closure (docs/asymptotics.md §1) or the
    consistent one (§1b, the same for both natural curvatures)."""

def turgid_bending_modulus(w0: float, t0: float, length: float, pressure: float) -> float:
    """Paper eq. (8) in consistent units."""

def turgid_bending_modulus_hat(w0_hat: float, t0_hat: float, aspect: float, pressure_hat: float) -> float:
    """Paper eq. (8) as B̂_eff of a symmetric cell."""

def membrane_limit(cell: Cell, pressure: float) -> dict[str, float]:
    """The membrane (turgid) limit: w, t, phi, radius_top, radius_bottom, kappa_eff, kappa_eff_hat."""

def flaccid_response(
    cell: Cell, *, closure: ClosureName | None = None, natural: NaturalName | None = None
) -> dict[str, float]:
    """kappa_eff, dkappa_dp, w, dw_dp at p = 0 (SI units); the model as in `solve`."""

def reciprocity(eq: Equilibrium) -> dict[str, float]:
    """Maxwell reciprocity at `eq` (docs/model.md §5): `darea_dmoment` (∂A/∂μ at fixed p),
    `drotation_dpressure` (∂(2φ)/∂p at fixed μ) and their `ratio`, exact derivatives of the
    discrete solution of the model `eq` was solved with (SI units; model units for
    Cell.symmetric). 1 to the solver's accuracy for the consistent closure, not for the
    paper's. At a symmetric cell without moment both sides vanish (the ratio is then
    meaningless)."""

def scan(
    cells: pandas.DataFrame | Mapping[str, Sequence[Any] | npt.NDArray[Any]],
    pressures: Sequence[float] | npt.NDArray[np.float64],
    *,
    moment: float = 0.0,
    client: Any = None,
    workers: int | None = None,
    executor: Literal["threads", "processes"] = "threads",
    batch_size: int | None = None,
    out: str | PathLike[str] | None = None,
    collect: bool = True,
    progress: bool = True,
    **options: Any,
) -> pandas.DataFrame | None:
    """Solve a table of cells (columns aspect, bending, theta [, moment]; or top_E, top_h,
    top_L, top_theta, bottom_…, lateral_E, lateral_h, lateral_L in SI units), one
    continuation path along `pressures` per row, on a thread pool (default), a process pool,
    or a Dask cluster (`client`: a dask.distributed.Client or an address). Returns a pandas
    DataFrame, one row per state: row, row_hash, the cell columns, every output of `sweep`
    and `status` ("ok" or why not: failures are rows, never a crashed scan). `out`: a
    Parquet directory written as tasks finish, resumed by a later call (rows already written
    are skipped). `**options` go to every `sweep` (tol, max_nodes, error_tol, order, ...).
    Needs pandas (and pyarrow for `out`, dask.distributed for `client`)."""
