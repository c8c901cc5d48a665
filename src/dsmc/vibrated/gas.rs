//! Gas dynamics of one replica: the particles, exact free flight under gravity, the wall, the
//! counting sort into cells, the collisions in each cell (the kernel of [`crate::dsmc::pair`])
//! and the accumulation of cell sums (units and step of the parent module's docs).

use super::estimators::{CellSums, Sums};
use super::{Grid, Wall};
use crate::dsmc::pair::collide_for;
use crate::dsmc::Stream;

/// Constants of the collision step.
pub(super) struct Params {
    /// beta = (1 + alpha)/2.
    pub beta: f64,
    /// (1 - alpha^2)/4: kinetic energy lost per unit (s.g)^2 (m = 1).
    pub coef: f64,
    /// Collision rate per pair and unit |g| in a cell: Nz b_d/(N dz).
    pub rate: f64,
    /// The wall.
    pub wall: Wall,
}

/// The simulated particles of one replica with their random stream and energy bookkeeping.
pub(super) struct Gas<const D: usize> {
    /// Heights.
    pub z: Vec<f64>,
    /// Velocity components (the last is v_z).
    pub v: [Vec<f64>; D],
    zs: Vec<f64>,
    vs: [Vec<f64>; D],
    cell: Vec<u32>,
    /// start[c]..start[c + 1] are the particles of cell c after [`Gas::sort`] (c = cells: above
    /// the grid).
    start: Vec<usize>,
    pos: Vec<usize>,
    rng: Stream,
    /// Kinetic energy gained at the wall so far.
    pub injected: f64,
    /// Kinetic energy lost in collisions so far.
    pub dissipated: f64,
}

impl<const D: usize> Gas<D> {
    /// n particles uniform in 0 <= z < 2 with Maxwellian velocities at unit temperature.
    pub fn new(n: usize, mut rng: Stream) -> Self {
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

    /// Total energy sum_i (z_i + |v_i|^2/2) (m = g = 1).
    pub fn energy(&self) -> f64 {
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

    /// Free flight for a time dt, z += v_z t - t^2/2, v_z -= t, solved exactly up to every wall
    /// crossing, where the wall re-emits the particle.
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

    /// Counting sort into the cells of the grid (particles above z_top go to cell `cells`).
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

    /// Collisions in every cell of the grid during dt; the number per cell is added to `sums`
    /// when given.
    fn collide(&mut self, grid: &Grid, p: &Params, mut sums: Option<&mut Sums>) {
        for c in 0..grid.cells {
            let (a, b) = (self.start[c], self.start[c + 1]);
            let out = collide_for(&mut self.v, a, b, p.rate, grid.dt, p.beta, &mut self.rng);
            self.dissipated += p.coef * out.gs2;
            if let Some(s) = sums.as_mut() {
                s.cells[c].collisions += out.collisions as f64;
            }
        }
    }

    /// Add the current state to the sums with weight w (the run samples each step twice, before
    /// and after the collision stage, with w = 1/2 each: the average of the two is the state
    /// half-way through the collision stage, second order in dt).
    fn accumulate(&self, grid: &Grid, s: &mut Sums, w: f64) {
        s.steps += w;
        for c in 0..grid.cells {
            let o: &mut CellSums = &mut s.cells[c];
            for i in self.start[c]..self.start[c + 1] {
                let vz = self.v[D - 1][i];
                let mut v2 = 0.0;
                for vk in &self.v {
                    v2 += vk[i] * vk[i];
                }
                o.count += w;
                o.vz += w * vz;
                o.v2 += w * v2;
                o.vz2 += w * vz * vz;
                o.v2vz += w * v2 * vz;
                o.v4 += w * v2 * v2;
            }
        }
        s.above_top += w * (self.start[grid.cells + 1] - self.start[grid.cells]) as f64;
    }

    /// Run `steps` steps, accumulating into `sums` (the run cut into `sums.len()` equal chunks)
    /// when given; returns the recorded series (kinetic energy per particle, mean height) every
    /// `rec` steps.
    pub fn run(
        &mut self,
        grid: &Grid,
        p: &Params,
        steps: usize,
        mut sums: Option<&mut [Sums]>,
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
            if let Some(s) = sums.as_mut() {
                self.accumulate(grid, &mut s[k], 0.5);
            }
            self.collide(grid, p, sums.as_mut().map(|s| &mut s[k]));
            if let Some(s) = sums.as_mut() {
                let sk = &mut s[k];
                self.accumulate(grid, sk, 0.5);
                sk.injected += self.injected - inj0;
                sk.dissipated += self.dissipated - dis0;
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
