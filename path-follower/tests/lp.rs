//! The simplex solver against linear programmes solved by hand.

use path_follower::lp::{minimize, Constraint, Failure, Relation};

fn c(coefficients: &[f64], relation: Relation, rhs: f64) -> Constraint {
    Constraint { coefficients: coefficients.to_vec(), relation, rhs }
}

#[test]
fn a_textbook_programme() {
    // max x + y s.t. x + 2y <= 4, 3x + y <= 6: the corner where both bind, (8/5, 6/5).
    let x = minimize(&[-1.0, -1.0], &[c(&[1.0, 2.0], Relation::Le, 4.0), c(&[3.0, 1.0], Relation::Le, 6.0)]).unwrap();
    assert!((x[0] - 1.6).abs() < 1e-12 && (x[1] - 1.2).abs() < 1e-12, "{x:?}");
}

#[test]
fn equalities_lower_bounds_and_negative_right_sides() {
    // min x + 2y s.t. x + y = 3, x - y >= -1 (so y <= x + 1), x <= 2.5: y as small as the
    // equality allows with x <= 2.5, so x = 2.5, y = 0.5.
    let rows =
        [c(&[1.0, 1.0], Relation::Eq, 3.0), c(&[1.0, -1.0], Relation::Ge, -1.0), c(&[1.0, 0.0], Relation::Le, 2.5)];
    let x = minimize(&[1.0, 2.0], &rows).unwrap();
    assert!((x[0] - 2.5).abs() < 1e-12 && (x[1] - 0.5).abs() < 1e-12, "{x:?}");
    // min y s.t. y >= 2 - x, y >= x - 2, x <= 10: |x - 2| has its least, 0, at x = 2.
    let rows =
        [c(&[1.0, 1.0], Relation::Ge, 2.0), c(&[-1.0, 1.0], Relation::Ge, -2.0), c(&[1.0, 0.0], Relation::Le, 10.0)];
    let x = minimize(&[0.0, 1.0], &rows).unwrap();
    assert!(x[1].abs() < 1e-12 && (x[0] - 2.0).abs() < 1e-12, "{x:?}");
}

#[test]
fn infeasible_and_unbounded_programmes_are_reported() {
    let rows = [c(&[1.0, 1.0], Relation::Le, 1.0), c(&[1.0, 1.0], Relation::Ge, 2.0)];
    assert_eq!(minimize(&[1.0, 1.0], &rows), Err(Failure::Infeasible));
    assert_eq!(minimize(&[-1.0, 0.0], &[c(&[0.0, 1.0], Relation::Le, 1.0)]), Err(Failure::Unbounded));
}
