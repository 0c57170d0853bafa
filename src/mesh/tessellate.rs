//! T1: tessellation of planar 3D polygons into triangles (8.5.1, "Poligonokra és háromszögekre
//! való felbontás").
//!
//! Steps, as in the text:
//! 1. The polygon's normal by Newell's method (the sum of the edges' cross terms, exact for
//!    planar polygons of any convexity), then the projection plane: drop the coordinate whose
//!    normal component is largest in magnitude (8.5.1: "kidobjuk azt a koordinátát, amely a
//!    legnagyobb nagyságú a poligon normálvektorában"), which keeps the projected area largest.
//! 2. Checks that the text warns about: every vertex within a tolerance of the plane, no zero
//!    area, no repeated consecutive vertices, no two edges crossing or touching, every hole
//!    inside the outer ring and outside the other holes. Each failure is a [`TessError`].
//! 3. Holes are joined to the outer ring by bridge edges (D. Eberly, "Triangulation by Ear
//!    Clipping", Geometric Tools, 2002, §3–4: from the hole's rightmost vertex to a visible
//!    outer vertex found by a ray cast), turning a polygon with holes into one weakly simple
//!    polygon.
//! 4. Ear clipping (G. H. Meisters, "Polygons have ears", 1975): repeatedly cut off a convex
//!    corner whose triangle contains no reflex vertex; O(n²).
//!
//! The output keeps the input's winding: triangles turn the same way around the normal as the
//! outer ring does.

use glam::{DVec2, DVec3, Vec3};

/// Why a polygon could not be tessellated. Vertex numbers count the outer ring first, then the
/// holes in order (the same numbering as [`Tessellation::triangles`]).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TessError {
    /// A ring with fewer than three vertices.
    #[error("ring {ring} has {count} vertices (expected at least 3)")]
    TooFewVertices {
        /// 0 for the outer ring, `1 + h` for hole `h`.
        ring: usize,
        /// Its vertex count.
        count: usize,
    },
    /// A coordinate that is NaN or infinite.
    #[error("vertex {vertex} is not finite ({value:?})")]
    NonFinite {
        /// The vertex.
        vertex: usize,
        /// Its position.
        value: Vec3,
    },
    /// Zero area (all vertices collinear or coincident) or two consecutive equal vertices.
    #[error("degenerate polygon: {reason}")]
    Degenerate {
        /// What makes it degenerate.
        reason: String,
    },
    /// A vertex farther from the polygon's plane than the tolerance.
    #[error(
        "non-planar polygon: vertex {vertex} is {distance} from the plane (tolerance {tolerance})"
    )]
    NonPlanar {
        /// The vertex farthest from the plane.
        vertex: usize,
        /// Its distance.
        distance: f32,
        /// The tolerance in force.
        tolerance: f32,
    },
    /// Two edges cross or touch (each edge named by its first and second vertex).
    #[error("self-intersecting polygon: edge {a:?} meets edge {b:?}")]
    SelfIntersecting {
        /// One edge.
        a: (usize, usize),
        /// The other edge.
        b: (usize, usize),
    },
    /// A hole not inside the outer ring, or inside another hole.
    #[error("hole {hole} is not inside the outer ring and outside the other holes")]
    HoleOutside {
        /// The hole (0-based).
        hole: usize,
    },
    /// A tolerance that is negative or not finite.
    #[error("planarity tolerance {0} is not a finite number >= 0")]
    BadTolerance(f32),
}

/// The result of [`tessellate`].
#[derive(Debug, Clone, PartialEq)]
pub struct Tessellation {
    /// Triangles as indices into the outer ring followed by the holes.
    pub triangles: Vec<[u32; 3]>,
    /// The polygon's unit normal (Newell), the direction the outer ring turns around.
    pub normal: Vec3,
    /// The coordinate dropped for the projection (0 = x, 1 = y, 2 = z).
    pub dropped_axis: usize,
}

/// Options of [`tessellate`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TessOptions {
    /// Largest allowed distance of a vertex from the polygon's plane, relative to the diagonal
    /// of the polygon's bounding box.
    pub planarity_tolerance: f32,
}

impl Default for TessOptions {
    fn default() -> Self {
        TessOptions {
            planarity_tolerance: 1e-4,
        }
    }
}

/// Newell's normal of a closed ring (twice the vector area).
pub fn newell_normal(ring: &[Vec3]) -> Vec3 {
    let mut n = DVec3::ZERO;
    for i in 0..ring.len() {
        let a = ring[i].as_dvec3();
        let b = ring[(i + 1) % ring.len()].as_dvec3();
        n += DVec3::new(
            (a.y - b.y) * (a.z + b.z),
            (a.z - b.z) * (a.x + b.x),
            (a.x - b.x) * (a.y + b.y),
        );
    }
    n.as_vec3()
}

/// The coordinate to drop for the projection: the largest normal component in magnitude
/// (ties go to the later axis, so a normal `(1, 1, 1)` projects onto xy).
pub fn projection_axis(normal: Vec3) -> usize {
    let a = normal.abs();
    if a.x > a.y && a.x > a.z {
        0
    } else if a.y > a.z {
        1
    } else {
        2
    }
}

fn project(p: Vec3, axis: usize) -> DVec2 {
    let p = p.as_dvec3();
    // Cyclic order keeps the 2D frame right-handed with the dropped axis as "up".
    match axis {
        0 => DVec2::new(p.y, p.z),
        1 => DVec2::new(p.z, p.x),
        _ => DVec2::new(p.x, p.y),
    }
}

fn cross2(o: DVec2, a: DVec2, b: DVec2) -> f64 {
    (a - o).perp_dot(b - o)
}

fn signed_area(points: &[DVec2], ring: &[usize]) -> f64 {
    let mut s = 0.0;
    for i in 0..ring.len() {
        let a = points[ring[i]];
        let b = points[ring[(i + 1) % ring.len()]];
        s += a.perp_dot(b);
    }
    0.5 * s
}

/// Tessellates a planar polygon with optional holes. See the module documentation for the
/// method; errors are returned for input the text calls degenerate or self-intersecting.
pub fn tessellate(
    outer: &[Vec3],
    holes: &[&[Vec3]],
    options: &TessOptions,
) -> Result<Tessellation, TessError> {
    if !(options.planarity_tolerance >= 0.0 && options.planarity_tolerance.is_finite()) {
        return Err(TessError::BadTolerance(options.planarity_tolerance));
    }
    let rings: Vec<&[Vec3]> = std::iter::once(outer)
        .chain(holes.iter().copied())
        .collect();
    let mut all: Vec<Vec3> = Vec::new();
    let mut ring_idx: Vec<Vec<usize>> = Vec::new();
    for (r, ring) in rings.iter().enumerate() {
        if ring.len() < 3 {
            return Err(TessError::TooFewVertices {
                ring: r,
                count: ring.len(),
            });
        }
        ring_idx.push((all.len()..all.len() + ring.len()).collect());
        all.extend_from_slice(ring);
    }
    for (i, p) in all.iter().enumerate() {
        if !p.is_finite() {
            return Err(TessError::NonFinite {
                vertex: i,
                value: *p,
            });
        }
    }
    for ring in &ring_idx {
        for k in 0..ring.len() {
            let (a, b) = (ring[k], ring[(k + 1) % ring.len()]);
            if all[a] == all[b] {
                return Err(TessError::Degenerate {
                    reason: format!("vertices {a} and {b} coincide"),
                });
            }
        }
    }
    let (lo, hi) = all
        .iter()
        .fold((all[0], all[0]), |(l, h), &p| (l.min(p), h.max(p)));
    let diag = (hi - lo).length();
    let n = newell_normal(outer);
    // Twice the area against the squared size: below this the ring has no usable area.
    if n.length().is_nan() || n.length() <= 1e-9 * diag * diag {
        return Err(TessError::Degenerate {
            reason: "the outer ring has zero area (collinear or coincident vertices)".into(),
        });
    }
    let normal = n.normalize();
    let centroid = outer.iter().copied().sum::<Vec3>() / outer.len() as f32;
    let tolerance = options.planarity_tolerance * diag;
    let (mut worst, mut worst_d) = (0, 0.0f32);
    for (i, p) in all.iter().enumerate() {
        let d = (*p - centroid).dot(normal).abs();
        if d > worst_d {
            (worst, worst_d) = (i, d);
        }
    }
    if worst_d > tolerance {
        return Err(TessError::NonPlanar {
            vertex: worst,
            distance: worst_d,
            tolerance,
        });
    }
    let axis = projection_axis(normal);
    let pts: Vec<DVec2> = all.iter().map(|&p| project(p, axis)).collect();
    check_simple(&pts, &ring_idx)?;
    // Work with a counter-clockwise outer ring and clockwise holes in the plane; remember
    // whether the projection mirrored the input so the output can be turned back.
    let outer_area = signed_area(&pts, &ring_idx[0]);
    if outer_area.abs() <= 1e-12 * (diag as f64).powi(2) {
        return Err(TessError::Degenerate {
            reason: "the projected outer ring has zero area".into(),
        });
    }
    let mirrored = outer_area < 0.0;
    if mirrored {
        ring_idx[0].reverse();
    }
    for (h, ring) in ring_idx.iter_mut().enumerate().skip(1) {
        if signed_area(&pts, ring).abs() <= 1e-12 * (diag as f64).powi(2) {
            return Err(TessError::Degenerate {
                reason: format!("hole {} has zero area", h - 1),
            });
        }
        if signed_area(&pts, ring) > 0.0 {
            ring.reverse();
        }
    }
    check_holes(&pts, &ring_idx)?;
    let merged = bridge_holes(&pts, &ring_idx);
    let mut triangles = ear_clip(&pts, merged);
    if mirrored {
        for t in &mut triangles {
            t.swap(1, 2);
        }
    }
    Ok(Tessellation {
        triangles,
        normal,
        dropped_axis: axis,
    })
}

/// Segment intersection including touching and collinear overlap.
fn segments_meet(p1: DVec2, p2: DVec2, q1: DVec2, q2: DVec2) -> bool {
    let d1 = cross2(q1, q2, p1);
    let d2 = cross2(q1, q2, p2);
    let d3 = cross2(p1, p2, q1);
    let d4 = cross2(p1, p2, q2);
    if ((d1 > 0.0 && d2 < 0.0) || (d1 < 0.0 && d2 > 0.0))
        && ((d3 > 0.0 && d4 < 0.0) || (d3 < 0.0 && d4 > 0.0))
    {
        return true;
    }
    let on = |a: DVec2, b: DVec2, p: DVec2, d: f64| {
        d == 0.0
            && p.x >= a.x.min(b.x)
            && p.x <= a.x.max(b.x)
            && p.y >= a.y.min(b.y)
            && p.y <= a.y.max(b.y)
    };
    on(q1, q2, p1, d1) || on(q1, q2, p2, d2) || on(p1, p2, q1, d3) || on(p1, p2, q2, d4)
}

/// No two edges of any rings may meet except consecutive edges of one ring at their shared
/// vertex.
fn check_simple(pts: &[DVec2], rings: &[Vec<usize>]) -> Result<(), TessError> {
    let mut edges: Vec<(usize, usize, usize, usize)> = Vec::new(); // (ring, k, a, b)
    for (r, ring) in rings.iter().enumerate() {
        for k in 0..ring.len() {
            edges.push((r, k, ring[k], ring[(k + 1) % ring.len()]));
        }
    }
    // Sort by the lower x so that only edges with overlapping x ranges are compared.
    let mut order: Vec<usize> = (0..edges.len()).collect();
    let min_x = |e: &(usize, usize, usize, usize)| pts[e.2].x.min(pts[e.3].x);
    let max_x = |e: &(usize, usize, usize, usize)| pts[e.2].x.max(pts[e.3].x);
    order.sort_by(|&i, &j| min_x(&edges[i]).total_cmp(&min_x(&edges[j])));
    for (oi, &i) in order.iter().enumerate() {
        let ei = edges[i];
        for &j in &order[oi + 1..] {
            let ej = edges[j];
            if min_x(&ej) > max_x(&ei) {
                break;
            }
            let len = rings[ei.0].len();
            let adjacent = ei.0 == ej.0 && ((ei.1 + 1) % len == ej.1 || (ej.1 + 1) % len == ei.1);
            if adjacent {
                // Consecutive edges share one vertex; they still must not fold back onto
                // each other (collinear overlap).
                let (shared, a, b) = if ei.3 == ej.2 {
                    (ei.3, ei.2, ej.3)
                } else {
                    (ei.2, ei.3, ej.2)
                };
                let (s, pa, pb) = (pts[shared], pts[a], pts[b]);
                if len > 3 && cross2(s, pa, pb) == 0.0 && (pa - s).dot(pb - s) > 0.0 {
                    return Err(TessError::SelfIntersecting {
                        a: (ei.2, ei.3),
                        b: (ej.2, ej.3),
                    });
                }
                continue;
            }
            if segments_meet(pts[ei.2], pts[ei.3], pts[ej.2], pts[ej.3]) {
                return Err(TessError::SelfIntersecting {
                    a: (ei.2, ei.3),
                    b: (ej.2, ej.3),
                });
            }
        }
    }
    Ok(())
}

/// Even-odd point in polygon.
fn inside(pts: &[DVec2], ring: &[usize], p: DVec2) -> bool {
    let mut c = false;
    for k in 0..ring.len() {
        let a = pts[ring[k]];
        let b = pts[ring[(k + 1) % ring.len()]];
        if (a.y > p.y) != (b.y > p.y) {
            let x = a.x + (p.y - a.y) / (b.y - a.y) * (b.x - a.x);
            if p.x < x {
                c = !c;
            }
        }
    }
    c
}

fn check_holes(pts: &[DVec2], rings: &[Vec<usize>]) -> Result<(), TessError> {
    // Edges do not meet (checked before), so one vertex decides containment.
    for (h, ring) in rings.iter().enumerate().skip(1) {
        let p = pts[ring[0]];
        if !inside(pts, &rings[0], p) {
            return Err(TessError::HoleOutside { hole: h - 1 });
        }
        for (g, other) in rings.iter().enumerate().skip(1) {
            if g != h && inside(pts, other, p) {
                return Err(TessError::HoleOutside { hole: h - 1 });
            }
        }
    }
    Ok(())
}

/// Joins every hole to the outer ring with a bridge edge (Eberly §4), rightmost hole first,
/// so that each ray cast sees the holes already joined.
fn bridge_holes(pts: &[DVec2], rings: &[Vec<usize>]) -> Vec<usize> {
    let mut poly = rings[0].clone();
    let mut holes: Vec<&Vec<usize>> = rings[1..].iter().collect();
    let max_x = |r: &Vec<usize>| r.iter().map(|&i| pts[i].x).fold(f64::MIN, f64::max);
    holes.sort_by(|a, b| max_x(b).total_cmp(&max_x(a)));
    for hole in holes {
        let (hk, &m) = hole
            .iter()
            .enumerate()
            .max_by(|a, b| pts[*a.1].x.total_cmp(&pts[*b.1].x))
            .unwrap_or((0, &hole[0]));
        let mp = pts[m];
        let Some(pk) = visible_vertex(pts, &poly, mp) else {
            continue;
        };
        // poly[..=pk], then the hole from M around back to M, then P again and the rest.
        let mut merged = Vec::with_capacity(poly.len() + hole.len() + 2);
        merged.extend_from_slice(&poly[..=pk]);
        for k in 0..=hole.len() {
            merged.push(hole[(hk + k) % hole.len()]);
        }
        merged.push(poly[pk]);
        merged.extend_from_slice(&poly[pk + 1..]);
        poly = merged;
    }
    poly
}

/// A vertex of `poly` (counter-clockwise) that `m`, a point inside it, sees: the ray to +x
/// hits an edge; its endpoint with the larger x is visible unless reflex vertices lie in the
/// triangle between, in which case the one at the smallest angle to the ray is.
fn visible_vertex(pts: &[DVec2], poly: &[usize], m: DVec2) -> Option<usize> {
    let n = poly.len();
    let mut best: Option<(f64, usize)> = None; // (x of the hit, edge index)
    for k in 0..n {
        let a = pts[poly[k]];
        let b = pts[poly[(k + 1) % n]];
        // The outer ring is counter-clockwise, so an edge seen from inside to the right goes
        // from below to above.
        if a.y <= m.y && b.y >= m.y && a.y != b.y {
            let x = a.x + (m.y - a.y) / (b.y - a.y) * (b.x - a.x);
            if x >= m.x && best.is_none_or(|(bx, _)| x < bx) {
                best = Some((x, k));
            }
        } else if a.y == m.y && b.y == m.y && a.x.max(b.x) >= m.x {
            let x = a.x.min(b.x).max(m.x);
            if best.is_none_or(|(bx, _)| x < bx) {
                best = Some((x, k));
            }
        }
    }
    let (hx, k) = best?;
    let hit = DVec2::new(hx, m.y);
    let (ka, kb) = (k, (k + 1) % n);
    let pk = if pts[poly[ka]].x > pts[poly[kb]].x {
        ka
    } else {
        kb
    };
    let p = pts[poly[pk]];
    if p == hit {
        return Some(pk);
    }
    // Reflex vertices strictly inside the triangle (m, hit, p) would block the bridge.
    let mut choice = pk;
    let mut best_angle = f64::MAX;
    let mut best_dist = f64::MAX;
    let (t0, t1, t2) = if cross2(m, hit, p) > 0.0 {
        (m, hit, p)
    } else {
        (m, p, hit)
    };
    for j in 0..n {
        let prev = pts[poly[(j + n - 1) % n]];
        let cur = pts[poly[j]];
        let next = pts[poly[(j + 1) % n]];
        if cross2(prev, cur, next) >= 0.0 || j == pk {
            continue;
        }
        if cross2(t0, t1, cur) >= 0.0 && cross2(t1, t2, cur) >= 0.0 && cross2(t2, t0, cur) >= 0.0 {
            let d = cur - m;
            let angle = (d.y.abs()).atan2(d.x);
            let dist = d.length_squared();
            if angle < best_angle || (angle == best_angle && dist < best_dist) {
                best_angle = angle;
                best_dist = dist;
                choice = j;
            }
        }
    }
    Some(choice)
}

/// Ear clipping of a counter-clockwise, weakly simple polygon given as indices into `pts`.
fn ear_clip(pts: &[DVec2], poly: Vec<usize>) -> Vec<[u32; 3]> {
    let n = poly.len();
    let mut out = Vec::with_capacity(n.saturating_sub(2));
    if n < 3 {
        return out;
    }
    let mut prev: Vec<usize> = (0..n).map(|i| (i + n - 1) % n).collect();
    let mut next: Vec<usize> = (0..n).map(|i| (i + 1) % n).collect();
    let mut alive = vec![true; n];
    let mut remaining = n;
    let reflex = |prev: &[usize], next: &[usize], i: usize| {
        cross2(pts[poly[prev[i]]], pts[poly[i]], pts[poly[next[i]]]) <= 0.0
    };
    let is_ear = |prev: &[usize], next: &[usize], alive: &[bool], i: usize| {
        let (a, b, c) = (pts[poly[prev[i]]], pts[poly[i]], pts[poly[next[i]]]);
        if cross2(a, b, c) <= 0.0 {
            return false;
        }
        // A reflex vertex on or inside the candidate triangle blocks it; vertices at the
        // corners' positions (the two copies a bridge makes) do not.
        let mut j = next[next[i]];
        while j != prev[i] {
            if alive[j] && reflex(prev, next, j) {
                let p = pts[poly[j]];
                if p != a
                    && p != b
                    && p != c
                    && cross2(a, b, p) >= 0.0
                    && cross2(b, c, p) >= 0.0
                    && cross2(c, a, p) >= 0.0
                {
                    return false;
                }
            }
            j = next[j];
        }
        true
    };
    let mut i = 0;
    let mut since_clip = 0;
    while remaining > 3 {
        if is_ear(&prev, &next, &alive, i) {
            out.push([poly[prev[i]] as u32, poly[i] as u32, poly[next[i]] as u32]);
            let (p, q) = (prev[i], next[i]);
            next[p] = q;
            prev[q] = p;
            alive[i] = false;
            remaining -= 1;
            since_clip = 0;
            i = p;
            continue;
        }
        i = next[i];
        since_clip += 1;
        if since_clip > remaining {
            // Rounding left no strict ear (near-collinear runs): clip the corner with the
            // largest positive turn, or any corner, so the loop ends; the area is unchanged
            // up to rounding.
            let mut j = i;
            let mut best = i;
            let mut best_c = f64::MIN;
            for _ in 0..remaining {
                let c = cross2(pts[poly[prev[j]]], pts[poly[j]], pts[poly[next[j]]]);
                if c > best_c {
                    best_c = c;
                    best = j;
                }
                j = next[j];
            }
            i = best;
            out.push([poly[prev[i]] as u32, poly[i] as u32, poly[next[i]] as u32]);
            let (p, q) = (prev[i], next[i]);
            next[p] = q;
            prev[q] = p;
            alive[i] = false;
            remaining -= 1;
            since_clip = 0;
            i = p;
        }
    }
    let a = poly[prev[i]];
    let b = poly[i];
    let c = poly[next[i]];
    if cross2(pts[a], pts[b], pts[c]) != 0.0 {
        out.push([a as u32, b as u32, c as u32]);
    }
    out
}

/// The area of a polygon with holes in 3D: the outer ring's area minus the holes'.
pub fn polygon_area(outer: &[Vec3], holes: &[&[Vec3]]) -> f32 {
    let a = newell_normal(outer).length() * 0.5;
    a - holes
        .iter()
        .map(|h| newell_normal(h).length() * 0.5)
        .sum::<f32>()
}
