//! Polygons on the local tangent plane (north, east in metres): the point-in-polygon test
//! a fence is enforced with, and the checks that make that test mean something. PX4 runs the
//! same even-odd test (PNPOLY) but takes any polygon it is given; a polygon with crossing
//! edges has no agreed inside (the even-odd rule then leaves holes where the operator drew
//! none), so here it is refused at upload instead.

use nalgebra::Vector2;

/// Why a list of vertices is not a polygon a fence can use.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PolygonFault {
    /// Fewer than three vertices: no area.
    TooFewVertices,
    /// A coordinate is not a finite number.
    NotFinite,
    /// Edge `a` crosses or touches edge `b` (0-based, edge `i` runs from vertex `i` to the
    /// next) although they do not share a vertex.
    CrossingEdges(usize, usize),
    /// Every vertex on one line, or a vertex repeated next to itself: no area, or an edge of
    /// no length.
    Degenerate,
}

/// Whether `p` lies inside the polygon `v` (even-odd rule; a point on an edge may go either
/// way, as in PX4).
pub fn contains(v: &[Vector2<f64>], p: &Vector2<f64>) -> bool {
    let mut inside = false;
    let n = v.len();
    let mut j = n.wrapping_sub(1);
    for i in 0..n {
        let (a, b) = (v[i], v[j]);
        if (a.y > p.y) != (b.y > p.y) && p.x < (b.x - a.x) * (p.y - a.y) / (b.y - a.y) + a.x {
            inside = !inside;
        }
        j = i;
    }
    inside
}

/// Twice the signed area of the triangle `a b c` (positive anticlockwise in x, y).
fn cross(a: &Vector2<f64>, b: &Vector2<f64>, c: &Vector2<f64>) -> f64 {
    (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x)
}

/// Whether `q` lies on the segment `a b`, given that the three are collinear.
fn on_segment(a: &Vector2<f64>, b: &Vector2<f64>, q: &Vector2<f64>) -> bool {
    q.x >= a.x.min(b.x) && q.x <= a.x.max(b.x) && q.y >= a.y.min(b.y) && q.y <= a.y.max(b.y)
}

/// Whether segments `p1 p2` and `q1 q2` share a point (crossing, touching or overlapping).
fn segments_meet(
    p1: &Vector2<f64>,
    p2: &Vector2<f64>,
    q1: &Vector2<f64>,
    q2: &Vector2<f64>,
) -> bool {
    let d1 = cross(q1, q2, p1);
    let d2 = cross(q1, q2, p2);
    let d3 = cross(p1, p2, q1);
    let d4 = cross(p1, p2, q2);
    if ((d1 > 0.0 && d2 < 0.0) || (d1 < 0.0 && d2 > 0.0))
        && ((d3 > 0.0 && d4 < 0.0) || (d3 < 0.0 && d4 > 0.0))
    {
        return true;
    }
    (d1 == 0.0 && on_segment(q1, q2, p1))
        || (d2 == 0.0 && on_segment(q1, q2, p2))
        || (d3 == 0.0 && on_segment(p1, p2, q1))
        || (d4 == 0.0 && on_segment(p1, p2, q2))
}

/// Checks that `v` is a simple polygon: at least three finite vertices, no edge of zero
/// length, some area, and no two edges meeting except neighbours at their shared vertex.
/// Quadratic in the vertex count, which the fence store bounds.
pub fn check(v: &[Vector2<f64>]) -> Result<(), PolygonFault> {
    let n = v.len();
    if n < 3 {
        return Err(PolygonFault::TooFewVertices);
    }
    if v.iter().any(|p| !p.x.is_finite() || !p.y.is_finite()) {
        return Err(PolygonFault::NotFinite);
    }
    let edge = |i: usize| (v[i], v[(i + 1) % n]);
    if (0..n).any(|i| edge(i).0 == edge(i).1) {
        return Err(PolygonFault::Degenerate);
    }
    for i in 0..n {
        for j in i + 1..n {
            let neighbours = j == i + 1 || (i == 0 && j == n - 1);
            let (a1, a2) = edge(i);
            let (b1, b2) = edge(j);
            if neighbours {
                // neighbours share one vertex; they must not fold back along each other
                let (shared, a_other, b_other) = if j == i + 1 {
                    (a2, a1, b2)
                } else {
                    (a1, a2, b1)
                };
                let folded = cross(&shared, &a_other, &b_other) == 0.0
                    && (a_other - shared).dot(&(b_other - shared)) > 0.0;
                if folded {
                    return Err(PolygonFault::CrossingEdges(i, j));
                }
            } else if segments_meet(&a1, &a2, &b1, &b2) {
                return Err(PolygonFault::CrossingEdges(i, j));
            }
        }
    }
    // simple by now: no area means every vertex on one line
    let area: f64 = (0..n)
        .map(|i| cross(&Vector2::zeros(), &edge(i).0, &edge(i).1))
        .sum();
    let span = v.iter().map(|p| p.norm()).fold(1.0, f64::max);
    if area.abs() <= 1e-9 * span * span {
        return Err(PolygonFault::Degenerate);
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn poly(p: &[(f64, f64)]) -> Vec<Vector2<f64>> {
        p.iter().map(|&(x, y)| Vector2::new(x, y)).collect()
    }

    #[test]
    fn inside_and_outside_a_concave_polygon() {
        // an L: the notch at (15, 15) is outside
        let l = poly(&[
            (0.0, 0.0),
            (20.0, 0.0),
            (20.0, 10.0),
            (10.0, 10.0),
            (10.0, 20.0),
            (0.0, 20.0),
        ]);
        assert_eq!(check(&l), Ok(()));
        assert!(contains(&l, &Vector2::new(5.0, 5.0)));
        assert!(contains(&l, &Vector2::new(15.0, 5.0)));
        assert!(contains(&l, &Vector2::new(5.0, 15.0)));
        assert!(!contains(&l, &Vector2::new(15.0, 15.0)));
        assert!(!contains(&l, &Vector2::new(-0.1, 5.0)));
        assert!(!contains(&l, &Vector2::new(25.0, 5.0)));
        // either winding
        let mut r = l.clone();
        r.reverse();
        assert!(contains(&r, &Vector2::new(15.0, 5.0)) && !contains(&r, &Vector2::new(15.0, 15.0)));
    }

    #[test]
    fn polygons_without_a_clear_inside_are_refused() {
        assert_eq!(
            check(&poly(&[(0.0, 0.0)])),
            Err(PolygonFault::TooFewVertices)
        );
        assert_eq!(
            check(&poly(&[(0.0, 0.0), (1.0, 1.0)])),
            Err(PolygonFault::TooFewVertices)
        );
        // a bow tie: edges 0 and 2 cross
        let bow = poly(&[(0.0, 0.0), (10.0, 10.0), (10.0, 0.0), (0.0, 10.0)]);
        assert_eq!(check(&bow), Err(PolygonFault::CrossingEdges(0, 2)));
        // a vertex touching a far edge
        let touch = poly(&[
            (0.0, 0.0),
            (10.0, 0.0),
            (5.0, 5.0),
            (10.0, 10.0),
            (0.0, 10.0),
            (5.0, 5.0),
        ]);
        assert!(matches!(
            check(&touch),
            Err(PolygonFault::CrossingEdges(..))
        ));
        // collinear, repeated, folded back, not a number
        // three on a line fold back on themselves; four on two lines enclose nothing
        assert!(check(&poly(&[(0.0, 0.0), (1.0, 0.0), (2.0, 0.0)])).is_err());
        assert!(check(&poly(&[(0.0, 0.0), (2.0, 0.0), (1.0, 0.0), (3.0, 0.0)])).is_err());
        assert_eq!(
            check(&poly(&[(0.0, 0.0), (0.0, 0.0), (1.0, 0.0), (0.0, 1.0)])),
            Err(PolygonFault::Degenerate)
        );
        let spike = poly(&[
            (0.0, 0.0),
            (10.0, 0.0),
            (10.0, 10.0),
            (10.0, 5.0),
            (0.0, 10.0),
        ]);
        assert!(matches!(
            check(&spike),
            Err(PolygonFault::CrossingEdges(..))
        ));
        assert_eq!(
            check(&poly(&[(0.0, 0.0), (f64::NAN, 0.0), (0.0, 1.0)])),
            Err(PolygonFault::NotFinite)
        );
    }
}
