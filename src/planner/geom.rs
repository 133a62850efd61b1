//! Plain 2-D geometry on the layer plane: segments, rings, containment and simplification.
//! Queries are free functions over `Point2`/`Vector2`, in the manner of parry.

use nalgebra::{Point2, Vector2};

pub type P2 = Point2<f64>;
pub type V2 = Vector2<f64>;

/// z of the 2-D cross product.
pub fn cross(a: V2, b: V2) -> f64 {
    a.x * b.y - a.y * b.x
}

/// Orientation of `c` relative to the line a→b: +1 left, -1 right, 0 on it (within `eps`).
fn orient(a: P2, b: P2, c: P2) -> i8 {
    let v = cross(b - a, c - a);
    let scale = (b - a).norm() * (c - a).norm();
    if v.abs() <= 1e-12 * scale.max(1e-300) {
        0
    } else if v > 0.0 {
        1
    } else {
        -1
    }
}

fn on_segment(a: P2, b: P2, p: P2) -> bool {
    p.x >= a.x.min(b.x) - 1e-12
        && p.x <= a.x.max(b.x) + 1e-12
        && p.y >= a.y.min(b.y) - 1e-12
        && p.y <= a.y.max(b.y) + 1e-12
}

/// Whether closed segments a–b and c–d share at least one point (touching counts).
pub fn segments_touch(a: P2, b: P2, c: P2, d: P2) -> bool {
    let (o1, o2) = (orient(a, b, c), orient(a, b, d));
    let (o3, o4) = (orient(c, d, a), orient(c, d, b));
    if o1 != o2 && o3 != o4 && o1 != 0 && o2 != 0 && o3 != 0 && o4 != 0 {
        return true;
    }
    (o1 == 0 && on_segment(a, b, c))
        || (o2 == 0 && on_segment(a, b, d))
        || (o3 == 0 && on_segment(c, d, a))
        || (o4 == 0 && on_segment(c, d, b))
        || (o1 != o2 && o3 != o4)
}

/// The sides of a closed ring in order, (r0, r1), (r1, r2) … (r_last, r0), without the
/// division a `% len` costs on every side.
pub fn ring_sides(ring: &[P2]) -> impl Iterator<Item = (P2, P2)> + Clone + '_ {
    let next = ring.iter().skip(1).chain(ring.first());
    ring.iter().copied().zip(next.copied())
}

/// Even-odd containment of `p` in a closed ring.
pub fn ring_contains(ring: &[P2], p: P2) -> bool {
    ring_sides(ring).fold(false, |inside, (a, b)| inside ^ crosses_ray(a, b, p))
}

/// Whether the ring side a–b crosses the ray from `p` towards +x: an odd number of such sides
/// puts `p` inside the ring.
pub fn crosses_ray(a: P2, b: P2, p: P2) -> bool {
    (a.y > p.y) != (b.y > p.y) && p.x < a.x + (p.y - a.y) / (b.y - a.y) * (b.x - a.x)
}

/// Distance from `p` to the closed segment a–b.
pub fn point_segment_distance(p: P2, a: P2, b: P2) -> f64 {
    let ab = b - a;
    let len2 = ab.norm_squared();
    if len2 == 0.0 {
        return (p - a).norm();
    }
    let t = ((p - a).dot(&ab) / len2).clamp(0.0, 1.0);
    (p - (a + ab * t)).norm()
}

pub fn ring_perimeter(ring: &[P2]) -> f64 {
    ring_sides(ring).map(|(a, b)| (b - a).norm()).sum()
}

/// Signed area, positive for counter-clockwise rings.
pub fn ring_signed_area(ring: &[P2]) -> f64 {
    0.5 * ring_sides(ring)
        .map(|(a, b)| cross(a.coords, b.coords))
        .sum::<f64>()
}

/// Douglas–Peucker on a closed ring: split at the point farthest from the first, simplify both
/// halves as open chains, and join them, so the result does not depend on where tracing began
/// beyond that first point.
pub fn simplify_ring(ring: &[P2], epsilon: f64) -> Vec<P2> {
    if ring.len() <= 3 {
        return ring.to_vec();
    }
    let first = ring[0];
    let far = (1..ring.len())
        .max_by(|&i, &j| {
            let (di, dj) = ((ring[i] - first).norm(), (ring[j] - first).norm());
            di.total_cmp(&dj).then(j.cmp(&i))
        })
        .unwrap_or(1);
    let mut out = Vec::new();
    simplify_chain(&ring[..=far], epsilon, &mut out);
    out.pop();
    let mut back: Vec<P2> = ring[far..].to_vec();
    back.push(first);
    simplify_chain(&back, epsilon, &mut out);
    out.pop();
    out
}

/// Appends the simplified open chain (both ends kept) to `out`.
fn simplify_chain(chain: &[P2], epsilon: f64, out: &mut Vec<P2>) {
    let mut keep = vec![false; chain.len()];
    keep[0] = true;
    keep[chain.len() - 1] = true;
    let mut stack = vec![(0usize, chain.len() - 1)];
    while let Some((lo, hi)) = stack.pop() {
        if hi <= lo + 1 {
            continue;
        }
        let (a, b) = (chain[lo], chain[hi]);
        let (mut best, mut best_d) = (lo, 0.0);
        for (k, p) in chain.iter().enumerate().take(hi).skip(lo + 1) {
            let d = point_segment_distance(*p, a, b);
            if d > best_d {
                best = k;
                best_d = d;
            }
        }
        if best_d > epsilon {
            keep[best] = true;
            stack.push((lo, best));
            stack.push((best, hi));
        }
    }
    out.extend(
        chain
            .iter()
            .zip(&keep)
            .filter(|(_, k)| **k)
            .map(|(p, _)| *p),
    );
}

/// Unit vector, or zero for a (near) zero input.
pub fn normalized_or_zero(v: V2) -> V2 {
    let n = v.norm();
    if n < 1e-12 {
        V2::zeros()
    } else {
        v / n
    }
}

/// Angle between two unit vectors, in radians.
pub fn angle_between(a: V2, b: V2) -> f64 {
    a.dot(&b).clamp(-1.0, 1.0).acos()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn p(x: f64, y: f64) -> P2 {
        P2::new(x, y)
    }

    #[test]
    fn crossing_touching_and_disjoint_segments() {
        assert!(segments_touch(p(0., 0.), p(2., 2.), p(0., 2.), p(2., 0.)));
        assert!(segments_touch(p(0., 0.), p(2., 0.), p(1., 0.), p(1., 1.)));
        assert!(segments_touch(p(0., 0.), p(2., 0.), p(1., 0.), p(3., 0.)));
        assert!(!segments_touch(p(0., 0.), p(1., 0.), p(2., 0.), p(3., 0.)));
        assert!(!segments_touch(
            p(0., 0.),
            p(1., 1.),
            p(0., 1.),
            p(0.4, 0.6)
        ));
    }

    #[test]
    fn square_containment_area_and_perimeter() {
        let sq = [p(0., 0.), p(2., 0.), p(2., 2.), p(0., 2.)];
        assert!(ring_contains(&sq, p(1., 1.)));
        assert!(!ring_contains(&sq, p(3., 1.)));
        assert_eq!(ring_signed_area(&sq), 4.0);
        assert_eq!(ring_perimeter(&sq), 8.0);
    }

    #[test]
    fn simplification_keeps_corners_of_a_traced_square() {
        let mut ring = Vec::new();
        for i in 0..10 {
            ring.push(p(i as f64, 0.0));
        }
        for i in 0..10 {
            ring.push(p(10.0, i as f64));
        }
        for i in 0..10 {
            ring.push(p(10.0 - i as f64, 10.0));
        }
        for i in 0..10 {
            ring.push(p(0.0, 10.0 - i as f64));
        }
        let s = simplify_ring(&ring, 0.1);
        assert_eq!(s.len(), 4, "{s:?}");
        for corner in [p(0., 0.), p(10., 0.), p(10., 10.), p(0., 10.)] {
            assert!(s.contains(&corner));
        }
    }
}
