//! The dimensionless chain model of a [`Chain`] and its flaccid state, where continuation
//! starts (`docs/model.md` §8).
//!
//! Every cell's flaccid shape is its periodic cell's ([`crate::flaccid`]): force-free circular
//! arcs between lateral walls of their relaxed length, the walls tilted by `±φ₀` in the
//! cell's frame. Placed one after another from the clamped wall 0, cell `j`'s frame is rotated
//! by `ρ_j = φ_{j−1} − φ₀` and `φ_j = φ_{j−1} − 2φ₀`. With the walls' natural curvature the
//! arcs' (`natural = flaccid`) this is the chain's stress-free state; with straight walls it
//! is the first guess of a Newton solve.

use super::model::{ChainLoads, ChainModel, ChainRod, ChainWall, NX, NZ, ROD_STATES};
use super::{Chain, ChainLoad};
use crate::error::{Error, InputError};
use crate::flaccid::{flaccid_state, natural_curvatures, sinc};
use crate::model::CellModel;
use crate::rod::Rod;
use crate::walls::Load;
use std::f64::consts::FRAC_PI_2;
use turgor_bvp::multiseg::MultiSolution;
use turgor_bvp::Solution;

/// The flaccid geometry of one cell in its own frame, lengths over the chain's `L̄`.
struct CellShape {
    /// Width between the lateral walls' centres.
    w: f64,
    /// Tilt `φ₀` of its left wall in its frame (the right one's is `−φ₀`).
    phi: f64,
    /// The walls' natural curvatures `κ L̄` (top, bottom).
    natural: [f64; 2],
}

fn cell_shape(chain: &Chain, j: usize) -> Result<CellShape, Error> {
    let cell = chain.periodic_cell(j);
    let model = CellModel::new(&cell, &Load::default());
    let state = flaccid_state(&model).ok_or_else(|| {
        InputError::Config(format!(
            "cell {}: the flaccid cell does not close (no lateral-wall angle |φ| < π/2 fits \
             these wall lengths and angles)",
            j + 1
        ))
    })?;
    // The periodic cell's units are its own L̄; the chain's the first cell's.
    let to_chain = cell.mean_length() / chain.mean_length();
    let kappa = natural_curvatures(&model, &state, chain.cells[j].natural);
    Ok(CellShape {
        w: state.w * to_chain,
        phi: state.phi,
        natural: kappa.map(|k| k / to_chain),
    })
}

/// The dimensionless model of `chain` under `load` (both validated).
pub(crate) fn chain_model(chain: &Chain, load: &ChainLoad) -> Result<ChainModel, Error> {
    let lref = chain.mean_length();
    let yref = chain.mean_stretching_modulus();
    let g = &load.gravity;
    let mut rods = Vec::with_capacity(2 * chain.len());
    for (j, c) in chain.cells.iter().enumerate() {
        let shape = cell_shape(chain, j)?;
        for (k, (wall, sigma)) in [(&c.top, 1.0), (&c.bottom, -1.0)].into_iter().enumerate() {
            let y = wall.stretching_modulus() / yref;
            rods.push(ChainRod {
                rod: Rod {
                    sigma,
                    scale: wall.length / lref,
                    stretching: y,
                    bending: y * wall.bending_parameter() * (wall.length / lref).powi(2),
                    natural: shape.natural[k],
                },
                clamp_angle: wall.clamp_angle,
                // ρ_w h g per unit reference length, over Ȳ/L̄.
                weight: g.wall_density * wall.thickness * g.acceleration * lref / yref,
            });
        }
    }
    let walls = chain
        .walls
        .iter()
        .map(|w| ChainWall {
            length: w.length / lref,
            stretching: w.stretching_modulus() / yref,
            weight: g.wall_density * w.thickness * w.length * g.acceleration / yref,
        })
        .collect();
    let loads = ChainLoads {
        pressures: load.pressures.iter().map(|p| p * lref / yref).collect(),
        couple: load.couple / (yref * lref),
        force: load.force.map(|f| f / yref),
        gravity: g.content_density * g.acceleration * lref * lref / yref,
        weights: if g.wall_density * g.acceleration > 0.0 {
            1.0
        } else {
            0.0
        },
    };
    Ok(ChainModel::new(rods, walls, loads))
}

/// The flaccid chain on meshes of `nodes` nodes per rod: the cells' flaccid arcs placed from
/// the clamped wall (module documentation).
pub(crate) fn flaccid_chain(
    chain: &Chain,
    model: &ChainModel,
    nodes: usize,
) -> Result<MultiSolution, Error> {
    let n = chain.len();
    let ll = model.walls[0].length;
    let mesh: Vec<f64> = (0..nodes).map(|i| i as f64 / (nodes - 1) as f64).collect();
    let mut globals = vec![0.0; 4 * (n + 1)];
    globals[3] = ll;
    let (mut c, mut phi) = ([0.0f64, 0.0f64], 0.0f64);
    let mut segments = Vec::with_capacity(2 * n);
    for j in 0..n {
        let shape = cell_shape(chain, j)?;
        let rho = phi - shape.phi;
        let next_phi = phi - 2.0 * shape.phi;
        let next_c = [c[0] + shape.w * rho.cos(), c[1] + shape.w * rho.sin()];
        let d = [-phi.sin(), phi.cos()];
        for (k, sign) in [(0, 1.0), (1, -1.0)] {
            let cr = &model.rods[2 * j + k];
            // Positions from the cell's left wall's centre (docs: `chain::model`).
            let start = [sign * 0.5 * ll * d[0], sign * 0.5 * ll * d[1]];
            // θ from the clamp angle at wall j: top ψ − Θ, bottom ψ − π + Θ, turning by
            // −σ (π − 2Θ) − 2φ₀ over the wall (the flaccid arc).
            let theta = cr.clamp_angle;
            let sigma = cr.rod.sigma;
            let th0 = FRAC_PI_2
                + phi
                + if sigma > 0.0 {
                    -theta
                } else {
                    theta - std::f64::consts::PI
                };
            let turn = -sigma * (std::f64::consts::PI - 2.0 * theta) - 2.0 * shape.phi;
            let len = cr.rod.scale;
            let kappa = turn / len;
            let mut y = Vec::with_capacity(nodes * ROD_STATES);
            for &s in &mesh {
                let arc = s * len;
                // ∫₀ˢ (cos, sin)(θ₀ + κu) du = S sinc(κS/2) (cos, sin)(θ₀ + κS/2)
                let half = arc * sinc(0.5 * kappa * arc);
                let mid = th0 + 0.5 * kappa * arc;
                y.extend_from_slice(&[
                    start[0] + half * mid.cos(),
                    start[1] + half * mid.sin(),
                    th0 + kappa * arc,
                    cr.rod.bending * (kappa - cr.rod.natural),
                    0.0,
                    0.0,
                ]);
            }
            segments.push(
                Solution::guess(mesh.clone(), y, vec![], ROD_STATES)
                    .expect("the flaccid chain's meshes are valid"),
            );
        }
        let i = j + 1;
        globals[4 * i..4 * i + 4].copy_from_slice(&[
            next_c[0] - c[0],
            next_c[1] - c[1],
            next_phi,
            ll,
        ]);
        c = next_c;
        phi = next_phi;
    }
    Ok(MultiSolution::new(segments, globals))
}

/// The periodic cell of a uniform chain of at least two cells, as a chain of one cell: its
/// cell, between two halves of its shared wall (each cell of a periodic row owns half of each
/// wall it shares: a double shared wall's half is an end wall, a single one's half its
/// thickness). `None` unless all cells are alike, the end walls alike and the shared walls
/// alike. Under a uniform pressure the chain's interior cells are this cell's copies, exactly
/// for double shared walls (docs/model.md §8.6), and approach it away from the ends for
/// single ones: the start of [`tiled_chain`].
pub(crate) fn periodic_chain(chain: &Chain) -> Option<Chain> {
    let n = chain.len();
    let (first, end, inner) = (chain.cells.first()?, chain.walls[0], *chain.walls.get(1)?);
    let uniform = n >= 2
        && chain.cells.iter().all(|c| c == first)
        && chain.walls[n] == end
        && chain.walls[1..n].iter().all(|w| *w == inner);
    let half = crate::walls::LateralWall {
        thickness: 0.5 * inner.thickness,
        ..inner
    };
    uniform.then(|| Chain {
        cells: vec![*first],
        walls: vec![half, half],
    })
}

/// The state of a uniform `n`-cell chain made of copies of the one-cell chain's state `one`
/// (on its meshes): cell `j` is cell 1 turned by `j φ₁` (φ₁ its right wall's tilt) about its
/// left wall's centre — positions, tangent angles and forces turned, moments and wall lengths
/// as they are; the clamp's reaction is cell 1's.
pub(crate) fn tiled_chain(one: &MultiSolution, n: usize) -> MultiSolution {
    let g = &one.globals;
    let (dc, phi1, t1) = ([g[4], g[5]], g[6], g[7]);
    let mut globals = Vec::with_capacity(4 * (n + 1));
    globals.extend_from_slice(&g[..4]);
    let mut segments = Vec::with_capacity(2 * n);
    for j in 0..n {
        let rho = j as f64 * phi1;
        let (s, c) = rho.sin_cos();
        let turn = |v: &[f64]| [c * v[0] - s * v[1], s * v[0] + c * v[1]];
        for rod in &one.segments[..2] {
            let mut y = rod.y.clone();
            for node in y.chunks_exact_mut(ROD_STATES) {
                let [x, z] = turn(&node[..2]);
                let [nx, nz] = turn(&node[NX..NZ + 1]);
                node[0] = x;
                node[1] = z;
                node[2] += rho;
                node[NX] = nx;
                node[NZ] = nz;
            }
            segments.push(
                Solution::guess(rod.x.clone(), y, vec![], ROD_STATES)
                    .expect("a solved chain's meshes are valid"),
            );
        }
        let [dx, dz] = turn(&dc);
        globals.extend_from_slice(&[dx, dz, rho + phi1, t1]);
    }
    MultiSolution::new(segments, globals)
}
