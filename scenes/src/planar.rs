//! Plan-view geometry that the floor model, the house generator, the simulator and the planner
//! share: a polygon's signed area, whether a point lies in a polygon, and the exact Euclidean
//! distance transform of a grid of cells.

/// Twice the signed area of a polygon: positive when it runs counter-clockwise.
pub(crate) fn signed_area2(poly: &[[f64; 2]]) -> f64 {
    let n = poly.len();
    (0..n)
        .map(|i| {
            let a = poly[i];
            let b = poly[(i + 1) % n];
            a[0] * b[1] - b[0] * a[1]
        })
        .sum()
}

/// Whether the point lies inside the polygon (even-odd rule, either winding, the closing edge
/// implied; points exactly on an edge may fall either way). A polygon of fewer than three
/// vertices contains nothing.
pub fn point_in_polygon(p: [f64; 2], poly: &[[f64; 2]]) -> bool {
    let mut inside = false;
    let n = poly.len();
    let mut j = n.wrapping_sub(1);
    for i in 0..n {
        let (a, b) = (poly[i], poly[j]);
        // A ray from the point towards +x crosses this edge; the edge is not horizontal, so
        // the division is by a non-zero height.
        if (a[1] > p[1]) != (b[1] > p[1]) {
            let x = a[0] + (p[1] - a[1]) * (b[0] - a[0]) / (b[1] - a[1]);
            if p[0] < x {
                inside = !inside;
            }
        }
        j = i;
    }
    inside
}

/// Squared Euclidean distances, in cells, from every cell of a `width` x `height` grid (rows of
/// `width` cells) to the nearest occupied cell, by the separable exact transform of
/// Felzenszwalb and Huttenlocher (2012). Every distance is the exact integer; it is infinite
/// everywhere when no cell is occupied.
///
/// # Panics
///
/// When `occupied` does not hold `width * height` cells.
pub fn squared_distance_transform(occupied: &[bool], width: usize, height: usize) -> Vec<f64> {
    assert_eq!(
        occupied.len(),
        width * height,
        "a grid of width x height cells"
    );
    // A large finite stand-in for infinity keeps the parabola intersections finite; a cell
    // with no occupied cell anywhere keeps a value at least this large.
    const FAR: f64 = 1e20;
    let mut d: Vec<f64> = occupied
        .iter()
        .map(|&o| if o { 0.0 } else { FAR })
        .collect();
    let n = width.max(height);
    let mut f = vec![0.0; n];
    let mut out = vec![0.0; n];
    let mut v = vec![0usize; n];
    let mut z = vec![0.0; n + 1];
    for x in 0..width {
        for y in 0..height {
            f[y] = d[y * width + x];
        }
        transform_1d(&f[..height], &mut out[..height], &mut v, &mut z);
        for y in 0..height {
            d[y * width + x] = out[y];
        }
    }
    for y in 0..height {
        f[..width].copy_from_slice(&d[y * width..(y + 1) * width]);
        transform_1d(&f[..width], &mut out[..width], &mut v, &mut z);
        d[y * width..(y + 1) * width].copy_from_slice(&out[..width]);
    }
    for x in &mut d {
        if *x >= FAR {
            *x = f64::INFINITY;
        }
    }
    d
}

/// The 1D squared distance transform of a sampled function (the lower envelope of parabolas
/// rooted at each sample).
fn transform_1d(f: &[f64], out: &mut [f64], v: &mut [usize], z: &mut [f64]) {
    let n = f.len();
    if n == 0 {
        return;
    }
    let mut k = 0usize;
    v[0] = 0;
    z[0] = f64::NEG_INFINITY;
    z[1] = f64::INFINITY;
    for q in 1..n {
        let mut s;
        loop {
            let p = v[k];
            s = ((f[q] + (q * q) as f64) - (f[p] + (p * p) as f64)) / (2.0 * (q - p) as f64);
            // z[0] is minus infinity, so this stops at k = 0 at the latest.
            if s <= z[k] {
                k -= 1;
            } else {
                break;
            }
        }
        k += 1;
        v[k] = q;
        z[k] = s;
        z[k + 1] = f64::INFINITY;
    }
    k = 0;
    for (q, o) in out.iter_mut().enumerate() {
        while z[k + 1] < q as f64 {
            k += 1;
        }
        let p = v[k];
        let d = q as f64 - p as f64;
        *o = d * d + f[p];
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn points_in_a_concave_polygon() {
        // A U opening upwards: the square (0..3, 0..3) without the slot (1..2, 1..3).
        let u = [
            [0.0, 0.0],
            [3.0, 0.0],
            [3.0, 3.0],
            [2.0, 3.0],
            [2.0, 1.0],
            [1.0, 1.0],
            [1.0, 3.0],
            [0.0, 3.0],
        ];
        for (p, inside) in [
            ([0.5, 2.5], true),
            ([2.5, 2.5], true),
            ([1.5, 0.5], true),
            ([1.5, 2.0], false),
            ([3.5, 0.5], false),
        ] {
            assert_eq!(point_in_polygon(p, &u), inside, "{p:?}");
            let mut reversed = u;
            reversed.reverse();
            assert_eq!(point_in_polygon(p, &reversed), inside, "{p:?} reversed");
        }
        let tri = [[0.0, 0.0], [4.0, 1.0], [1.0, 3.0]];
        assert!(point_in_polygon([1.5, 1.5], &tri));
        assert!(!point_in_polygon([3.5, 2.5], &tri));
    }

    #[test]
    fn fewer_than_three_vertices_contain_nothing() {
        assert!(!point_in_polygon([0.0, 0.0], &[]));
        assert!(!point_in_polygon([0.5, 0.0], &[[0.0, -1.0], [1.0, 1.0]]));
    }

    #[test]
    fn the_distance_transform_matches_brute_force() {
        let (w, h) = (13, 9);
        let occupied_at = [(2, 3), (10, 1), (6, 8), (0, 0), (6, 7)];
        let mut occupied = vec![false; w * h];
        for &(x, y) in &occupied_at {
            occupied[y * w + x] = true;
        }
        let d = squared_distance_transform(&occupied, w, h);
        for y in 0..h {
            for x in 0..w {
                let best = occupied_at
                    .iter()
                    .map(|&(ox, oy): &(usize, usize)| {
                        let dx = x as f64 - ox as f64;
                        let dy = y as f64 - oy as f64;
                        dx * dx + dy * dy
                    })
                    .fold(f64::INFINITY, f64::min);
                assert_eq!(d[y * w + x], best, "({x}, {y})");
            }
        }
    }

    #[test]
    fn a_grid_without_occupied_cells_is_infinitely_far() {
        let d = squared_distance_transform(&[false; 6], 3, 2);
        assert!(d.iter().all(|v| v.is_infinite()));
        assert!(squared_distance_transform(&[], 0, 0).is_empty());
    }
}
