//! The example of the "Library" section of docs/architecture.md: the report `sonine transport --dim 3
//! --alpha 0.8` prints, built by the library (the same numbers: `tests/report.rs` compares the
//! serialised report with the command's JSON). Run with `cargo run --release --example library`.
use sonine::report::{transport_report, TransportRequest};
use sonine::transport::Quantity;

fn main() -> sonine::Result<()> {
    // the defaults of `sonine transport`: the automatic study, every quantity, the best certified
    // cooling state as reference, its part of the error measured
    let req = TransportRequest::new(3, vec![0.8]);
    let report = transport_report(&req, &|| {})?;
    for row in &report.rows {
        for q in [Quantity::Kappa, Quantity::Mu, Quantity::Eta] {
            let c = row.coefficient(q).expect("requested");
            let u = c.uncertainty.as_ref().expect("a value has its parts");
            println!(
                "alpha = {}, reference {}: {q}* = {:?} +- {:?} ({}; truncation {:?}, reference {:?})",
                row.alpha,
                row.reference,
                c.value,
                c.error,
                c.status,
                u.truncation.map(|b| b.get()),
                u.reference.map(|b| b.get()),
            );
        }
    }
    Ok(())
}
