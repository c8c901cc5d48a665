//! Typed estimators of the vibrated gas: cell sums, the profiles n(z), T(z), q_z(z), the
//! temperature minimum and mu* there, the energy balance, and their jackknife error bars.
//!
//! Cell sums over the measured steps (per cell: count, sum v_z, sum |v|^2, sum v_z^2,
//! sum |v|^2 v_z, collisions) give, over a range of cells with N_c particle-steps,
//! u = <v_z>, T = (<|v|^2> - u^2)/d and
//! q_z = (n/2) (<|v|^2 v_z> - u <|v|^2> - 2 u <v_z^2> + 2 u^3) = n <(m/2)|V|^2 V_z> (V = v - u),
//! with n sigma^(d-1) = (Nz/(N steps)) N_c/(cell height) ([`Sums::values`]).
//!
//! The temperature minimum (`minimum.rs`): the coldest cell above the two lowest among the cells
//! holding at least 1% of the densest cell's gas ([`super::minimum::coldest_cell`]; a coldest cell
//! at the edge of that range means T has no interior minimum, which is reported, never fitted),
//! then a least-squares cubic in z fitted to T over that cell and the half-width of cells on each
//! side chosen by [`super::MinimumPlan`], whose minimum must lie inside the fitted cells
//! ([`super::minimum::fit_minimum`]). mu* = q_z(z_m)/(kappa~0 v0(T_m)) (m = g = sigma = 1,
//! v0 = sqrt(2T)); the other estimators and
//! the Knudsen numbers are in `local.rs`.
//!
//! Error bars: every estimate is a function of the summed data; the jackknife over blocks
//! ([`crate::dsmc::stats::jackknife`]) recomputes all of them with one block left out at a
//! time. [`Observables`] names every estimate, for plain values and for estimates with bars
//! alike, so no estimate is read back by its position in a vector.

use super::local::{
    knudsen, wall_values, CellProfile, MinimumPlan, MuStarValues, MAIN_WINDOW, WINDOW_FRACTIONS,
};
use super::minimum::MinimumIssue;
use super::{Grid, VibratedBlocking};
use crate::dsmc::stats::{jackknife, tau_int, SimulationCheck, BLOCK_TAUS, MIN_BLOCKS};
use crate::uncertainty::Statistic;

/// Sums of one cell over the recorded steps.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub(super) struct CellSums {
    /// Particle-steps in the cell.
    pub count: f64,
    /// Sum of v_z.
    pub vz: f64,
    /// Sum of |v|^2.
    pub v2: f64,
    /// Sum of v_z^2.
    pub vz2: f64,
    /// Sum of |v|^2 v_z.
    pub v2vz: f64,
    /// Sum of |v|^4.
    pub v4: f64,
    /// Collisions in the cell.
    pub collisions: f64,
}

/// Additive data of a stretch of the run: the cell sums and the totals of the replica.
#[derive(Clone, Debug, Default, PartialEq)]
pub(super) struct Sums {
    /// Steps recorded.
    pub steps: f64,
    /// Kinetic energy injected at the wall.
    pub injected: f64,
    /// Kinetic energy lost in collisions.
    pub dissipated: f64,
    /// Particle-steps above the grid top.
    pub above_top: f64,
    /// Per cell.
    pub cells: Vec<CellSums>,
}

/// n sigma^(d-1), T, q_z, T_zz/T_xx - 1 and a2 of a range of cells.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct CellValues {
    pub n: f64,
    pub t: f64,
    pub q: f64,
    pub anisotropy: f64,
    pub a2: f64,
}

impl Sums {
    /// Zero sums over `cells` cells.
    pub fn new(cells: usize) -> Self {
        Sums {
            cells: vec![CellSums::default(); cells],
            ..Default::default()
        }
    }

    /// self += other.
    pub fn add(&mut self, o: &Sums) {
        self.steps += o.steps;
        self.injected += o.injected;
        self.dissipated += o.dissipated;
        self.above_top += o.above_top;
        for (a, b) in self.cells.iter_mut().zip(&o.cells) {
            a.count += b.count;
            a.vz += b.vz;
            a.v2 += b.v2;
            a.vz2 += b.vz2;
            a.v2vz += b.v2vz;
            a.v4 += b.v4;
            a.collisions += b.collisions;
        }
    }

    /// self - other (a block removed from the total).
    pub fn minus(&self, o: &Sums) -> Sums {
        let cell = |a: &CellSums, b: &CellSums| CellSums {
            count: a.count - b.count,
            vz: a.vz - b.vz,
            v2: a.v2 - b.v2,
            vz2: a.vz2 - b.vz2,
            v2vz: a.v2vz - b.v2vz,
            v4: a.v4 - b.v4,
            collisions: a.collisions - b.collisions,
        };
        Sums {
            steps: self.steps - o.steps,
            injected: self.injected - o.injected,
            dissipated: self.dissipated - o.dissipated,
            above_top: self.above_top - o.above_top,
            cells: self
                .cells
                .iter()
                .zip(&o.cells)
                .map(|(a, b)| cell(a, b))
                .collect(),
        }
    }

    /// Normalisation of the density: n sigma^(d-1) = norm (particle-steps)/(height), with
    /// norm = Nz/(N steps).
    pub fn density_norm(&self, nz: f64, particles: usize) -> f64 {
        nz / (self.steps * particles as f64)
    }

    /// n, T, q_z, anisotropy and a2 of the cells c0..c1 merged (module docs); all but n are NaN
    /// with fewer than two particle-steps.
    pub fn values(&self, c0: usize, c1: usize, d: usize, norm: f64, dz: f64) -> CellValues {
        let mut m = [0.0; 6];
        for c in &self.cells[c0..c1] {
            for (mk, x) in m.iter_mut().zip([c.count, c.vz, c.v2, c.vz2, c.v2vz, c.v4]) {
                *mk += x;
            }
        }
        let cnt = m[0];
        let n = norm * cnt / (dz * (c1 - c0) as f64);
        if cnt < 2.0 {
            return CellValues {
                n,
                t: f64::NAN,
                q: f64::NAN,
                anisotropy: f64::NAN,
                a2: f64::NAN,
            };
        }
        let u = m[1] / cnt;
        let v2 = m[2] / cnt;
        let vz2 = m[3] / cnt;
        let v2vz = m[4] / cnt;
        let v4 = m[5] / cnt;
        let df = d as f64;
        let t = (v2 - u * u) / df;
        let q = 0.5 * n * (v2vz - u * v2 - 2.0 * u * vz2 + 2.0 * u * u * u);
        // T_zz = <V_z^2>, T_xx = <|v_perp|^2>/(d-1) (no mean transverse velocity)
        let tzz = vz2 - u * u;
        let txx = (v2 - vz2) / (df - 1.0);
        // |V|^4 = (|v|^2 - 2 u v_z + u^2)^2, expanded in the summed moments
        let big_v4 = v4 - 4.0 * u * v2vz + 4.0 * u * u * vz2 + 2.0 * u * u * v2 - 3.0 * u.powi(4);
        CellValues {
            n,
            t,
            q,
            anisotropy: tzz / txx - 1.0,
            a2: big_v4 / (df * (df + 2.0) * t * t) - 1.0,
        }
    }
}

/// Every estimate of a run, named: `X = f64` for the values of one set of sums, `X = Statistic`
/// for the jackknife estimates.
#[derive(Clone, Debug, PartialEq)]
pub(super) struct Observables<X> {
    /// n, T, q_z per output bin (simulation units).
    pub profile: Vec<[X; 3]>,
    /// n~, T~, q~ per output bin (scaled with the wall temperature T_wall).
    pub scaled: Vec<[X; 3]>,
    /// Per output bin: Kn_p, l/h_n, l/h_T, l/h_q, T_zz/T_xx - 1, a2.
    pub local: Vec<[X; 6]>,
    /// Gas temperature in the lowest cell (a diagnostic: it moves with dz).
    pub t0: X,
    /// T extrapolated to the wall (the temperature unit of the scaled profiles).
    pub t_wall: X,
    /// q_z extrapolated to the wall.
    pub q_wall: X,
    /// q_wall/(injected power per area) - 1 (zero in the steady state).
    pub q_wall_balance: X,
    /// Height of the temperature minimum.
    pub z_m: X,
    /// Temperature minimum.
    pub t_m: X,
    /// Heat flux at z_m.
    pub q_m: X,
    /// mu* at the minimum (local estimator, main window).
    pub mu_star: X,
    /// z_m m g/T_wall.
    pub z_m_scaled: X,
    /// T_m/T_wall.
    pub t_m_scaled: X,
    /// T_m/T0 (T0 of the lowest cell, the old scale).
    pub t_m_over_t0: X,
    /// Band estimator (5.2), main window.
    pub mu_star_regression: X,
    /// kappa* from its slope.
    pub kappa_star_regression: X,
    /// Gradient estimator (slope against n' at fixed T'), main window.
    pub mu_star_gradients: X,
    /// kappa* from the same fit.
    pub kappa_star_gradients: X,
    /// (max - min)/2 of the estimators over the windows.
    pub mu_star_systematic: X,
    /// At z_m: Kn_p, l/h_n, l/h_T (curvature), l/h_q, T_zz/T_xx - 1, a2.
    pub local_m: [X; 6],
    /// Injected power per unit transverse area.
    pub power_injected: X,
    /// Collisional loss per unit transverse area.
    pub power_dissipated: X,
    /// (injected - dissipated)/injected.
    pub imbalance: X,
    /// Fraction of particle-steps above the grid top.
    pub fraction_above_top: X,
    /// Collisions per particle and step.
    pub collisions_per_particle_step: X,
    /// mu* of every estimator (local, band, gradients) and window, estimator-major.
    pub mu_star_windows: Vec<X>,
}

impl<X> Observables<X> {
    /// Apply f to every estimate, in one fixed order.
    pub fn map<Y>(&self, f: &mut impl FnMut(&X) -> Y) -> Observables<Y> {
        let profile = self
            .profile
            .iter()
            .map(|v| v.each_ref().map(&mut *f))
            .collect();
        let scaled = self
            .scaled
            .iter()
            .map(|v| v.each_ref().map(&mut *f))
            .collect();
        let local = self
            .local
            .iter()
            .map(|v| v.each_ref().map(&mut *f))
            .collect();
        Observables {
            profile,
            scaled,
            local,
            t0: f(&self.t0),
            t_wall: f(&self.t_wall),
            q_wall: f(&self.q_wall),
            q_wall_balance: f(&self.q_wall_balance),
            z_m: f(&self.z_m),
            t_m: f(&self.t_m),
            q_m: f(&self.q_m),
            mu_star: f(&self.mu_star),
            z_m_scaled: f(&self.z_m_scaled),
            t_m_scaled: f(&self.t_m_scaled),
            t_m_over_t0: f(&self.t_m_over_t0),
            mu_star_regression: f(&self.mu_star_regression),
            kappa_star_regression: f(&self.kappa_star_regression),
            mu_star_gradients: f(&self.mu_star_gradients),
            kappa_star_gradients: f(&self.kappa_star_gradients),
            mu_star_systematic: f(&self.mu_star_systematic),
            local_m: self.local_m.each_ref().map(&mut *f),
            power_injected: f(&self.power_injected),
            power_dissipated: f(&self.power_dissipated),
            imbalance: f(&self.imbalance),
            fraction_above_top: f(&self.fraction_above_top),
            collisions_per_particle_step: f(&self.collisions_per_particle_step),
            mu_star_windows: self.mu_star_windows.iter().map(&mut *f).collect(),
        }
    }
}

impl Observables<f64> {
    fn flat(&self) -> Vec<f64> {
        let mut v = Vec::new();
        self.map(&mut |x| v.push(*x));
        v
    }
}

/// Largest cell in units of the local mean free path l = 1/(c_d n sigma^(d-1)) of the densest
/// cell (DSMC practice asks dz <= l/3).
pub const MAX_DZ_OVER_MFP: f64 = 1.0 / 3.0;

/// Largest relative miss of q(wall) against the injected power before the verdict flags it
/// (beyond 3 error bars): the extrapolation through the wall's Knudsen layer misses by 0.2-1.3%
/// (docs/dsmc.md).
pub const MAX_WALL_FLUX_MISS: f64 = 0.01;

/// Fewest cells per local scale height at the minimum for the fits there to resolve it.
pub const MIN_CELLS_PER_SCALE: f64 = 4.0;

impl Observables<Statistic> {
    /// Flags for the run: no interior minimum (`minimum`), an estimate without a value or an
    /// error bar, profile bins with gas but without bars, too few blocks, a grid that does not
    /// resolve the mean free path (`dz_over_mfp` > [`MAX_DZ_OVER_MFP`]) or the layer at the
    /// minimum (fewer than [`MIN_CELLS_PER_SCALE`] cells per local scale height), and a heat
    /// flux at the wall that misses the injected power by more than 3 error bars and
    /// [`MAX_WALL_FLUX_MISS`], and a temperature minimum outside the Navier-Stokes regime
    /// (Kn = l m g/T_m above [`super::MAX_KNUDSEN_AT_MINIMUM`], [`super::navier_stokes_validity`]).
    pub fn verdict(
        &self,
        minimum: Option<&MinimumIssue>,
        blocking: &VibratedBlocking,
        dz_over_mfp: f64,
        cells_per_scale: Option<f64>,
    ) -> SimulationCheck {
        let mut verdict = SimulationCheck::new();
        if let Some(issue) = minimum {
            verdict.flag(issue.describe());
        }
        if minimum.is_none() {
            if let Some(f) = super::navier_stokes_validity(self.local_m[0]).flag() {
                verdict.flag(f);
            }
        }
        if dz_over_mfp > MAX_DZ_OVER_MFP {
            verdict.flag(format!(
                "grid does not resolve the mean free path: dz = {dz_over_mfp:.2} l in the densest cell (at most 1/3)"
            ));
        }
        if let Some(c) = cells_per_scale.filter(|&c| c < MIN_CELLS_PER_SCALE) {
            verdict.flag(format!(
                "grid does not resolve the layer at the temperature minimum: {c:.1} cells per local scale height (at least {MIN_CELLS_PER_SCALE})"
            ));
        }
        for (name, e) in [
            ("T0", &self.t0),
            ("T at the wall", &self.t_wall),
            ("q at the wall", &self.q_wall),
            ("z_m", &self.z_m),
            ("T_m", &self.t_m),
            ("q(z_m)", &self.q_m),
            ("mu*", &self.mu_star),
            ("mu* (Navier-Stokes line)", &self.mu_star_regression),
            ("kappa* (Navier-Stokes line)", &self.kappa_star_regression),
            ("mu* (gradients)", &self.mu_star_gradients),
            ("injected power", &self.power_injected),
            ("dissipated power", &self.power_dissipated),
            ("power imbalance", &self.imbalance),
            ("collision frequency", &self.collisions_per_particle_step),
        ] {
            verdict.require_bar(name, e);
        }
        if let Some(e) = self.q_wall_balance.stderr() {
            let v = self.q_wall_balance.value;
            if v.abs() > 3.0 * e && v.abs() > MAX_WALL_FLUX_MISS {
                verdict.flag(format!(
                    "heat flux at the wall differs from the injected power by {v:+.4} (relative), more than 3 error bars ({e:.1e}) and 1%"
                ));
            }
        }
        let bad_windows = self
            .mu_star_windows
            .iter()
            .filter(|e| !e.value.is_finite() || e.error.is_none())
            .count();
        if bad_windows > 0 && minimum.is_none() {
            verdict.flag(format!(
                "{bad_windows} of {} mu* estimates (estimator x window) without a value or an error bar",
                self.mu_star_windows.len()
            ));
        }
        let unbarred = self
            .profile
            .iter()
            .filter(|p| p[0].value > 0.0 && p.iter().any(|e| e.error.is_none()))
            .count();
        if unbarred > 0 {
            verdict.flag(format!(
                "{unbarred} of {} profile bins have no error bar",
                self.profile.len()
            ));
        }
        if blocking.short {
            verdict.flag(format!(
                "run too short: {} blocks, fewer than {MIN_BLOCKS} of {BLOCK_TAUS} integrated autocorrelation times",
                blocking.blocks
            ));
        }
        verdict
    }
}

/// What the estimators need besides the sums: the grid, the output bins and the fit windows,
/// all fixed from the full data.
pub(super) struct Analysis {
    grid: Grid,
    d: usize,
    nz: f64,
    particles: usize,
    /// kappa~0 of the dimension.
    kt0: f64,
    /// Output bins, ranges of cells.
    pub bins: Vec<(usize, usize)>,
    /// The windows at the minimum, or why there is no interior minimum.
    pub plan: Result<MinimumPlan, MinimumIssue>,
    /// Cells of the main fit window (empty without a coldest cell).
    pub window: Vec<usize>,
}

impl Analysis {
    /// Output bins (cells merged to at most `profile_bins` bins up to the height below which
    /// 99.9% of the gas is found) and fit windows from the full data.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        total: &Sums,
        grid: Grid,
        d: usize,
        nz: f64,
        particles: usize,
        kt0: f64,
        profile_bins: usize,
    ) -> Self {
        let counts: Vec<f64> = total.cells.iter().map(|c| c.count).collect();
        let all: f64 = counts.iter().sum::<f64>() + total.above_top;
        let mut cum = 0.0;
        let mut top = grid.cells;
        for (c, &x) in counts.iter().enumerate() {
            cum += x;
            if cum >= 0.999 * all {
                top = (c + 1).min(grid.cells);
                break;
            }
        }
        let merge_out = top.div_ceil(profile_bins).max(1);
        let bins: Vec<(usize, usize)> = (0..top)
            .step_by(merge_out)
            .map(|c| (c, (c + merge_out).min(grid.cells)))
            .collect();
        let mut a = Analysis {
            grid,
            d,
            nz,
            particles,
            kt0,
            bins,
            plan: Err(MinimumIssue::NoGas),
            window: Vec::new(),
        };
        let cp = a.cells(total);
        a.plan = MinimumPlan::new(&cp, top);
        if let Ok(p) = &a.plan {
            a.window = p.cells(p.halves[MAIN_WINDOW], grid.cells);
        }
        a
    }

    /// The cell values of one set of sums.
    fn cells(&self, s: &Sums) -> CellProfile {
        let norm = s.density_norm(self.nz, self.particles);
        let v: Vec<CellValues> = (0..self.grid.cells)
            .map(|c| s.values(c, c + 1, self.d, norm, self.grid.dz))
            .collect();
        CellProfile {
            dz: self.grid.dz,
            n: v.iter().map(|x| x.n).collect(),
            t: v.iter().map(|x| x.t).collect(),
            q: v.iter().map(|x| x.q).collect(),
            anisotropy: v.iter().map(|x| x.anisotropy).collect(),
            a2: v.iter().map(|x| x.a2).collect(),
        }
    }

    /// Why the full data give no minimum (None when they do).
    pub fn minimum_issue(&self, total: &Sums) -> Option<MinimumIssue> {
        match &self.plan {
            Err(e) => Some(*e),
            Ok(p) => p.minimum(&self.cells(total)).err(),
        }
    }

    /// Every estimate from one set of sums (NaN where a fit fails).
    pub fn measure(&self, s: &Sums) -> Observables<f64> {
        let (d, dz, kt0) = (self.d, self.grid.dz, self.kt0);
        let norm = s.density_norm(self.nz, self.particles);
        let cp = self.cells(s);
        let t0 = cp.t[0];
        let (t_wall, q_wall) = wall_values(&cp, d).unwrap_or((f64::NAN, f64::NAN));
        let vals: Vec<CellValues> = self
            .bins
            .iter()
            .map(|&(a, b)| s.values(a, b, d, norm, dz))
            .collect();
        let centre = |&(a, b): &(usize, usize)| 0.5 * (a + b) as f64 * dz;
        let local: Vec<[f64; 6]> = (0..vals.len())
            .map(|i| {
                let (lo, hi) = (i.saturating_sub(1), (i + 1).min(vals.len() - 1));
                let h = centre(&self.bins[hi]) - centre(&self.bins[lo]);
                let (a, b) = (&vals[lo], &vals[hi]);
                let v = &vals[i];
                let dv = [(b.n - a.n) / h, (b.t - a.t) / h, (b.q - a.q) / h];
                let k = knudsen(d, [v.n, v.t, v.q], dv);
                [k[0], k[1], k[2], k[3], v.anisotropy, v.a2]
            })
            .collect();
        let k0 = kt0 * (2.0 * t_wall).sqrt();
        let mv = match &self.plan {
            Ok(p) => Some(p.measure(&cp, d, kt0)),
            Err(_) => None,
        };
        let nan3 = || vec![f64::NAN; WINDOW_FRACTIONS.len()];
        let by = mv
            .as_ref()
            .map(|m| m.by_estimator.clone())
            .unwrap_or_else(|| [nan3(), nan3(), nan3()]);
        let get = |f: &dyn Fn(&MuStarValues) -> f64| mv.as_ref().map_or(f64::NAN, f);
        let (z_m, t_m, q_m) = (get(&|m| m.z_m), get(&|m| m.t_m), get(&|m| m.q_m));
        let time = s.steps * self.grid.dt;
        let scale = self.nz / self.particles as f64;
        let pin = scale * s.injected / time;
        let pdis = scale * s.dissipated / time;
        let per_particle_step = s.steps * self.particles as f64;
        Observables {
            profile: vals.iter().map(|v| [v.n, v.t, v.q]).collect(),
            scaled: vals
                .iter()
                .map(|v| [v.n * t_wall, v.t / t_wall, v.q / k0])
                .collect(),
            local,
            t0,
            t_wall,
            q_wall,
            q_wall_balance: q_wall / pin - 1.0,
            z_m,
            t_m,
            q_m,
            mu_star: by[0][MAIN_WINDOW],
            z_m_scaled: z_m / t_wall,
            t_m_scaled: t_m / t_wall,
            t_m_over_t0: t_m / t0,
            mu_star_regression: by[1][MAIN_WINDOW],
            kappa_star_regression: get(&|m| m.kappa_band),
            mu_star_gradients: by[2][MAIN_WINDOW],
            kappa_star_gradients: get(&|m| m.kappa_gradients),
            mu_star_systematic: get(&|m| m.systematic()),
            local_m: [
                get(&|m| m.kn_p),
                get(&|m| m.kn_n),
                get(&|m| m.kn_t),
                get(&|m| m.kn_q),
                get(&|m| m.anisotropy),
                get(&|m| m.a2),
            ],
            power_injected: pin,
            power_dissipated: pdis,
            imbalance: (pin - pdis) / pin,
            fraction_above_top: s.above_top / per_particle_step,
            collisions_per_particle_step: 2.0 * s.cells.iter().map(|c| c.collisions).sum::<f64>()
                / per_particle_step,
            mu_star_windows: by.into_iter().flatten().collect(),
        }
    }

    /// Every estimate with its jackknife error over the blocks (`total` is their sum).
    pub fn jackknife(&self, total: &Sums, blocks: &[Sums]) -> Observables<Statistic> {
        let flat = jackknife(total, blocks, &|a, b| a.minus(b), &|s| {
            self.measure(s).flat()
        });
        let mut it = flat.into_iter();
        self.measure(total)
            .map(&mut |_| it.next().expect("one estimate per observable"))
    }
}

/// Measurement of one replica: chunk sums, the recorded series (kinetic energy per particle,
/// mean height), the energy bookkeeping residual and the injected energy.
pub(super) struct ReplicaOut {
    pub chunks: Vec<Sums>,
    pub kinetic: Vec<f64>,
    pub height: Vec<f64>,
    pub bookkeeping: f64,
    pub injected: f64,
}

/// Blocks for the jackknife: the chunks of every replica merged to at least [`BLOCK_TAUS`]
/// integrated autocorrelation times (in steps: series recorded every `rec` steps, `meas` steps
/// per replica) of the kinetic energy and the centre of mass, or shorter (flagged) when that
/// would leave fewer than [`MIN_BLOCKS`] blocks. Returns the blocks, their sum and the blocking
/// (times in units of dt).
pub(super) fn blocks(
    results: &[ReplicaOut],
    meas: usize,
    rec: usize,
    dt: f64,
) -> (Vec<Sums>, Sums, VibratedBlocking) {
    let chunks = results.first().map(|r| r.chunks.len()).unwrap_or(1);
    let cells = results
        .first()
        .and_then(|r| r.chunks.first())
        .map(|s| s.cells.len())
        .unwrap_or(0);
    let tau_steps = results
        .iter()
        .flat_map(|r| [tau_int(&r.kinetic), tau_int(&r.height)])
        .fold(0.5, f64::max)
        * rec as f64;
    let chunk_steps = meas as f64 / chunks as f64;
    let mut merge = ((BLOCK_TAUS * tau_steps / chunk_steps).ceil() as usize).max(1);
    let mut short = false;
    if results.len() * (chunks / merge) < MIN_BLOCKS {
        short = true;
        merge = (chunks * results.len() / MIN_BLOCKS).clamp(1, chunks);
    }
    let mut out: Vec<Sums> = Vec::new();
    for r in results {
        let nb = (chunks / merge).max(1);
        for b in 0..nb {
            let hi = if b + 1 == nb { chunks } else { (b + 1) * merge };
            let mut s = Sums::new(cells);
            for ch in &r.chunks[b * merge..hi] {
                s.add(ch);
            }
            out.push(s);
        }
    }
    let mut total = Sums::new(cells);
    for b in &out {
        total.add(b);
    }
    let blocking = VibratedBlocking {
        tau_int: tau_steps * dt,
        block_time: merge as f64 * chunk_steps * dt,
        blocks: out.len(),
        short,
    };
    (out, total, blocking)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn synthetic_sums(cells: usize, t: &dyn Fn(f64) -> f64, dz: f64) -> Sums {
        // a gas at rest with per-cell counts falling like e^(-z) and temperature t(z):
        // sum v_z = 0, sum |v|^2 = d T count, sum v_z^2 = T count, no heat flux
        let d = 2.0;
        let mut s = Sums::new(cells);
        s.steps = 1.0;
        s.injected = 1.0;
        s.dissipated = 1.0;
        for (c, cell) in s.cells.iter_mut().enumerate() {
            let z = (c as f64 + 0.5) * dz;
            let count = (1e6 * (-z).exp()).round();
            cell.count = count;
            cell.v2 = d * t(z) * count;
            cell.vz2 = t(z) * count;
        }
        s
    }

    /// The run-level analysis of a profile without an interior minimum: mu* is NaN (JSON null)
    /// and the reason is reported.
    #[test]
    fn no_minimum_gives_nan_and_a_reason() {
        let grid = Grid {
            dz: 0.1,
            cells: 60,
            z_top: 6.0,
            dt: 0.01,
        };
        let total = synthetic_sums(60, &|z| 1.0 - 0.1 * z, grid.dz);
        let a = Analysis::new(&total, grid, 2, 1.0, 1000, 1.0, 400);
        assert!(matches!(a.plan, Err(MinimumIssue::AtEdge { .. })));
        assert!(a.minimum_issue(&total).is_some());
        let o = a.measure(&total);
        assert!(o.mu_star.is_nan() && o.z_m.is_nan());
        assert!(o.mu_star_windows.iter().all(|m| m.is_nan()));
        // with a minimum at z = 1.5 the same analysis finds it
        let total = synthetic_sums(60, &|z| 1.0 + 0.2 * (z - 1.5).powi(2), grid.dz);
        let a = Analysis::new(&total, grid, 2, 1.0, 1000, 1.0, 400);
        assert_eq!(a.minimum_issue(&total), None);
        let o = a.measure(&total);
        assert!((o.z_m - 1.5).abs() < 1e-6, "{}", o.z_m);
    }
}
