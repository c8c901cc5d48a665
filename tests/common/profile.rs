//! Shared pieces of the vibrated-gas profile tests (`tests/profile_*.rs`): the worked example
//! (d = 2, alpha = 0.9, Nz = 7) with the independent prototype's coefficients.

use sonine::model::reference::zeta0_first_sonine;
use sonine::profile::{Boundary, Parameters};

pub const NZ: f64 = 7.0;

/// The worked example: the prototype's full-operator coefficients (docs/profile.md), d = 2,
/// alpha = 0.9, zeta0 from (2.7).
pub fn example() -> Parameters {
    Parameters::new(2, 1.0701633, 0.1795397, zeta0_first_sonine(2, 0.9).unwrap()).unwrap()
}

pub fn wall() -> Boundary {
    Boundary::Wall { nz: NZ }
}

/// |x - quoted| within half a unit of the quoted value's last digit.
pub fn to_quoted(x: f64, quoted: f64, decimals: i32) -> bool {
    (x - quoted).abs() <= 0.5 * 10f64.powi(-decimals)
}
