//! Kind: independent anchor. A few collision-matrix elements at large basis sizes (N = 40, 48)
//! evaluated in double-double arithmetic (a hand-written two-sum/two-prod type, about 32
//! digits; every operation inlined so that the hot loop uses the fused multiply-add) with Gauss
//! rules built in double-double, against which the double-precision Gauss engine's
//! elements and rules are measured. The bound on the engine's error is N eps times the sum of
//! the absolute quadrature terms of the element (see `bound` in
//! `tests/common/extended_measure.rs`). The ignored study behind docs/verdicts.md "Large bases:
//! where double precision ends" is `tests/extended_precision_study.rs`.
//!
//! The double-double arithmetic and rules are in `tests/common/double_double.rs`, the
//! extended-precision elements (and the route they take) in `tests/common/extended.rs`, the
//! comparison with the engine in `tests/common/extended_measure.rs`.

mod common;
use common::extended::Order;
use common::extended_measure::{case, check, elements, measure, one};

/// d = 2 at N = 40 and 48: l = 1 at theta = 2 with the corner (N-1, N-1), both orderings;
/// l = 2 at theta = 1 (N = 48) and l = 0 at theta = 1 (N = 40) (first and last rows and
/// columns, a diagonal element). d = 3: l = 1 at theta = 2, N = 24 (the d = 3 engine at N = 40-48 takes minutes;
/// see the ignored test below).
#[test]
fn engine_matches_extended_precision_at_n40_and_n48() {
    let ns = [40, 48];
    let a = case(2, 1, 2.0);
    let both = [
        (Order::First, elements(&ns, true)),
        (Order::Second, elements(&ns, false)),
    ];
    check(&measure(&a, &both, &ns), "d=2 l=1 theta=2");
    let c = case(2, 2, 1.0);
    check(&one(&c, Order::First, 48), "d=2 l=2 first");
    let z = case(2, 0, 1.0);
    check(&one(&z, Order::Second, 40), "d=2 l=0 second");
    let s = case(3, 1, 2.0);
    check(&one(&s, Order::First, 24), "d=3 l=1 first");
}
