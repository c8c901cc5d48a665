use sonine::collision::gauss::GaussEngine;
use sonine::hcs::ReferenceState;
use sonine::transport::{transport, Quantities};
fn main() {
    for d in [3usize, 2] {
        let chi = ReferenceState::first_sonine(d, 1.0).unwrap();
        for n in 1..=8 {
            let t = transport(
                &chi,
                n,
                1.0,
                &Quantities::ALL,
                None,
                &GaussEngine::default(),
            )
            .unwrap();
            println!(
                "d={d} N={n} kappa {:?} mu {:?} eta {:?}",
                t.kappa.unwrap().value(),
                t.mu.unwrap().value(),
                t.eta.unwrap().value()
            );
        }
        for al in [0.9, 0.7, 0.5] {
            let chi = ReferenceState::first_sonine(d, al).unwrap();
            let t = transport(
                &chi,
                8,
                1.0,
                &Quantities::ALL,
                None,
                &GaussEngine::default(),
            )
            .unwrap();
            let r = sonine::references::first_sonine(d, al).unwrap();
            println!(
                "d={d} alpha={al} kappa {:?} mu {:?} eta {:?} | sonine1 {} {} {}",
                t.kappa.unwrap().value(),
                t.mu.unwrap().value(),
                t.eta.unwrap().value(),
                r.kappa_star,
                r.mu_star,
                r.eta_star
            );
        }
    }
}
