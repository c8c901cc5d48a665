//! DSMC of the open granular gas under gravity heated from below (the steady state of section 5
//! of Brey & Ruiz-Montero, "Heat flux in a granular gas").
//!
//! Units: m = g = sigma = 1 and T_w = 1 (thermal wall) or m V_w^2 = 1 (sawtooth wall), so
//! lengths are in T_w/(m g), times in sqrt(T_w/m)/g. The gas is homogeneous in the d-1
//! transverse directions; a simulated particle carries its height z and d velocity components
//! (the last one v_z) and stands for Nz W^(d-1)/(N sigma^(d-1)) physical ones, where
//! Nz = int n sigma^(d-1) dz is the column density (the seed's Nz = N sigma/W for disks).
//!
//! One time step dt: (i) free flight under gravity, z += v_z t - t^2/2, v_z -= t, solved exactly
//! to every wall crossing; (ii) the wall at z = 0 re-emits the particle, thermal: from the
//! flux-weighted Maxwellian at T_w (v_z = sqrt(-2 T_w ln u), tangential components normal with
//! variance T_w), sawtooth: v_z' = 2 V_w - v_z; (iii) counting sort into cells of height dz
//! (particles above z_top = cells dz fly without collisions: the open top); (iv) in each cell
//! with n_c particles, floor(lambda + u) candidate pairs with
//! lambda = n_c (n_c - 1)/2 (Nz b_d/(N dz)) g_max dt, g_max = 2 max |v| in the cell, each accepted
//! with probability |g|/g_max (the per-pair rate sigma^(d-1) b_d |g| / cell volume) and collided
//! as in [`crate::dsmc::scatter`]. A particle may collide several times in a step.
//!
//! With `dz`, `dt` not given, a first half of the burn-in on a conservative grid measures the
//! densest cell and the largest collision frequency; then dz = `cell_mfp` l_min
//! (l = 1/(n sigma^(d-1))) and dt = `collision_prob` / nu_max, and z_top is 1.5 times the
//! height below which 99.9% of the particles were found (at most `max_cells` cells).
//!
//! Measured: cell averages n(z), T(z) = m <|V|^2>/d, q_z(z) = n <(m/2)|V|^2 V_z> (V = v - u),
//! the injected power (energy gained at the wall per unit time and transverse area) and the
//! collisional loss (1 - alpha^2) m (s.g)^2/4 per collision. T0 is the measured gas temperature
//! in the lowest cell (the gas at the wall; not T_w, which differs by the wall's temperature
//! jump). Scaled profiles use z~ = z m g/T0, n~ = n sigma^(d-1) T0/(m g), T~ = T/T0,
//! q~ = q/(kappa0(T0) m g) with kappa0(T) = kappa~0 sqrt(2T/m)/sigma^(d-1). At the temperature
//! minimum (of a least-squares cubic in z fitted to T over the coldest cell and [`FIT_HALF`]
//! cells on each side; q_z there from a cubic fitted to ln q_z over the same cells, since q_z
//! falls by tens of per cent per cell) the heat flux gives mu* = q_z(z_m) sigma^(d-1)/(kappa~0 v0(T_m) m g), v0 = sqrt(2T/m).
//! Error bars: jackknife over blocks (chunks of the run merged to at least ten integrated
//! autocorrelation times of the kinetic energy and the centre of mass), all replicas together.

// Velocity components are updated in lock-step across several arrays: index loops are clearer.
#![allow(clippy::needless_range_loop)]

use super::stats::{jackknife, tau_int, Estimate, BLOCK_TAUS, MIN_BLOCKS};
use super::{check_particles, check_positive, scatter, streams, Stream};
use crate::error::{Result, SonineError};
use crate::model::basis::kernel_hemisphere;
use crate::model::{check_alpha, check_dim};
use rayon::prelude::*;
use serde::Serialize;

/// Energy-injecting bottom wall.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub enum Wall {
    /// Re-emission from the flux-weighted Maxwellian at T_w = 1.
    Thermal,
    /// Sawtooth vibration in the small-amplitude limit: v_z' = 2 V_w - v_z, V_w = 1.
    Sawtooth,
}

/// Parameters of a vibrated-gas run (units of the module docs).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct VibratedConfig {
    /// Dimension (2 or 3).
    pub d: usize,
    /// Coefficient of normal restitution in (0, 1].
    pub alpha: f64,
    /// Column density Nz = int n sigma^(d-1) dz (> 0).
    pub nz: f64,
    /// Wall model.
    pub wall: Wall,
    /// Simulated particles per replica (>= 2).
    pub particles: usize,
    /// Independent replicas (run in parallel).
    pub replicas: usize,
    /// Measured time.
    pub time: f64,
    /// Burn-in time (the first half also sets the grid when `dz`, `dt` are not given).
    pub burn_in: f64,
    /// Random seed.
    pub seed: u64,
    /// Cell height; None: cell_mfp times the smallest mean free path.
    pub dz: Option<f64>,
    /// Time step; None: collision_prob / (largest collision frequency per particle).
    pub dt: Option<f64>,
    /// Automatic cell height in units of the smallest mean free path.
    pub cell_mfp: f64,
    /// Automatic time step: largest collision probability per particle and step.
    pub collision_prob: f64,
    /// Largest number of cells (the grid top is lowered to respect it).
    pub max_cells: usize,
    /// Chunks per replica the run is cut into for the error analysis.
    pub chunks: usize,
    /// Largest number of bins of the reported profiles (cells are merged for output).
    pub profile_bins: usize,
}

impl Default for VibratedConfig {
    fn default() -> Self {
        VibratedConfig {
            d: 2,
            alpha: 0.9,
            nz: 7.0,
            wall: Wall::Thermal,
            particles: 10_000,
            replicas: 4,
            time: 200.0,
            burn_in: 100.0,
            seed: 1,
            dz: None,
            dt: None,
            cell_mfp: 0.25,
            collision_prob: 0.1,
            max_cells: 4000,
            chunks: 40,
            profile_bins: 400,
        }
    }
}

impl VibratedConfig {
    /// Check every parameter; typed errors for bad input.
    pub fn validate(&self) -> Result<()> {
        check_dim(self.d)?;
        check_alpha(self.alpha)?;
        check_positive("nz", self.nz)?;
        check_particles(self.particles)?;
        if self.replicas == 0 || self.replicas > 4096 {
            return Err(SonineError::InvalidParameter(format!(
                "replicas must be in 1..=4096, got {}",
                self.replicas
            )));
        }
        check_positive("time", self.time)?;
        if !(self.burn_in.is_finite() && self.burn_in >= 0.0) {
            return Err(SonineError::InvalidParameter(format!(
                "burn-in must be finite and >= 0, got {}",
                self.burn_in
            )));
        }
        if (self.dz.is_none() || self.dt.is_none()) && self.burn_in <= 0.0 {
            return Err(SonineError::InvalidParameter(
                "the automatic grid needs a positive burn-in (or give both dz and dt)".into(),
            ));
        }
        if let Some(x) = self.dz {
            check_positive("dz", x)?;
        }
        if let Some(x) = self.dt {
            check_positive("dt", x)?;
        }
        check_positive("cell size in mean free paths", self.cell_mfp)?;
        check_positive("collision probability per step", self.collision_prob)?;
        if self.collision_prob > 1.0 {
            return Err(SonineError::InvalidParameter(format!(
                "collision probability per step must be <= 1, got {}",
                self.collision_prob
            )));
        }
        if !(8..=1_000_000).contains(&self.max_cells) {
            return Err(SonineError::InvalidParameter(format!(
                "max cells must be in 8..=1000000, got {}",
                self.max_cells
            )));
        }
        if !(2..=10_000).contains(&self.chunks) || self.profile_bins == 0 {
            return Err(SonineError::InvalidParameter(format!(
                "chunks must be in 2..=10000 and profile bins positive, got {} and {}",
                self.chunks, self.profile_bins
            )));
        }
        Ok(())
    }
}

/// The collision grid and time step.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Grid {
    /// Cell height.
    pub dz: f64,
    /// Number of cells.
    pub cells: usize,
    /// Top of the grid (no collisions above).
    pub z_top: f64,
    /// Time step.
    pub dt: f64,
}

/// Per-cell accumulated sums: count, sum v_z, sum |v|^2, sum v_z^2, sum |v|^2 v_z, collisions.
const PER_CELL: usize = 6;
/// Header of a sums vector: steps, injected, dissipated, particle-steps above the grid.
const HEAD: usize = 4;

/// Cells on each side of the coldest cell used in the fits at the temperature minimum.
pub const FIT_HALF: usize = 5;

/// Half-widths (cells) of the alternative fit windows at the minimum.
pub const WINDOW_HALVES: [usize; 5] = [3, 4, 5, 6, 7];

/// One point of a profile with its jackknife error.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct ProfilePoint {
    /// Bin centre.
    pub z: f64,
    /// Lower edge of the bin.
    pub z_lo: f64,
    /// Upper edge of the bin.
    pub z_hi: f64,
    /// Number density n sigma^(d-1).
    pub n: f64,
    /// Its error.
    pub n_err: Option<f64>,
    /// Temperature.
    pub t: f64,
    /// Its error.
    pub t_err: Option<f64>,
    /// Heat flux q_z.
    pub q: f64,
    /// Its error.
    pub q_err: Option<f64>,
}

/// How the run was cut into blocks.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct VibratedBlocking {
    /// Largest integrated autocorrelation time (in time units) of the kinetic energy and the
    /// centre of mass height over the replicas.
    pub tau_int: f64,
    /// Duration of one block (time units).
    pub block_time: f64,
    /// Number of blocks (all replicas).
    pub blocks: usize,
    /// True when fewer than the wanted blocks of ten autocorrelation times were available.
    pub short: bool,
}

/// Result of a vibrated-gas run. Profiles in simulation units (module docs) and scaled with T0.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct VibratedRun {
    /// The parameters.
    pub config: VibratedConfig,
    /// Grid and time step used for the measurement.
    pub grid: Grid,
    /// Profile in simulation units (m = g = sigma = T_w = 1).
    pub profile: Vec<ProfilePoint>,
    /// Profile in the scaled units z~, n~, T~, q~ (T0 = gas temperature at the wall).
    pub scaled: Vec<ProfilePoint>,
    /// T0: gas temperature in the lowest cell.
    pub t0: Estimate,
    /// Height of the temperature minimum (simulation units).
    pub z_m: Estimate,
    /// Temperature minimum (simulation units).
    pub t_m: Estimate,
    /// z~_m = z_m m g/T0.
    pub z_m_scaled: Estimate,
    /// T~_m = T_m/T0.
    pub t_m_scaled: Estimate,
    /// Heat flux at z_m (simulation units).
    pub q_m: Estimate,
    /// mu* = q(z_m) sigma^(d-1)/(kappa~0 v0(T_m) m g) at the minimum of the cubic fit of T
    /// over the coldest cell +- [`FIT_HALF`] cells.
    pub mu_star: Estimate,
    /// The same with the other half-widths of [`WINDOW_HALVES`] (half-width, estimate): their
    /// spread is a systematic error of locating z_m where q falls steeply.
    pub mu_star_windows: Vec<(usize, Estimate)>,
    /// mu* as the intercept at T' = 0 of the straight line
    /// q/(kappa0(T) m g) = mu* - (kappa* - mu*) T'/(m g) (Navier-Stokes) fitted over the window.
    pub mu_star_regression: Estimate,
    /// kappa* from the slope of that line (Navier-Stokes check: differs from the transport
    /// kappa* where the profile is not Navier-Stokes-like).
    pub kappa_star_regression: Estimate,
    /// Heights of the cells used in the fit at the minimum.
    pub fit_window: [f64; 2],
    /// Injected power per unit transverse area sigma^(d-1) (simulation units).
    pub power_injected: Estimate,
    /// Collisional loss per unit transverse area.
    pub power_dissipated: Estimate,
    /// (injected - dissipated)/injected.
    pub imbalance: Estimate,
    /// |E(end) - E(start) - (injected - dissipated)| / injected over the measurement: rounding
    /// of the exact energy bookkeeping.
    pub bookkeeping_residual: f64,
    /// Largest dz / l (l = 1/(n sigma^(d-1)), densest cell).
    pub dz_over_mfp: f64,
    /// Largest collision probability per particle and step, nu_max dt.
    pub collision_prob_max: f64,
    /// Fraction of particle-steps above the grid top.
    pub fraction_above_top: f64,
    /// Collisions per particle during the measurement (all replicas, average).
    pub collisions_per_particle: f64,
    /// Error analysis.
    pub blocking: VibratedBlocking,
    /// Steps per replica (burn-in included).
    pub steps: usize,
    /// Wall time, seconds (not reproducible).
    pub elapsed_s: f64,
}

/// Measurement of one replica: chunk sums, the recorded series (kinetic energy per particle,
/// mean height), the energy bookkeeping residual and the injected energy.
struct ReplicaOut {
    chunks: Vec<Vec<f64>>,
    kinetic: Vec<f64>,
    height: Vec<f64>,
    bookkeeping: f64,
    injected: f64,
}

struct Params {
    beta: f64,
    coef: f64,
    rate: f64,
    wall: Wall,
}

struct Gas<const D: usize> {
    z: Vec<f64>,
    v: [Vec<f64>; D],
    zs: Vec<f64>,
    vs: [Vec<f64>; D],
    cell: Vec<u32>,
    start: Vec<usize>,
    pos: Vec<usize>,
    rng: Stream,
    injected: f64,
    dissipated: f64,
}

impl<const D: usize> Gas<D> {
    fn new(n: usize, mut rng: Stream) -> Self {
        let mut z = Vec::with_capacity(n);
        let mut v: [Vec<f64>; D] = std::array::from_fn(|_| Vec::with_capacity(n));
        for _ in 0..n {
            z.push(2.0 * rng.uniform());
            for vk in v.iter_mut() {
                vk.push(rng.normal_pair().0);
            }
        }
        Gas {
            zs: z.clone(),
            vs: v.clone(),
            z,
            v,
            cell: vec![0; n],
            start: Vec::new(),
            pos: Vec::new(),
            rng,
            injected: 0.0,
            dissipated: 0.0,
        }
    }

    fn energy(&self) -> f64 {
        let mut e = self.z.iter().sum::<f64>();
        for vk in &self.v {
            e += 0.5 * vk.iter().map(|x| x * x).sum::<f64>();
        }
        e
    }

    /// Re-emit particle i at the wall; returns the kinetic energy gained.
    #[inline]
    fn wall(&mut self, i: usize, vz_in: f64, wall: Wall) -> f64 {
        let mut before = vz_in * vz_in;
        let mut after;
        match wall {
            Wall::Thermal => {
                let u = 1.0 - self.rng.uniform();
                let vz = (-2.0 * u.ln()).sqrt();
                after = vz * vz;
                for k in 0..D - 1 {
                    let x = self.rng.normal_pair().0;
                    before += self.v[k][i] * self.v[k][i];
                    after += x * x;
                    self.v[k][i] = x;
                }
                self.v[D - 1][i] = vz;
            }
            Wall::Sawtooth => {
                let vz = 2.0 - vz_in;
                after = vz * vz;
                self.v[D - 1][i] = vz;
            }
        }
        0.5 * (after - before)
    }

    fn flight(&mut self, dt: f64, wall: Wall) {
        for i in 0..self.z.len() {
            let mut z = self.z[i];
            let mut vz = self.v[D - 1][i];
            let mut left = dt;
            loop {
                let zn = z + vz * left - 0.5 * left * left;
                if zn >= 0.0 {
                    self.z[i] = zn;
                    self.v[D - 1][i] = vz - left;
                    break;
                }
                // positive root of z + vz t - t^2/2 = 0, without cancellation
                let r = (vz * vz + 2.0 * z).sqrt();
                let t = if vz >= 0.0 {
                    vz + r
                } else {
                    2.0 * z / (r - vz)
                };
                let t = t.min(left);
                let gained = self.wall(i, vz - t, wall);
                self.injected += gained;
                z = 0.0;
                vz = self.v[D - 1][i];
                left -= t;
            }
        }
    }

    fn sort(&mut self, grid: &Grid) {
        let nc = grid.cells;
        self.start.clear();
        self.start.resize(nc + 2, 0);
        let inv = 1.0 / grid.dz;
        for i in 0..self.z.len() {
            let c = ((self.z[i] * inv) as usize).min(nc);
            self.cell[i] = c as u32;
            self.start[c + 1] += 1;
        }
        for c in 0..=nc {
            self.start[c + 1] += self.start[c];
        }
        // scatter into the scratch arrays, using start[c] as the running position
        self.pos.clear();
        self.pos.extend_from_slice(&self.start);
        for i in 0..self.z.len() {
            let c = self.cell[i] as usize;
            let p = self.pos[c];
            self.pos[c] += 1;
            self.zs[p] = self.z[i];
            for k in 0..D {
                self.vs[k][p] = self.v[k][i];
            }
        }
        std::mem::swap(&mut self.z, &mut self.zs);
        std::mem::swap(&mut self.v, &mut self.vs);
    }

    /// Collisions in every cell; the number per cell is added to `sums` when given.
    fn collide(&mut self, grid: &Grid, p: &Params, mut sums: Option<&mut [f64]>) {
        for c in 0..grid.cells {
            let (a, b) = (self.start[c], self.start[c + 1]);
            let nc = b - a;
            if nc < 2 {
                continue;
            }
            let mut vmax2: f64 = 0.0;
            for i in a..b {
                let mut s = 0.0;
                for vk in &self.v {
                    s += vk[i] * vk[i];
                }
                vmax2 = vmax2.max(s);
            }
            let mut gmax = 2.0 * vmax2.sqrt();
            let lam = 0.5 * (nc * (nc - 1)) as f64 * p.rate * gmax * grid.dt;
            let cand = (lam + self.rng.uniform()) as u64;
            let mut hits = 0u64;
            for _ in 0..cand {
                let i = a + self.rng.index(nc);
                let mut j = a + self.rng.index(nc - 1);
                if j >= i {
                    j += 1;
                }
                let mut g = [0.0; D];
                let mut g2 = 0.0;
                for k in 0..D {
                    g[k] = self.v[k][i] - self.v[k][j];
                    g2 += g[k] * g[k];
                }
                let u = self.rng.uniform() * gmax;
                if g2 <= u * u {
                    continue;
                }
                let (h, gs2) = scatter::<D>(&g, g2, &mut self.rng);
                let (mut s1, mut s2) = (0.0, 0.0);
                for k in 0..D {
                    let x = self.v[k][i] - p.beta * h[k];
                    let y = self.v[k][j] + p.beta * h[k];
                    self.v[k][i] = x;
                    self.v[k][j] = y;
                    s1 += x * x;
                    s2 += y * y;
                }
                self.dissipated += p.coef * gs2;
                hits += 1;
                let s: f64 = s1.max(s2);
                if s > vmax2 {
                    vmax2 = s;
                    gmax = 2.0 * vmax2.sqrt();
                }
            }
            if let Some(s) = sums.as_mut() {
                s[HEAD + PER_CELL * c + 5] += hits as f64;
            }
        }
    }

    /// Add the current state to a sums vector (layout HEAD + PER_CELL * cells).
    fn accumulate(&self, grid: &Grid, s: &mut [f64]) {
        s[0] += 1.0;
        for c in 0..grid.cells {
            let o = HEAD + PER_CELL * c;
            for i in self.start[c]..self.start[c + 1] {
                let vz = self.v[D - 1][i];
                let mut v2 = 0.0;
                for vk in &self.v {
                    v2 += vk[i] * vk[i];
                }
                s[o] += 1.0;
                s[o + 1] += vz;
                s[o + 2] += v2;
                s[o + 3] += vz * vz;
                s[o + 4] += v2 * vz;
            }
        }
        s[3] += (self.start[grid.cells + 1] - self.start[grid.cells]) as f64;
    }

    /// Run `steps` steps, accumulating into `sums` (chunked) when given; returns the recorded
    /// series (kinetic energy per particle, mean height) every `rec` steps.
    fn run(
        &mut self,
        grid: &Grid,
        p: &Params,
        steps: usize,
        mut sums: Option<&mut [Vec<f64>]>,
        rec: usize,
    ) -> (Vec<f64>, Vec<f64>) {
        let mut ek = Vec::new();
        let mut zc = Vec::new();
        let chunks = sums.as_ref().map(|s| s.len()).unwrap_or(1);
        for step in 0..steps {
            let (inj0, dis0) = (self.injected, self.dissipated);
            self.flight(grid.dt, p.wall);
            self.sort(grid);
            let k = (step * chunks / steps).min(chunks - 1);
            self.collide(grid, p, sums.as_mut().map(|s| &mut s[k][..]));
            if let Some(s) = sums.as_mut() {
                let sk = &mut s[k];
                self.accumulate(grid, sk);
                sk[1] += self.injected - inj0;
                sk[2] += self.dissipated - dis0;
            }
            if step % rec == 0 {
                let n = self.z.len() as f64;
                let mut e = 0.0;
                for vk in &self.v {
                    e += vk.iter().map(|x| x * x).sum::<f64>();
                }
                ek.push(0.5 * e / n);
                zc.push(self.z.iter().sum::<f64>() / n);
            }
        }
        (ek, zc)
    }
}

/// Least-squares line y = a + b x.
fn linear_fit(x: &[f64], y: &[f64]) -> Option<(f64, f64)> {
    let n = x.len() as f64;
    let mx = x.iter().sum::<f64>() / n;
    let my = y.iter().sum::<f64>() / n;
    let sxx: f64 = x.iter().map(|v| (v - mx) * (v - mx)).sum();
    let sxy: f64 = x.iter().zip(y).map(|(a, b)| (a - mx) * (b - my)).sum();
    if sxx.is_nan() || sxx <= 0.0 {
        return None;
    }
    let b = sxy / sxx;
    Some((my - b * mx, b))
}

/// Least-squares polynomial y = sum_k c_k x^k, k < K (x centred by the caller), by Gaussian
/// elimination with partial pivoting on the normal equations.
fn poly_fit<const K: usize>(x: &[f64], y: &[f64]) -> Option<[f64; K]> {
    if x.len() < K {
        return None;
    }
    let mut m = [[0.0; 9]; K];
    for (&xi, &yi) in x.iter().zip(y) {
        let mut p = [1.0; K];
        for k in 1..K {
            p[k] = p[k - 1] * xi;
        }
        for i in 0..K {
            for j in 0..K {
                m[i][j] += p[i] * p[j];
            }
            m[i][K] += p[i] * yi;
        }
    }
    for col in 0..K {
        let piv = (col..K).max_by(|&p, &q| m[p][col].abs().total_cmp(&m[q][col].abs()))?;
        m.swap(col, piv);
        if m[col][col].is_nan() || m[col][col].abs() <= 1e-300 {
            return None;
        }
        for row in 0..K {
            if row != col {
                let f = m[row][col] / m[col][col];
                for k in col..=K {
                    m[row][k] -= f * m[col][k];
                }
            }
        }
    }
    Some(std::array::from_fn(|k| m[k][K] / m[k][k]))
}

fn poly_eval<const K: usize>(c: &[f64; K], x: f64) -> f64 {
    c.iter().rev().fold(0.0, |acc, ck| acc * x + ck)
}

/// Temperature minimum from cubic fits over the given cells (heights x relative to the coldest
/// cell): the root of T'(x) = 0 nearest to x = 0 with T'' > 0, T there, and q from a cubic fit of
/// ln q (of q when some q <= 0). Returns (x_m, T_m, q_m), NaN when there is no minimum.
fn fit_minimum(xs: &[f64], ts: &[f64], qs: &[f64]) -> (f64, f64, f64) {
    let nan = (f64::NAN, f64::NAN, f64::NAN);
    let Some(ct) = poly_fit::<4>(xs, ts) else {
        return nan;
    };
    // T'(x) = c1 + 2 c2 x + 3 c3 x^2
    let (a, b, c) = (3.0 * ct[3], 2.0 * ct[2], ct[1]);
    let roots: Vec<f64> = if a.abs() < 1e-14 * b.abs().max(1e-300) {
        vec![-c / b]
    } else {
        let disc = b * b - 4.0 * a * c;
        if disc < 0.0 {
            return nan;
        }
        let r = disc.sqrt();
        let q = -0.5 * (b + b.signum() * r);
        vec![q / a, c / q]
    };
    let Some(x) = roots
        .into_iter()
        .filter(|&x| x.is_finite() && b + 2.0 * a * x > 0.0)
        .min_by(|p, q| p.abs().total_cmp(&q.abs()))
    else {
        return nan;
    };
    let positive = qs.iter().all(|&q| q > 0.0);
    let ly: Vec<f64> = qs
        .iter()
        .map(|&q| if positive { q.ln() } else { q })
        .collect();
    let Some(cq) = poly_fit::<4>(xs, &ly) else {
        return nan;
    };
    let qf = poly_eval(&cq, x);
    (x, poly_eval(&ct, x), if positive { qf.exp() } else { qf })
}

/// Cell averages from summed data: (n, T, q) of cell range [c0, c1) merged.
fn cell_values(s: &[f64], c0: usize, c1: usize, d: usize, norm: f64, dz: f64) -> [f64; 3] {
    let mut m = [0.0; 5];
    for c in c0..c1 {
        for (k, mk) in m.iter_mut().enumerate() {
            *mk += s[HEAD + PER_CELL * c + k];
        }
    }
    let cnt = m[0];
    let n = norm * cnt / (dz * (c1 - c0) as f64);
    if cnt < 2.0 {
        return [n, f64::NAN, f64::NAN];
    }
    let u = m[1] / cnt;
    let v2 = m[2] / cnt;
    let vz2 = m[3] / cnt;
    let v2vz = m[4] / cnt;
    let t = (v2 - u * u) / d as f64;
    let q = 0.5 * n * (v2vz - u * v2 - 2.0 * u * vz2 + 2.0 * u * u * u);
    [n, t, q]
}

fn run_replicas<const D: usize>(cfg: &VibratedConfig) -> Result<VibratedRun> {
    let n = cfg.particles;
    let kt0 = crate::references::kappa_tilde_0(D)?;
    let rate_per_dz = cfg.nz * kernel_hemisphere(D) / n as f64;
    let params = |dz: f64| Params {
        beta: 0.5 * (1.0 + cfg.alpha),
        coef: 0.25 * (1.0 - cfg.alpha * cfg.alpha),
        rate: rate_per_dz / dz,
        wall: cfg.wall,
    };
    let start_time = std::time::Instant::now();
    let mut gases: Vec<Gas<D>> = streams(cfg.seed, cfg.replicas)
        .into_iter()
        .map(|r| Gas::<D>::new(n, r))
        .collect();

    // phase A: conservative grid, then measure the densest cell and fastest collisions
    let mut steps_total = 0usize;
    let (grid, burn_left) = if let (Some(dz), Some(dt)) = (cfg.dz, cfg.dt) {
        let cells = ((20.0 / dz).ceil() as usize).clamp(1, cfg.max_cells);
        let g = Grid {
            dz,
            cells,
            z_top: cells as f64 * dz,
            dt,
        };
        (g, cfg.burn_in)
    } else {
        // guesses: densest n sigma^(d-1) ~ 8 Nz, collision frequency ~ 4 b_d Nz
        let dz0 = cfg.dz.unwrap_or(cfg.cell_mfp / (8.0 * cfg.nz));
        let cells0 = ((20.0 / dz0).ceil() as usize).clamp(1, cfg.max_cells);
        let dt0 = cfg
            .dt
            .unwrap_or(cfg.collision_prob / (4.0 * kernel_hemisphere(D) * cfg.nz));
        let g0 = Grid {
            dz: dz0,
            cells: cells0,
            z_top: cells0 as f64 * dz0,
            dt: dt0,
        };
        let half = ((0.5 * cfg.burn_in / dt0).ceil() as usize).max(2);
        let p0 = params(dz0);
        let sums: Vec<Vec<f64>> = gases
            .par_iter_mut()
            .map(|g| {
                g.run(&g0, &p0, half / 2, None, usize::MAX);
                let mut s = vec![vec![0.0; HEAD + PER_CELL * g0.cells]];
                g.run(&g0, &p0, half - half / 2, Some(&mut s), usize::MAX);
                s.pop().unwrap_or_default()
            })
            .collect();
        steps_total += half;
        let mut tot = vec![0.0; HEAD + PER_CELL * g0.cells];
        for s in &sums {
            tot.iter_mut().zip(s).for_each(|(a, b)| *a += b);
        }
        let norm = cfg.nz / (tot[0] * n as f64);
        let mut nmax: f64 = 0.0;
        let mut numax: f64 = 0.0;
        let total_count: f64 =
            tot[3] + (0..g0.cells).map(|c| tot[HEAD + PER_CELL * c]).sum::<f64>();
        let mut below = 0.0;
        let mut z999 = g0.z_top;
        let mut found = false;
        for c in 0..g0.cells {
            let cnt = tot[HEAD + PER_CELL * c];
            nmax = nmax.max(norm * cnt / dz0);
            if cnt >= 100.0 {
                numax = numax.max(2.0 * tot[HEAD + PER_CELL * c + 5] / (cnt * dt0));
            }
            below += cnt;
            if !found && below >= 0.999 * total_count {
                z999 = (c + 1) as f64 * dz0;
                found = true;
            }
        }
        let dz = cfg.dz.unwrap_or(cfg.cell_mfp / nmax.max(1e-12));
        let dt = cfg
            .dt
            .unwrap_or(cfg.collision_prob / numax.max(1e-12))
            .min(10.0 * dz0);
        let cells = ((1.5 * z999 / dz).ceil() as usize).clamp(1, cfg.max_cells);
        let g = Grid {
            dz,
            cells,
            z_top: cells as f64 * dz,
            dt,
        };
        (g, cfg.burn_in - half as f64 * dt0)
    };
    let rest = (burn_left.max(0.0) / grid.dt).ceil() as usize;
    let meas = ((cfg.time / grid.dt).ceil() as usize).max(cfg.chunks);
    let rec = (meas / 20_000).max(1);
    let p = params(grid.dz);
    let width = HEAD + PER_CELL * grid.cells;
    let results: Vec<ReplicaOut> = gases
        .par_iter_mut()
        .map(|g| {
            g.run(&grid, &p, rest, None, usize::MAX);
            let e0 = g.energy();
            let (i0, d0) = (g.injected, g.dissipated);
            let mut sums = vec![vec![0.0; width]; cfg.chunks];
            let (ek, zc) = g.run(&grid, &p, meas, Some(&mut sums), rec);
            let de = g.energy() - e0;
            let net = (g.injected - i0) - (g.dissipated - d0);
            ReplicaOut {
                chunks: sums,
                kinetic: ek,
                height: zc,
                bookkeeping: de - net,
                injected: g.injected - i0,
            }
        })
        .collect();
    steps_total += rest + meas;
    let elapsed_s = start_time.elapsed().as_secs_f64();

    // blocks: merge chunks to >= BLOCK_TAUS integrated autocorrelation times
    let tau_steps = results
        .iter()
        .flat_map(|r| [tau_int(&r.kinetic), tau_int(&r.height)])
        .fold(0.5, f64::max)
        * rec as f64;
    let chunk_steps = meas as f64 / cfg.chunks as f64;
    let mut merge = ((BLOCK_TAUS * tau_steps / chunk_steps).ceil() as usize).max(1);
    let mut short = false;
    if cfg.replicas * (cfg.chunks / merge) < MIN_BLOCKS {
        short = true;
        merge = (cfg.chunks * cfg.replicas / MIN_BLOCKS).clamp(1, cfg.chunks);
    }
    let mut blocks: Vec<Vec<f64>> = Vec::new();
    for r in &results {
        let nb = (cfg.chunks / merge).max(1);
        for b in 0..nb {
            let hi = if b + 1 == nb {
                cfg.chunks
            } else {
                (b + 1) * merge
            };
            let mut s = vec![0.0; width];
            for ch in &r.chunks[b * merge..hi] {
                s.iter_mut().zip(ch).for_each(|(a, x)| *a += x);
            }
            blocks.push(s);
        }
    }
    let mut total = vec![0.0; width];
    for b in &blocks {
        total.iter_mut().zip(b).for_each(|(a, x)| *a += x);
    }

    // output bins and the fit window, fixed from the full data
    let norm_of = |s: &[f64]| cfg.nz / (s[0] * n as f64);
    let counts: Vec<f64> = (0..grid.cells)
        .map(|c| total[HEAD + PER_CELL * c])
        .collect();
    let cmax = counts.iter().cloned().fold(0.0, f64::max);
    let all: f64 = counts.iter().sum::<f64>() + total[3];
    let mut cum = 0.0;
    let mut top = grid.cells;
    for (c, &x) in counts.iter().enumerate() {
        cum += x;
        if cum >= 0.999 * all {
            top = (c + 1).min(grid.cells);
            break;
        }
    }
    let merge_out = top.div_ceil(cfg.profile_bins).max(1);
    let bins: Vec<(usize, usize)> = (0..top)
        .step_by(merge_out)
        .map(|c| (c, (c + merge_out).min(grid.cells)))
        .collect();
    let t_fine: Vec<f64> = (0..grid.cells)
        .map(|c| cell_values(&total, c, c + 1, D, norm_of(&total), grid.dz)[1])
        .collect();
    let mut imin = None;
    for c in 2..top {
        if counts[c] >= 0.01 * cmax && t_fine[c].is_finite() {
            match imin {
                None => imin = Some(c),
                Some(m) if t_fine[c] < t_fine[m] => imin = Some(c),
                _ => {}
            }
        }
    }
    let imin = imin.unwrap_or(0);
    let lo = imin.saturating_sub(FIT_HALF).max(1);
    let hi = (lo + 2 * FIT_HALF)
        .min(grid.cells.saturating_sub(2))
        .max(lo);
    let window: Vec<usize> = (lo..=hi).collect();
    let windows: Vec<Vec<usize>> = WINDOW_HALVES
        .iter()
        .map(|&h| {
            let a = imin.saturating_sub(h).max(1);
            let b = (a + 2 * h).min(grid.cells.saturating_sub(2)).max(a);
            (a..=b).collect()
        })
        .collect();
    let zc_of = |c: usize| (c as f64 + 0.5) * grid.dz;
    let zref = zc_of(imin);
    let nbins = bins.len();
    let dzf = grid.dz;
    let inj_total: f64 = results.iter().map(|r| r.injected).sum();
    let bookkeeping =
        results.iter().map(|r| r.bookkeeping.abs()).sum::<f64>() / inj_total.abs().max(1e-300);

    let estimator = |s: &Vec<f64>| -> Vec<f64> {
        let norm = norm_of(s);
        let t0 = cell_values(s, 0, 1, D, norm, dzf)[1];
        let mut out = Vec::with_capacity(6 * nbins + 10);
        let vals: Vec<[f64; 3]> = bins
            .iter()
            .map(|&(a, b)| cell_values(s, a, b, D, norm, dzf))
            .collect();
        let k0 = kt0 * (2.0 * t0).sqrt();
        for k in 0..3 {
            out.extend(vals.iter().map(|v| v[k]));
        }
        out.extend(vals.iter().map(|v| v[0] * t0));
        out.extend(vals.iter().map(|v| v[1] / t0));
        out.extend(vals.iter().map(|v| v[2] / k0));
        // minimum: cubic fits over the window, and over the other half-widths
        let values = |cells: &[usize]| -> (Vec<f64>, Vec<[f64; 3]>) {
            (
                cells.iter().map(|&c| zc_of(c) - zref).collect(),
                cells
                    .iter()
                    .map(|&c| cell_values(s, c, c + 1, D, norm, dzf))
                    .collect(),
            )
        };
        let minimum = |cells: &[usize]| {
            let (xs, v) = values(cells);
            let ts: Vec<f64> = v.iter().map(|v| v[1]).collect();
            let qs: Vec<f64> = v.iter().map(|v| v[2]).collect();
            let (x, t, q) = fit_minimum(&xs, &ts, &qs);
            (zref + x, t, q)
        };
        let (zm, tm, qm) = minimum(&window);
        let mu = qm / (kt0 * (2.0 * tm).sqrt());
        let mu_windows: Vec<f64> = windows
            .iter()
            .map(|w| {
                let (_, t, q) = minimum(w);
                q / (kt0 * (2.0 * t).sqrt())
            })
            .collect();
        let fine = values(&window).1;
        // regression of q/kappa0(T) on T' = dT/dz (central differences): NS gives
        // q/(kappa0(T) m g) = mu* - (kappa* - mu*) T'/(m g); the intercept is the value at T' = 0
        let tt = |c: usize| cell_values(s, c, c + 1, D, norm, dzf)[1];
        let rx: Vec<f64> = window
            .iter()
            .map(|&c| (tt(c + 1) - tt(c - 1)) / (2.0 * dzf))
            .collect();
        let ry: Vec<f64> = fine
            .iter()
            .map(|v| v[2] / (kt0 * (2.0 * v[1]).sqrt()))
            .collect();
        let (mu_reg, kappa) = match linear_fit(&rx, &ry) {
            Some((a, b)) => (a, a - b),
            None => (f64::NAN, f64::NAN),
        };
        let time = s[0] * grid.dt;
        let scale = cfg.nz / n as f64;
        let pin = scale * s[1] / time;
        let pdis = scale * s[2] / time;
        out.extend([
            t0,
            zm,
            tm,
            qm,
            mu,
            zm / t0,
            tm / t0,
            mu_reg,
            kappa,
            pin,
            pdis,
            (pin - pdis) / pin,
            s[3] / (s[0] * n as f64),
            2.0 * (0..grid.cells)
                .map(|c| s[HEAD + PER_CELL * c + 5])
                .sum::<f64>()
                / (s[0] * n as f64),
        ]);
        out.extend(mu_windows);
        out
    };
    let sub =
        |a: &Vec<f64>, b: &Vec<f64>| -> Vec<f64> { a.iter().zip(b).map(|(x, y)| x - y).collect() };
    let est = jackknife(&total, &blocks, &sub, &estimator);
    let at = |k: usize| est[k];
    let point = |b: usize, base: usize, zscale: f64| ProfilePoint {
        z: 0.5 * (bins[b].0 + bins[b].1) as f64 * grid.dz * zscale,
        z_lo: bins[b].0 as f64 * grid.dz * zscale,
        z_hi: bins[b].1 as f64 * grid.dz * zscale,
        n: at(base + b).value,
        n_err: at(base + b).err,
        t: at(base + nbins + b).value,
        t_err: at(base + nbins + b).err,
        q: at(base + 2 * nbins + b).value,
        q_err: at(base + 2 * nbins + b).err,
    };
    let sc = 6 * nbins;
    let t0 = at(sc);
    let profile = (0..nbins).map(|b| point(b, 0, 1.0)).collect();
    let scaled = (0..nbins)
        .map(|b| point(b, 3 * nbins, 1.0 / t0.value))
        .collect();
    // diagnostics from the full data
    let norm = norm_of(&total);
    let nmax = (0..grid.cells)
        .map(|c| cell_values(&total, c, c + 1, D, norm, grid.dz)[0])
        .fold(0.0, f64::max);
    let numax = (0..grid.cells)
        .filter(|&c| counts[c] >= 100.0)
        .map(|c| 2.0 * total[HEAD + PER_CELL * c + 5] / (counts[c] * grid.dt))
        .fold(0.0, f64::max);
    Ok(VibratedRun {
        config: cfg.clone(),
        grid,
        profile,
        scaled,
        t0,
        z_m: at(sc + 1),
        t_m: at(sc + 2),
        q_m: at(sc + 3),
        mu_star: at(sc + 4),
        z_m_scaled: at(sc + 5),
        t_m_scaled: at(sc + 6),
        fit_window: [zc_of(lo), zc_of(hi)],
        mu_star_regression: at(sc + 7),
        kappa_star_regression: at(sc + 8),
        mu_star_windows: WINDOW_HALVES
            .iter()
            .enumerate()
            .map(|(k, &h)| (h, at(sc + 14 + k)))
            .collect(),
        power_injected: at(sc + 9),
        power_dissipated: at(sc + 10),
        imbalance: at(sc + 11),
        bookkeeping_residual: bookkeeping,
        dz_over_mfp: grid.dz * nmax,
        collision_prob_max: numax * grid.dt,
        fraction_above_top: at(sc + 12).value,
        collisions_per_particle: at(sc + 13).value * total[0] / cfg.replicas as f64,
        blocking: VibratedBlocking {
            tau_int: tau_steps * grid.dt,
            block_time: merge as f64 * chunk_steps * grid.dt,
            blocks: blocks.len(),
            short,
        },
        steps: steps_total,
        elapsed_s,
    })
}

/// Run the vibrated-gas simulation (replicas in parallel; the numbers do not depend on the
/// thread count).
pub fn run(cfg: &VibratedConfig) -> Result<VibratedRun> {
    cfg.validate()?;
    if cfg.d == 3 {
        run_replicas::<3>(cfg)
    } else {
        run_replicas::<2>(cfg)
    }
}

/// Theoretical mu* (and kappa*) at one (d, alpha) to set next to the measured value.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct MuStarReferences {
    /// mu* of the full linearised operator (the certified value of the default convergence
    /// study around first-Sonine chi, [`crate::coefficients::full_operator`]); None when the study
    /// gives no value.
    pub full_operator: Option<f64>,
    /// Error bar of `full_operator`.
    pub full_operator_err: Option<f64>,
    /// kappa* of the full operator (same study).
    pub kappa_full_operator: Option<f64>,
    /// Standard first-Sonine mu* (Brey, Dufty, Kim, Santos 1998).
    pub first_sonine: f64,
    /// Single-eigenvalue approximation, seed (4.13).
    pub single_eigenvalue: f64,
}

/// mu* references at (d, alpha): full operator (certified, with its error bar), first Sonine and
/// the seed's (4.13).
pub fn mu_star_references(d: usize, alpha: f64) -> Result<MuStarReferences> {
    use crate::model::reference::ReferenceState;
    let chi = ReferenceState::first_sonine(d, alpha)?;
    let full = crate::coefficients::full_operator(&chi).ok();
    Ok(MuStarReferences {
        full_operator: full.as_ref().map(|(_, m)| m.estimate.value),
        full_operator_err: full.as_ref().and_then(|(_, m)| m.estimate.error),
        kappa_full_operator: full.as_ref().map(|(k, _)| k.estimate.value),
        first_sonine: crate::references::first_sonine(d, alpha)?.mu_star,
        single_eigenvalue: crate::references::single_eigenvalue(d, alpha)?.mu_star,
    })
}

/// The Navier-Stokes profile started from the simulated gas above the wall's boundary layer.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct NsComparison {
    /// Starting height z~ (scaled units of the simulated profile): the first bin centre with at
    /// least [`NS_START_MEAN_FREE_PATHS`] local mean free paths of gas below it,
    /// int_0^z n~ dz~ >= that number (the local mean free path in z~ units is 1/n~).
    pub z_start: f64,
    /// Simulated T~ there.
    pub temperature_start: f64,
    /// Simulated n~ there.
    pub density_start: f64,
    /// kappa* and mu* used (the full operator's certified values).
    pub kappa_star: f64,
    /// mu* used.
    pub mu_star: f64,
    /// zeta0 used, (2.7) with the first-Sonine a2.
    pub zeta0: f64,
    /// The Navier-Stokes profile from z_start up to the top of the simulated profile.
    pub profile: Vec<crate::profile::Point>,
}

/// Mean free paths of gas below the starting height of [`navier_stokes_from_interior`].
pub const NS_START_MEAN_FREE_PATHS: f64 = 2.0;

/// Solve the steady Navier-Stokes profile (see [`crate::profile`]) from the simulated n~, T~ at
/// a height above the wall's Knudsen layer (`Boundary::Interior`, q~ -> 0 above), with the
/// full-operator kappa*, mu* of `refs` and zeta0 from (2.7), on the simulated profile's bin
/// centres above that height. `scaled` is the simulated profile in scaled units.
///
/// Errors: no full-operator value in `refs`, a profile without enough gas, or a failed solve.
pub fn navier_stokes_from_interior(
    d: usize,
    alpha: f64,
    scaled: &[ProfilePoint],
    refs: &MuStarReferences,
) -> Result<NsComparison> {
    use crate::profile::{solve, Boundary, Parameters};
    let (Some(kappa), Some(mu)) = (refs.kappa_full_operator, refs.full_operator) else {
        return Err(SonineError::InvalidParameter(
            "no certified full-operator kappa*, mu* for the Navier-Stokes comparison".into(),
        ));
    };
    let mut below = 0.0;
    let mut start = None;
    for p in scaled {
        below += p.n * (p.z_hi - p.z_lo);
        if below >= NS_START_MEAN_FREE_PATHS && p.n > 0.0 && p.t > 0.0 {
            start = Some(*p);
            break;
        }
    }
    let s = start.ok_or_else(|| {
        SonineError::InvalidParameter(
            "simulated profile has too little gas for a start above the boundary layer".into(),
        )
    })?;
    let zeta0 = crate::model::reference::zeta0_first_sonine(d, alpha)?;
    let par = Parameters::new(d, kappa, mu, zeta0)?;
    let top = scaled.last().map(|p| p.z).unwrap_or(s.z);
    let sol = solve(
        &par,
        &Boundary::Interior {
            z: s.z,
            temperature: s.t,
            density: s.n,
        },
        Some(top),
    )?;
    let profile = scaled
        .iter()
        .filter(|p| p.z >= s.z)
        .map(|p| sol.at(p.z))
        .collect::<Result<Vec<_>>>()?;
    Ok(NsComparison {
        z_start: s.z,
        temperature_start: s.t,
        density_start: s.n,
        kappa_star: kappa,
        mu_star: mu,
        zeta0,
        profile,
    })
}
