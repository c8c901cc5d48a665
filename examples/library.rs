//! The example of the README's "Library" section: the default study and a fixed N,
//! each coefficient with its value, error bar and verdict. Run with
//! `cargo run --release --example library`.
use sonine::collision::gauss::GaussEngine;
use sonine::convergence::{auto, AutoOptions};
use sonine::model::reference::ReferenceState;
use sonine::transport::{transport, Quantities, Quantity};

fn main() -> sonine::Result<()> {
    let chi = ReferenceState::first_sonine(3, 0.8)?; // seed's chi, zeta0 from (2.7)
    let q = Quantities {
        kappa: true,
        mu: true,
        eta: false,
    }; // -> only the l = 1 block
    let st = auto(&chi, &q, &AutoOptions::default(), &GaussEngine::default())?; // the default study
    let k = st.verdict(Quantity::Kappa).expect("requested"); // value, error, status, reason
    let t = transport(&chi, 12, 1.0, &q, None, &GaussEngine::default())?; // fixed N, judged too
    println!("{k:?}\n{:?}", t.verdict(Quantity::Mu));
    Ok(())
}
