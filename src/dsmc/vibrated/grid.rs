//! Choice of the collision grid and time step of the vibrated gas.
//!
//! Given `dz` and `dt`, the grid has ceil(20/dz) cells (at most `max_cells`). Otherwise the
//! first half of the burn-in runs on a conservative grid (dz0 = cell_mfp/(8 c_d Nz), a guess of
//! cell_mfp times the smallest mean free path, and dt0 = collision_prob/(4 b_d Nz)); its second
//! half measures the densest cell, n_max sigma^(d-1), and the largest collision frequency per
//! particle, nu_max (cells with at least 100 particle-steps). Then dz = cell_mfp l_min with
//! l_min = 1/(c_d n_max) the hard-sphere mean free path ([`super::mfp_constant`]), dt = collision_prob/nu_max (at most 10 dz0), and the grid top is 1.5 times
//! the height below which 99.9% of the particles were found (at most `max_cells` cells).

use super::estimators::Sums;
use super::gas::{Gas, Params};
use super::{Grid, VibratedConfig};
use crate::model::basis::kernel_hemisphere;
use rayon::prelude::*;

/// The grid, the burn-in time left after choosing it, and the steps spent.
pub(super) struct GridChoice {
    /// The grid and time step of the rest of the run.
    pub grid: Grid,
    /// Burn-in time still to run on that grid.
    pub burn_left: f64,
    /// Steps per replica spent on the choice.
    pub steps: usize,
}

/// Grid with `cells = ceil(height/dz)` cells (clamped to 1..=max_cells).
fn grid_of(dz: f64, dt: f64, height: f64, max_cells: usize) -> Grid {
    let cells = ((height / dz).ceil() as usize).clamp(1, max_cells);
    Grid {
        dz,
        cells,
        z_top: cells as f64 * dz,
        dt,
    }
}

/// Choose the grid (module docs), advancing the replicas through the first half of the
/// burn-in when it is chosen automatically.
pub(super) fn choose<const D: usize>(
    cfg: &VibratedConfig,
    gases: &mut [Gas<D>],
    params: &(dyn Fn(f64) -> Params + Sync),
) -> GridChoice {
    if let (Some(dz), Some(dt)) = (cfg.dz, cfg.dt) {
        return GridChoice {
            grid: grid_of(dz, dt, 20.0, cfg.max_cells),
            burn_left: cfg.burn_in,
            steps: 0,
        };
    }
    let n = cfg.particles;
    // guesses: densest n sigma^(d-1) ~ 8 Nz, collision frequency ~ 4 b_d Nz
    let cd = super::mfp_constant(D).unwrap_or(2.0);
    let dz0 = cfg.dz.unwrap_or(cfg.cell_mfp / (8.0 * cd * cfg.nz));
    let dt0 = cfg
        .dt
        .unwrap_or(cfg.collision_prob / (4.0 * kernel_hemisphere(D) * cfg.nz));
    let g0 = grid_of(dz0, dt0, 20.0, cfg.max_cells);
    let half = ((0.5 * cfg.burn_in / dt0).ceil() as usize).max(2);
    let p0 = params(dz0);
    let sums: Vec<Sums> = gases
        .par_iter_mut()
        .map(|g| {
            g.run(&g0, &p0, half / 2, None, usize::MAX);
            let mut s = vec![Sums::new(g0.cells)];
            g.run(&g0, &p0, half - half / 2, Some(&mut s), usize::MAX);
            s.pop().unwrap_or_default()
        })
        .collect();
    let mut tot = Sums::new(g0.cells);
    for s in &sums {
        tot.add(s);
    }
    let norm = tot.density_norm(cfg.nz, n);
    let mut nmax: f64 = 0.0;
    let mut numax: f64 = 0.0;
    let total_count: f64 = tot.above_top + tot.cells.iter().map(|c| c.count).sum::<f64>();
    let mut below = 0.0;
    let mut z999 = g0.z_top;
    let mut found = false;
    for (c, cell) in tot.cells.iter().enumerate() {
        let cnt = cell.count;
        nmax = nmax.max(norm * cnt / dz0);
        if cnt >= 100.0 {
            numax = numax.max(2.0 * cell.collisions / (cnt * dt0));
        }
        below += cnt;
        if !found && below >= 0.999 * total_count {
            z999 = (c + 1) as f64 * dz0;
            found = true;
        }
    }
    let dz = cfg.dz.unwrap_or(cfg.cell_mfp / (cd * nmax.max(1e-12)));
    let dt = cfg
        .dt
        .unwrap_or(cfg.collision_prob / numax.max(1e-12))
        .min(10.0 * dz0);
    GridChoice {
        grid: grid_of(dz, dt, 1.5 * z999, cfg.max_cells),
        burn_left: cfg.burn_in - half as f64 * dt0,
        steps: half,
    }
}
