fn main() {
    for d in [3usize, 2] {
        for al in [0.9, 0.8, 0.5] {
            println!(
                "{:?} vs {} {}",
                sonine::hcs::linearized_first_sonine(d, al).unwrap(),
                sonine::hcs::a2_first_sonine(d, al).unwrap(),
                sonine::hcs::zeta0_first_sonine(d, al).unwrap()
            );
        }
    }
    for al in [0.9, 0.8, 0.7, 0.6, 0.5, 0.3] {
        let t = std::time::Instant::now();
        let ten = sonine::hcs::CollisionTensor::new(3, al, 10, 1.0).unwrap();
        println!("alpha {al} tensor {:?}", t.elapsed());
        for k in 2..=10 {
            match sonine::hcs::solve_with(&ten, al, k, 1.0) {
                Ok(s) => println!(
                    "  K={k} a2={:.6} a3={:.6} z={:.7} res={:e} it={}",
                    s.a[0],
                    s.a.get(1).unwrap_or(&0.0),
                    s.zeta0,
                    s.residual,
                    s.iterations
                ),
                Err(e) => println!("  K={k} {e}"),
            }
        }
    }
}
