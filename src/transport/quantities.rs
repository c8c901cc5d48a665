//! What a transport computation is asked for and what it returns per coefficient: the
//! requested [`Quantities`] (and hence the blocks l = 1, 2 to assemble), a [`Coefficient`] or the
//! reason there is none, the plateau [`Margins`] and the spectral [`Diagnostics`].

use crate::error::{Result, SonineError};

/// One transport coefficient (the quantity of a transport [`super::Verdict`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Quantity {
    /// Thermal conductivity kappa* (l = 1 block).
    Kappa,
    /// Diffusive heat conductivity mu* (l = 1 block).
    Mu,
    /// Shear viscosity eta* (l = 2 block).
    Eta,
}

impl Quantity {
    /// All three, in output order.
    pub const ALL: [Quantity; 3] = [Quantity::Kappa, Quantity::Mu, Quantity::Eta];

    /// Name used in output ("kappa", "mu", "eta").
    pub fn name(&self) -> &'static str {
        match self {
            Quantity::Kappa => "kappa",
            Quantity::Mu => "mu",
            Quantity::Eta => "eta",
        }
    }

    /// The angular block l of the linearized operator it is read from: 1 (heat flux: kappa, mu)
    /// or 2 (shear stress: eta).
    pub fn block(&self) -> usize {
        match self {
            Quantity::Kappa | Quantity::Mu => 1,
            Quantity::Eta => 2,
        }
    }

    /// Smallest basis size with a value: kappa and mu need a heat-flux function in l = 1
    /// (n = 0 is the momentum function), eta has one at N = 1.
    pub fn min_basis(&self) -> usize {
        match self {
            Quantity::Kappa | Quantity::Mu => 2,
            Quantity::Eta => 1,
        }
    }
}

impl std::fmt::Display for Quantity {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.pad(self.name())
    }
}

/// Which coefficients to compute (and hence which blocks to assemble).
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
pub struct Quantities {
    /// Thermal conductivity kappa* (l = 1 block).
    pub kappa: bool,
    /// Diffusive heat conductivity mu* (l = 1 block).
    pub mu: bool,
    /// Shear viscosity eta* (l = 2 block).
    pub eta: bool,
}

impl Quantities {
    /// All three.
    pub const ALL: Quantities = Quantities {
        kappa: true,
        mu: true,
        eta: true,
    };

    /// No quantity (a starting point for [`Quantities::with`]).
    pub const NONE: Quantities = Quantities {
        kappa: false,
        mu: false,
        eta: false,
    };

    /// These quantities plus `q`.
    pub fn with(mut self, q: Quantity) -> Self {
        match q {
            Quantity::Kappa => self.kappa = true,
            Quantity::Mu => self.mu = true,
            Quantity::Eta => self.eta = true,
        }
        self
    }

    /// Whether `q` is requested.
    pub fn contains(&self, q: Quantity) -> bool {
        match q {
            Quantity::Kappa => self.kappa,
            Quantity::Mu => self.mu,
            Quantity::Eta => self.eta,
        }
    }

    /// The requested quantities in output order (kappa, mu, eta).
    pub fn list(&self) -> Vec<Quantity> {
        Quantity::ALL
            .into_iter()
            .filter(|&q| self.contains(q))
            .collect()
    }

    /// The requested quantities that have a value at basis size n (kappa and mu need n >= 2).
    pub fn at_basis(&self, n: usize) -> Quantities {
        self.list()
            .into_iter()
            .filter(|q| n >= q.min_basis())
            .fold(Quantities::NONE, Quantities::with)
    }

    /// Whether nothing is requested.
    pub fn is_empty(&self) -> bool {
        !(self.kappa || self.mu || self.eta)
    }

    /// Parse a comma list of `kappa`, `mu`, `eta`.
    pub fn parse(s: &str) -> Result<Self> {
        let mut q = Quantities {
            kappa: false,
            mu: false,
            eta: false,
        };
        for w in s.split(',').map(str::trim).filter(|w| !w.is_empty()) {
            match w {
                "kappa" => q.kappa = true,
                "mu" => q.mu = true,
                "eta" => q.eta = true,
                _ => {
                    return Err(SonineError::InvalidParameter(format!(
                        "unknown quantity `{w}` (use kappa, mu, eta)"
                    )))
                }
            }
        }
        if !(q.kappa || q.mu || q.eta) {
            return Err(SonineError::InvalidParameter(
                "no quantity requested".into(),
            ));
        }
        Ok(q)
    }

    /// Blocks l needed.
    pub fn blocks(&self) -> Vec<usize> {
        let mut b: Vec<usize> = self.list().iter().map(Quantity::block).collect();
        b.dedup();
        b
    }

    /// The one quantity q.
    pub fn only(q: Quantity) -> Self {
        Quantities {
            kappa: q == Quantity::Kappa,
            mu: q == Quantity::Mu,
            eta: q == Quantity::Eta,
        }
    }
}

/// A transport coefficient or the reason there is none.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
#[serde(tag = "status", rename_all = "snake_case")]
pub enum Coefficient {
    /// The plateau exists; reduced value (kappa*, mu* or eta*).
    Value {
        /// Reduced coefficient.
        value: f64,
    },
    /// No hydrodynamic plateau: a kinetic eigenvalue violates the bound.
    NoPlateau {
        /// Block of the offending eigenvalue.
        l: usize,
        /// The offending eigenvalue [re, im].
        eigenvalue: [f64; 2],
        /// The bound its real part must stay below.
        bound: f64,
        /// One-line explanation.
        reason: String,
    },
}

impl Coefficient {
    /// The value, if there is a plateau.
    pub fn value(&self) -> Option<f64> {
        match self {
            Coefficient::Value { value } => Some(*value),
            Coefficient::NoPlateau { .. } => None,
        }
    }
}

/// Plateau margins: bound minus the largest real part of the relevant kinetic eigenvalues
/// (positive means the plateau exists).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Margins {
    /// -zeta0/2 - max Re lambda (l = 1, momentum mode excluded).
    pub kappa: Option<f64>,
    /// min(kappa margin, 0 - max Re lambda (l = 1, momentum excluded)).
    pub mu: Option<f64>,
    /// zeta0/2 - max Re lambda (l = 2).
    pub eta: Option<f64>,
}

/// Spectral diagnostics that explain a coefficient's behaviour with N.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct Diagnostics {
    /// Leading kinetic eigenvalue of the l = 1 block (momentum mode excluded) [re, im].
    pub leading_l1: Option<[f64; 2]>,
    /// Leading eigenvalue of the l = 2 block [re, im].
    pub leading_l2: Option<[f64; 2]>,
    /// Worst eigenvalue condition number of the l = 1 block (momentum excluded).
    pub worst_condition_l1: Option<f64>,
    /// Worst eigenvalue condition number of the l = 2 block.
    pub worst_condition_l2: Option<f64>,
    /// 2-norm condition number of the matrices the l = 1 Green-Kubo solves invert (the larger
    /// of the kappa and mu solves'; [`crate::spectrum::condition_number`]).
    pub solve_condition_l1: Option<f64>,
    /// 2-norm condition number of the l = 2 (eta) solve's matrix.
    pub solve_condition_l2: Option<f64>,
}

impl std::str::FromStr for Quantities {
    type Err = SonineError;
    fn from_str(s: &str) -> Result<Self> {
        Quantities::parse(s)
    }
}
