//! The 2-D way round the obstacles: a geodesic distance field to the target over a grid,
//! and the shortest path it gives from a point, pulled taut with exact segment tests.
//!
//! The robot is a disc of radius `inflate` (half the foot's width: a foot can pass any gap
//! its width fits through); a grid cell is free when that disc at its centre meets no
//! obstacle. Dijkstra on the 8-connected grid from the target cell gives the distance
//! field; a path descends it and is then shortened to the farthest visible point,
//! repeatedly (visibility tested exactly against the inflated circles and polygons).
//! The path guides roll-outs round what the policy, which sees one obstacle, cannot:
//! walls, pairs of robots, U shapes.

use crate::geom::polygon::segment_distance;
use crate::geom::{Circle, ConvexPolygon, Real, Vec2};
use std::cmp::Reverse;
use std::collections::BinaryHeap;

/// The guide of one scene.
#[derive(Debug, Clone)]
pub(crate) struct Guide {
    origin: Vec2,
    h: Real,
    nx: usize,
    ny: usize,
    dist: Vec<Real>,
    inflate: Real,
    circles: Vec<Circle>,
    polygons: Vec<ConvexPolygon>,
}

/// Half the narrowest way a biped can walk through (m): through a gap the feet go
/// one behind the other sideways (the gap at least a foot long) or side by side facing
/// along it (at least the closest stance, spacing less the most inward step, plus a
/// foot's width). A guide whose obstacles are inflated by this ([`Guide`]'s `inflate`)
/// does not lead through a slot that only a point with a foot's half-width fits (a
/// 13 cm gap in a wall); one inflated by half the foot's width may. A heuristic for
/// where to walk, not a proof: feet can straddle a thin obstacle.
#[must_use]
pub fn body_half_width(
    robot: &crate::robot::RobotConfig,
    geometry: &crate::stepset::StepGeometry,
) -> Real {
    let (lo, _) = geometry.gauge_bounds();
    let side_by_side = robot.feet_spacing + lo[1] + robot.foot_width;
    (0.5 * robot.foot_length.min(side_by_side)).max(0.5 * robot.foot_width)
}

/// What a [`Guide`]'s field is built over: the obstacles, the box `bounds` grown by
/// `margin`, cells of `h` metres, and the disc radius `inflate` the obstacles are grown by.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Field<'a> {
    pub circles: &'a [Circle],
    pub polygons: &'a [ConvexPolygon],
    pub bounds: (Vec2, Vec2),
    pub margin: Real,
    pub h: Real,
    pub inflate: Real,
}

impl Guide {
    /// Builds the field for a target. (The planner takes its path with
    /// [`Guide::path_between`].)
    #[cfg(test)]
    pub fn new(target: Vec2, field: &Field) -> Self {
        Self::new_multi(&[target], field)
    }

    /// The field for several targets: it holds the distance to the nearest (their cells
    /// count as free). `targets` must not be empty.
    pub fn new_multi(targets: &[Vec2], field: &Field) -> Self {
        Self::build(targets, field, None)
    }

    /// [`Guide::path`] from `from` to `target` over the field of [`Guide::new_multi`] for
    /// that one target, with the
    /// field's search stopped once it has settled every cell the path can read: the
    /// start's cell (or, if that cell is blocked, the nearest of the cells around it)
    /// and every cell nearer the target. The path descends from the start through
    /// cells of ever smaller distance, and takes a neighbour only when it is strictly
    /// nearer, so it reads no cell the stopped search has left unsettled: the path is
    /// the full field's, found in the part of the box nearer the target than the start.
    pub fn path_between(from: Vec2, target: Vec2, field: &Field) -> Option<Vec<Vec2>> {
        // A clear straight way is the path (`path`'s own first test): no field needed.
        if segment_clear(field.circles, field.polygons, field.inflate, from, target) {
            return Some(vec![from, target]);
        }
        Self::build(&[target], field, Some(from)).path(from, target)
    }

    /// The field of [`Guide::new_multi`]; with `stop_at`, its search stops as
    /// [`Guide::path_between`] says (the field is then exact only below the start's
    /// distance: for that path alone).
    fn build(targets: &[Vec2], field: &Field, stop_at: Option<Vec2>) -> Self {
        let Field {
            circles,
            polygons,
            bounds: (lo, hi),
            margin,
            h,
            inflate,
        } = *field;
        let origin = Vec2::new(lo.x - margin, lo.y - margin);
        let nx = (((hi.x - lo.x + 2.0 * margin) / h).ceil() as usize + 1).clamp(2, 2000);
        let ny = (((hi.y - lo.y + 2.0 * margin) / h).ceil() as usize + 1).clamp(2, 2000);
        let mut g = Guide {
            origin,
            h,
            nx,
            ny,
            dist: vec![Real::INFINITY; nx * ny],
            inflate,
            circles: circles.to_vec(),
            polygons: polygons.to_vec(),
        };
        let mut free = vec![true; nx * ny];
        // Mark cells covered by each obstacle: only those whose centres lie in the
        // obstacle's box grown by `inflate` and a cell are tested (a long thin polygon —
        // a field border — has a box far smaller than its bounding circle's square).
        let mut mark = |lo: Vec2, hi: Vec2, test: &dyn Fn(Vec2) -> bool| {
            let (i0, j0) = g.cell_of(lo);
            let (i1, j1) = g.cell_of(hi);
            for j in j0..=j1 {
                for i in i0..=i1 {
                    if test(g.center(i, j)) {
                        free[j * nx + i] = false;
                    }
                }
            }
        };
        for c in circles {
            let rr = c.radius + inflate;
            let r = Vec2::new(rr + h, rr + h);
            mark(c.center - r, c.center + r, &|p| (p - c.center).norm() < rr);
        }
        for p in polygons {
            let (lo, hi) = p.bounding_box();
            let grow = Vec2::new(inflate + h, inflate + h);
            mark(lo - grow, hi + grow, &|q| p.signed_distance(q) < inflate);
        }
        // Dijkstra from the target cells.
        let mut heap = BinaryHeap::new();
        for &target in targets {
            let (ti, tj) = g.cell_of(target);
            let t = tj * nx + ti;
            free[t] = true;
            let d0 = (g.center(ti, tj) - target).norm();
            if d0 < g.dist[t] {
                g.dist[t] = d0;
                heap.push(Reverse((Ord64(d0), t)));
            }
        }
        let diag = h * std::f64::consts::SQRT_2;
        // The start's cell, whether it is free, and the distance past which nothing the
        // path reads is left (known once the start's cell, or if it is blocked the first
        // of the cells within two of it, is settled; ties at that distance settled too).
        let start = stop_at.map(|p| {
            let (si, sj) = g.cell_of(p);
            (si, sj, free[sj * nx + si])
        });
        let mut stop_d: Option<Real> = None;
        while let Some(Reverse((Ord64(d), k))) = heap.pop() {
            if d > g.dist[k] {
                continue;
            }
            if stop_d.is_some_and(|s| d > s) {
                break;
            }
            let (i, j) = ((k % nx) as isize, (k / nx) as isize);
            if let (Some((si, sj, start_free)), None) = (start, stop_d) {
                let near = i.abs_diff(si as isize) <= 2 && j.abs_diff(sj as isize) <= 2;
                if near && (!start_free || (i as usize, j as usize) == (si, sj)) {
                    stop_d = Some(d);
                }
            }
            for (di, dj, w) in [
                (1, 0, h),
                (-1, 0, h),
                (0, 1, h),
                (0, -1, h),
                (1, 1, diag),
                (1, -1, diag),
                (-1, 1, diag),
                (-1, -1, diag),
            ] {
                let (a, b) = (i + di, j + dj);
                if a < 0 || b < 0 || a >= nx as isize || b >= ny as isize {
                    continue;
                }
                let n = b as usize * nx + a as usize;
                // No corner cutting between two blocked cells.
                if !free[n]
                    || (di != 0
                        && dj != 0
                        && (!free[j as usize * nx + a as usize]
                            || !free[b as usize * nx + i as usize]))
                {
                    continue;
                }
                let nd = d + w;
                if nd < g.dist[n] {
                    g.dist[n] = nd;
                    heap.push(Reverse((Ord64(nd), n)));
                }
            }
        }
        g
    }

    fn cell_of(&self, p: Vec2) -> (usize, usize) {
        let i = ((p.x - self.origin.x) / self.h).round();
        let j = ((p.y - self.origin.y) / self.h).round();
        (
            (i.max(0.0) as usize).min(self.nx - 1),
            (j.max(0.0) as usize).min(self.ny - 1),
        )
    }

    fn center(&self, i: usize, j: usize) -> Vec2 {
        Vec2::new(
            self.origin.x + i as Real * self.h,
            self.origin.y + j as Real * self.h,
        )
    }

    /// Geodesic distance from `p` to the target (∞ when walled off), from the nearest
    /// reachable cell among `p`'s cell and its neighbours.
    pub fn distance(&self, p: Vec2) -> Real {
        // A plain loop with `sqrt` (the lattice search's hot path: as an iterator chain
        // with `hypot` it took 40 % of the search).
        let (i, j) = self.cell_of(p);
        let mut best = Real::INFINITY;
        for b in j.saturating_sub(1)..=(j + 1).min(self.ny - 1) {
            for a in i.saturating_sub(1)..=(i + 1).min(self.nx - 1) {
                let c = self.center(a, b);
                let (dx, dy) = (c.x - p.x, c.y - p.y);
                best = best.min(self.dist[b * self.nx + a] + (dx * dx + dy * dy).sqrt());
            }
        }
        best
    }

    /// Is the straight segment `a`–`b` clear of every obstacle inflated by `inflate`?
    pub fn visible(&self, a: Vec2, b: Vec2) -> bool {
        segment_clear(&self.circles, &self.polygons, self.inflate, a, b)
    }

    /// The cells within `r` cells of `(i, j)` (inside the grid), as indices.
    fn around(&self, i: usize, j: usize, r: isize) -> impl Iterator<Item = usize> + '_ {
        (-r..=r).flat_map(move |dj| {
            (-r..=r).filter_map(move |di| {
                let (a, b) = (i as isize + di, j as isize + dj);
                (a >= 0 && b >= 0 && a < self.nx as isize && b < self.ny as isize)
                    .then(|| b as usize * self.nx + a as usize)
            })
        })
    }

    /// The cell of least distance within `r` cells of `(i, j)`, if less than `start`'s.
    fn nearest_cell(&self, i: usize, j: usize, r: isize, start: (Real, usize)) -> (Real, usize) {
        self.around(i, j, r).fold(start, |best, kk| {
            if self.dist[kk] < best.0 {
                (self.dist[kk], kk)
            } else {
                best
            }
        })
    }

    /// The taut path from `from` to `target` (first point `from`, last `target`), or
    /// `None` when the field does not reach `from`.
    pub fn path(&self, from: Vec2, target: Vec2) -> Option<Vec<Vec2>> {
        if self.visible(from, target) {
            return Some(vec![from, target]);
        }
        let (mut i, mut j) = self.cell_of(from);
        // Start from the best reachable neighbour cell.
        let mut k = j * self.nx + i;
        if !self.dist[k].is_finite() {
            let best = self.nearest_cell(i, j, 2, (Real::INFINITY, k));
            if !best.0.is_finite() {
                return None;
            }
            k = best.1;
            (i, j) = (k % self.nx, k / self.nx);
        }
        let mut cells = vec![from, self.center(i, j)];
        let mut guard = 0;
        while self.dist[k] > self.h * 1.5 && guard < self.nx * self.ny {
            guard += 1;
            let best = self.nearest_cell(i, j, 1, (self.dist[k], k));
            if best.1 == k {
                break;
            }
            k = best.1;
            (i, j) = (k % self.nx, k / self.nx);
            cells.push(self.center(i, j));
        }
        cells.push(target);
        // Pull taut: from each kept point, jump to the farthest visible one.
        let mut out = vec![cells[0]];
        let mut a = 0;
        while a + 1 < cells.len() {
            let mut b = a + 1;
            for c in (a + 1..cells.len()).rev() {
                if self.visible(cells[a], cells[c]) {
                    b = c;
                    break;
                }
            }
            out.push(cells[b]);
            a = b;
        }
        Some(out)
    }
}

/// A carrot that runs along a path: the point `ahead` metres (of arc length) beyond
/// the walker's progress on it, and the path's direction there.
///
/// The progress is the arc length of the path's point nearest to the walker, searched
/// only from the progress so far to `ahead` beyond it, and it never goes back. A path
/// that folds back along a thin wall (out of a cup's mouth and round its side) runs on
/// the wall's other side a few centimetres from the walker: the nearest point of the
/// whole path would be there, and the carrot beyond it pulls the walker through the wall
/// (measured: every guided roll-out from inside a cup ended against its side). Within
/// the window the nearest point is the one the walker is passing.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct Carrot {
    progress: Real,
}

impl Carrot {
    /// The walker's progress along the path so far (arc length, m).
    pub(crate) fn progress(self) -> Real {
        self.progress
    }

    /// The carrot for a walker at `p`, `None` when less than `ahead` of the path remains
    /// beyond its progress.
    pub(crate) fn next(&mut self, path: &[Vec2], p: Vec2, ahead: Real) -> Option<(Vec2, Real)> {
        let window = self.progress + ahead.max(1e-9);
        let mut best = (Real::INFINITY, self.progress);
        let mut s0 = 0.0;
        for w in path.windows(2) {
            let (a, b) = (w[0], w[1]);
            let ab = b - a;
            let l = ab.norm();
            let s1 = s0 + l;
            if s1 >= self.progress && l > 0.0 {
                // The segment's part within [progress, window], as parameters of a–b.
                // (Rounding may put `progress` a hair past the segment's end.)
                let hi = ((window - s0) / l).min(1.0);
                let lo = ((self.progress - s0) / l).clamp(0.0, hi);
                let t = (((p.x - a.x) * ab.x + (p.y - a.y) * ab.y) / (l * l)).clamp(lo, hi);
                let d = (a + ab.scale(t) - p).norm();
                if d < best.0 {
                    best = (d, s0 + t * l);
                }
            }
            if s1 >= window {
                break;
            }
            s0 = s1;
        }
        self.progress = best.1.max(self.progress);
        point_at(path, self.progress + ahead)
    }

    /// [`Carrot::next`], drawn back along the path (by eighths of `ahead`) to the
    /// farthest point the walker sees (`clear(p, carrot)`): round the end of a thin wall
    /// the point `ahead` lies on the wall's far side, and the walker, pulled straight
    /// at it, presses against the wall instead of rounding its end.
    pub(crate) fn next_visible(
        &mut self,
        path: &[Vec2],
        p: Vec2,
        ahead: Real,
        clear: impl Fn(Vec2, Vec2) -> bool,
    ) -> Option<(Vec2, Real)> {
        let c = self.next(path, p, ahead)?;
        if clear(p, c.0) {
            return Some(c);
        }
        for k in (1..8).rev() {
            let q = point_at(path, self.progress + ahead * Real::from(k) / 8.0)?;
            if clear(p, q.0) {
                return Some(q);
            }
        }
        Some(c)
    }
}

/// The point of `path` at arc length `s`, and the path's direction there; `None` past
/// its end.
fn point_at(path: &[Vec2], s: Real) -> Option<(Vec2, Real)> {
    let mut left = s;
    for w in path.windows(2) {
        let ab = w[1] - w[0];
        let l = ab.norm();
        if l >= left && l > 0.0 {
            return Some((w[0] + ab.scale(left / l), ab.y.atan2(ab.x)));
        }
        left -= l;
    }
    None
}

/// Length of a polyline.
pub(crate) fn path_length(path: &[Vec2]) -> Real {
    path.windows(2).map(|w| (w[1] - w[0]).norm()).sum()
}

/// Is the straight segment `a`–`b` clear of every obstacle grown by `inflate`?
pub(crate) fn segment_clear(
    circles: &[Circle],
    polygons: &[ConvexPolygon],
    inflate: Real,
    a: Vec2,
    b: Vec2,
) -> bool {
    circles
        .iter()
        .all(|c| segment_distance(c.center, a, b) >= c.radius + inflate)
        && polygons
            .iter()
            .all(|p| segment_polygon_distance(p, a, b) >= inflate)
}

fn segment_polygon_distance(poly: &ConvexPolygon, a: Vec2, b: Vec2) -> Real {
    if poly.contains(a) || poly.contains(b) {
        return 0.0;
    }
    let v = poly.vertices();
    let n = v.len();
    let mut d = poly.signed_distance(a).min(poly.signed_distance(b));
    for i in 0..n {
        let (p, q) = (v[i], v[(i + 1) % n]);
        if segments_cross(a, b, p, q) {
            return 0.0;
        }
        d = d.min(segment_distance(p, a, b));
    }
    d
}

fn segments_cross(a: Vec2, b: Vec2, c: Vec2, d: Vec2) -> bool {
    let o = |p: Vec2, q: Vec2, r: Vec2| (q.x - p.x) * (r.y - p.y) - (q.y - p.y) * (r.x - p.x);
    let (d1, d2) = (o(a, b, c), o(a, b, d));
    let (d3, d4) = (o(c, d, a), o(c, d, b));
    d1 * d2 < 0.0 && d3 * d4 < 0.0
}

/// Total order on finite distances for the heap.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Ord64(Real);
impl Eq for Ord64 {}
impl PartialOrd for Ord64 {
    fn partial_cmp(&self, o: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(o))
    }
}
impl Ord for Ord64 {
    fn cmp(&self, o: &Self) -> std::cmp::Ordering {
        self.0.total_cmp(&o.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A path that folds back along a thin wall (out of a cup's mouth and up its
    /// outside): the carrot follows the leg the walker is on, not the far leg a few
    /// centimetres away through the wall, and its progress never goes back.
    #[test]
    fn the_carrot_follows_a_folded_path_leg_by_leg() {
        // Down x = 0 from y = 1 to 0, round the wall's end, up x = -0.1 to y = 1.
        let path = [
            Vec2::new(0.0, 1.0),
            Vec2::new(0.0, 0.0),
            Vec2::new(-0.1, 0.0),
            Vec2::new(-0.1, 1.0),
        ];
        let mut c = Carrot::default();
        // The walker at the first leg's top: its carrot runs down that leg (the whole
        // path's nearest point would be on the far leg only when nearer to it).
        for k in 0..8 {
            let y = 1.0 - 0.1 * Real::from(k);
            let p = Vec2::new(0.04, y);
            let (q, dir) = c.next(&path, p, 0.3).unwrap();
            let expected = y - 0.3;
            if expected >= 0.0 {
                assert!(
                    (q.x).abs() < 1e-12 && (q.y - expected).abs() < 1e-9,
                    "{k}: {q:?}"
                );
                assert!((dir + std::f64::consts::FRAC_PI_2).abs() < 1e-12);
            }
        }
        // A walker pushed next to the far leg early on does not jump to it: the window
        // holds only `ahead` beyond the progress.
        let mut c = Carrot::default();
        let (q, _) = c.next(&path, Vec2::new(-0.08, 0.9), 0.3).unwrap();
        assert!(q.x.abs() < 1e-12 && (q.y - 0.6).abs() < 1e-9, "{q:?}");
        // The progress never goes back: a walker back at the top keeps its carrot.
        let (r, _) = c.next(&path, Vec2::new(0.0, 1.0), 0.3).unwrap();
        assert!((r - q).norm() < 1e-12, "{r:?} vs {q:?}");
        // Past the end, none.
        assert!(Carrot::default()
            .next(&path, Vec2::new(0.0, 1.0), 5.0)
            .is_none());
    }

    /// Round a wall's end the visible carrot is drawn back to a point the walker sees.
    #[test]
    fn the_visible_carrot_is_drawn_back_round_a_corner() {
        let wall = ConvexPolygon::from_box(-0.08, 0.05, -0.02, 2.0).unwrap();
        let path = [
            Vec2::new(0.0, 1.0),
            Vec2::new(0.0, 0.0),
            Vec2::new(-0.1, 0.0),
            Vec2::new(-0.1, 1.0),
        ];
        let clear = |a: Vec2, b: Vec2| segment_clear(&[], std::slice::from_ref(&wall), 1e-3, a, b);
        let mut c = Carrot::default();
        let p = Vec2::new(0.0, 0.3);
        // `ahead` = 0.6 puts the plain carrot at (-0.1, 0.1), behind the wall.
        let mut plain = c;
        let (far, _) = plain.next(&path, p, 0.6).unwrap();
        assert!(!clear(p, far), "{far:?}");
        let (q, _) = c.next_visible(&path, p, 0.6, clear).unwrap();
        assert!(clear(p, q), "{q:?}");
        assert!(q.y < 0.3 && q.x > -0.1, "{q:?}");
        // Nothing in the way: the plain carrot.
        let mut c = Carrot::default();
        let (q, _) = c
            .next_visible(&path, Vec2::new(0.0, 1.0), 0.4, |_, _| true)
            .unwrap();
        assert!((q - Vec2::new(0.0, 0.6)).norm() < 1e-9, "{q:?}");
    }

    proptest::proptest! {
        /// Any path, walker and distance: no panic (a progress a rounding error past a
        /// segment's end once made `clamp` panic), the carrot on the path, the progress
        /// never going back.
        #[test]
        fn the_carrot_never_panics_and_never_goes_back(
            pts in proptest::collection::vec((-3.0..3.0f64, -3.0..3.0f64), 2..8),
            walk in proptest::collection::vec((-3.0..3.0f64, -3.0..3.0f64), 1..20),
            ahead in 0.0..2.0f64,
        ) {
            let path: Vec<Vec2> = pts.iter().map(|&(x, y)| Vec2::new(x, y)).collect();
            let mut c = Carrot::default();
            let mut last = 0.0;
            for &(x, y) in &walk {
                let got = c.next(&path, Vec2::new(x, y), ahead);
                proptest::prop_assert!(c.progress >= last);
                last = c.progress;
                if let Some((q, _)) = got {
                    let on = path.windows(2).any(|w| segment_distance(q, w[0], w[1]) < 1e-9);
                    proptest::prop_assert!(on, "{:?}", q);
                }
            }
        }
    }

    #[test]
    fn the_path_goes_round_a_wall() {
        // A wall across x = 0 from y = -0.6 to 0.6.
        let wall = ConvexPolygon::from_box(-0.05, -0.6, 0.05, 0.6).unwrap();
        let (s, t) = (Vec2::new(-1.0, 0.0), Vec2::new(1.0, 0.0));
        let g = Guide::new(
            t,
            &Field {
                circles: &[],
                polygons: std::slice::from_ref(&wall),
                bounds: (Vec2::new(-1.0, -0.6), Vec2::new(1.0, 0.6)),
                margin: 1.0,
                h: 0.05,
                inflate: 0.04,
            },
        );
        assert!(!g.visible(s, t));
        let p = g.path(s, t).unwrap();
        assert!(p.len() >= 3);
        for w in p.windows(2) {
            assert!(g.visible(w[0], w[1]), "{w:?}");
        }
        let l = path_length(&p);
        // The taut path round a corner (0.05 + 0.04, 0.6 + 0.04) and back: ≈ 2 · 1.18.
        assert!(l > 2.3 && l < 2.5, "{l}");
        let d = g.distance(s);
        assert!(d >= l - 0.05 && d < l * 1.1, "{d} vs {l}");
        // The carrot runs along the path.
        let (c, _) = Carrot::default().next(&p, s, 0.5).unwrap();
        assert!((c - s).norm() > 0.45);
        assert!(Carrot::default().next(&p, s, 10.0).is_none());
        // Closed in: no path.
        let ring: Vec<Circle> = (0..24)
            .map(|k| {
                let a = std::f64::consts::TAU * f64::from(k) / 24.0;
                Circle::new(1.0 + 0.4 * a.cos(), 0.4 * a.sin(), 0.08)
            })
            .collect();
        let g = Guide::new(
            t,
            &Field {
                circles: &ring,
                polygons: &[],
                bounds: (Vec2::new(-1.0, -0.6), Vec2::new(1.5, 0.6)),
                margin: 1.0,
                h: 0.05,
                inflate: 0.04,
            },
        );
        assert!(g.path(s, t).is_none());
        assert!(!g.distance(s).is_finite());
    }

    /// The stopped search gives the full field's path, point for point, on generated
    /// scenes of every kind (their starts often stand within the grown obstacles, so the
    /// blocked-start case is covered), at their own distances and at 2–6 m, with the
    /// planner's two inflations (half a foot's width, [`body_half_width`]) and a wider one.
    #[test]
    fn path_between_is_the_full_fields_path() {
        use crate::experiments::scenes::{generate_spread, SceneKind, Spread, ALL_KINDS};
        let robot = crate::robot::RobotConfig::default();
        let far = Spread::parse_distance("2,6").unwrap();
        let body = body_half_width(&robot, crate::env::sim::StepClip::new(&robot).geometry());
        let (mut n, mut blocked_start) = (0, 0);
        for kind in ALL_KINDS.into_iter().filter(|k| *k != SceneKind::No) {
            for spread in [Spread::DEFAULT, far] {
                if kind.paper().is_some() && spread.distance.is_some() {
                    continue;
                }
                for i in 0..12 {
                    let sc = generate_spread(kind, &robot, 21, i, &spread).unwrap();
                    let (s, t) = (sc.start.1.position(), sc.target.1.position());
                    let b = sc.planning_bounds(1.0);
                    for inflate in [0.5 * robot.foot_width, body, 0.4] {
                        let field = Field {
                            circles: &sc.circles,
                            polygons: &sc.polygons,
                            bounds: b,
                            margin: 1.0,
                            h: 0.05,
                            inflate,
                        };
                        let full = Guide::new(t, &field);
                        let (si, sj) = full.cell_of(s);
                        blocked_start += usize::from(!full.dist[sj * full.nx + si].is_finite());
                        let stopped = Guide::path_between(s, t, &field);
                        assert_eq!(stopped, full.path(s, t), "{} {i}", kind.name());
                        n += 1;
                    }
                }
            }
        }
        assert!(
            n > 200 && blocked_start > 0,
            "{n} paths, {blocked_start} blocked starts"
        );
    }
}
