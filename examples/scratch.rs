use sonine::collision::{gauss::GaussEngine, BlockSpec, CollisionEngine};
fn main() {
    for th in [1.0f64, 1.2] {
        let spec = BlockSpec {
            d: 3,
            l: 0,
            beta: 0.95,
            theta: th,
            n: 3,
            chi_theta: th,
        };
        let (m, _) = GaussEngine::default().components(&spec, &[0, 1]).unwrap();
        println!(
            "th={th} first0 row1 {:?} first1 row1 {:?} second0 row1 {:?}",
            (0..3).map(|k| m[0].first[(1, k)]).collect::<Vec<_>>(),
            (0..3).map(|k| m[1].first[(1, k)]).collect::<Vec<_>>(),
            (0..3).map(|k| m[0].second[(1, k)]).collect::<Vec<_>>()
        );
    }
}
