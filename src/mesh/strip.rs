//! T2: triangle strips and fans (8.5.2, "Háromszögsávok és hálók").
//!
//! * A *sequential strip* `v0, v1, …, v_{n−1}` holds the triangles `(v_i, v_{i+1}, v_{i+2})`,
//!   every odd one with its first two vertices exchanged so that all keep one winding (fig.
//!   8.2); `m` triangles cost `m + 2` vertices (8.1).
//! * A *swap* exchanges the two vertices the next triangle is built on; OpenGL and Vulkan have
//!   no swap command, so it is sent as the older of the two again (fig. 8.3: `v0 v1 v2 v3 v2 v4`),
//!   one extra vertex and one zero-area triangle. [`StripOptions::swaps`] allows them; without
//!   swaps a strip ends where one would be needed (a strictly sequential strip).
//! * [`stripify`] is the improved SGI greedy algorithm of the text: start at the triangle of
//!   lowest degree (fewest unused neighbours), ties broken by the lowest sum of the neighbours'
//!   degrees, then by index; build a strip across each of its three edges, extend each backwards
//!   from the start, keep the longest; repeat until every triangle is in a strip. The first
//!   triangle of a strip fixes the winding of all (fig. 8.2, 8.5): when the orientation of the
//!   first triangle and the vertex order the rest of the strip needs disagree, the first vertex
//!   is sent twice (fig. 8.5 (b)).
//! * Fans (fig. 8.4): a convex polygon `v0 … v_{n−1}` is the fan `(v0, v_{i+1}, v_{i+2})`.
//! * Output: one index buffer with primitive restart ([`RESTART`], Vulkan's
//!   `primitiveRestartEnable` with `VK_INDEX_TYPE_UINT32`), or all strips joined by zero-area
//!   triangles into one strip.
//! * [`check_strips`] expands any of these back to triangles and compares the oriented
//!   triangle multiset with the input.
//!
//! Strips only cross edges shared by exactly two triangles with opposite directions (see
//! [`crate::mesh::TriMesh::topology`]); triangles with a repeated index cannot be drawn by a
//! strip and are skipped and counted.

use std::cmp::Reverse;
use std::collections::BinaryHeap;

use glam::Vec3;

use super::indexed::{canonical_triangle_set, oriented_adjacency, repeats_index};
use super::{Error, Result};

/// The primitive-restart index for 32-bit index buffers (GL: `glPrimitiveRestartIndex`; Vulkan
/// uses all ones).
pub const RESTART: u32 = u32::MAX;

/// Options of [`stripify`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct StripOptions {
    /// Allow swaps (a re-sent vertex) inside a strip; `false` builds strictly sequential strips.
    pub swaps: bool,
}

impl Default for StripOptions {
    fn default() -> Self {
        StripOptions { swaps: true }
    }
}

/// Strips of a mesh and what building them cost.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct Stripification {
    /// Each strip's vertex sequence, swaps and winding fixes included.
    pub strips: Vec<Vec<u32>>,
    /// Input triangles with a repeated index, which no strip can hold.
    pub skipped_degenerate: usize,
    /// Swaps sent as a repeated vertex.
    pub swaps: usize,
    /// Strips whose first vertex was sent twice to keep the winding.
    pub winding_fixes: usize,
}

impl Stripification {
    /// Triangles drawn (zero-area ones from swaps excluded).
    pub fn triangle_count(&self) -> usize {
        self.strips
            .iter()
            .map(|s| expand_strip(s, None).len())
            .sum()
    }

    /// All strips in one index buffer separated by [`RESTART`].
    pub fn restart_indices(&self) -> Vec<u32> {
        let mut out = Vec::new();
        for (i, s) in self.strips.iter().enumerate() {
            if i > 0 {
                out.push(RESTART);
            }
            out.extend_from_slice(s);
        }
        out
    }

    /// All strips joined into one strip by repeating the last vertex of one and the first of
    /// the next (plus one more when needed so that every strip starts at an even position and
    /// keeps its winding).
    pub fn degenerate_joined(&self) -> Vec<u32> {
        let mut out: Vec<u32> = Vec::new();
        for s in &self.strips {
            let (Some(&first), Some(&last)) = (s.first(), out.last()) else {
                out.extend_from_slice(s);
                continue;
            };
            out.push(last);
            out.push(first);
            if out.len() % 2 == 1 {
                out.push(first);
            }
            out.extend_from_slice(s);
        }
        out
    }

    /// Length (triangles drawn) of each strip.
    pub fn lengths(&self) -> Vec<usize> {
        self.strips
            .iter()
            .map(|s| expand_strip(s, None).len())
            .collect()
    }
}

/// Expands a strip index buffer to triangles with the GL/Vulkan rule (odd triangles have their
/// first two vertices exchanged), restarting at `restart` when given and dropping triangles
/// with a repeated index (the zero-area ones swaps and joins make).
pub fn expand_strip(indices: &[u32], restart: Option<u32>) -> Vec<[u32; 3]> {
    let mut out = Vec::new();
    let segments: Vec<&[u32]> = match restart {
        Some(r) => indices.split(|&i| i == r).collect(),
        None => vec![indices],
    };
    for seg in segments {
        for i in 0..seg.len().saturating_sub(2) {
            let t = if i % 2 == 0 {
                [seg[i], seg[i + 1], seg[i + 2]]
            } else {
                [seg[i + 1], seg[i], seg[i + 2]]
            };
            if !repeats_index(t) {
                out.push(t);
            }
        }
    }
    out
}

/// Expands a fan `v0, v1, …` to the triangles `(v0, v_{i+1}, v_{i+2})`.
pub fn expand_fan(fan: &[u32]) -> Vec<[u32; 3]> {
    (0..fan.len().saturating_sub(2))
        .map(|i| [fan[0], fan[i + 1], fan[i + 2]])
        .filter(|&t| !repeats_index(t))
        .collect()
}

/// The fan of a convex polygon given by vertex indices in winding order: the polygon itself,
/// after checking that it is convex and planar enough for a fan to cover it exactly
/// (every corner turns the same way around the Newell normal).
pub fn convex_fan(positions: &[Vec3], polygon: &[u32]) -> Result<Vec<u32>> {
    if polygon.len() < 3 {
        return Err(Error::InvalidParameter {
            name: "polygon",
            value: format!("{} vertices", polygon.len()),
            expected: "at least 3 vertices",
        });
    }
    let mut pts = Vec::with_capacity(polygon.len());
    for &i in polygon {
        let p = positions.get(i as usize).ok_or(Error::InvalidParameter {
            name: "polygon index",
            value: i.to_string(),
            expected: "an index below the vertex count",
        })?;
        pts.push(*p);
    }
    let n = super::tessellate::newell_normal(&pts);
    let k = pts.len();
    for i in 0..k {
        let (a, b, c) = (pts[i], pts[(i + 1) % k], pts[(i + 2) % k]);
        if (b - a).cross(c - b).dot(n) < 0.0 {
            return Err(Error::InvalidParameter {
                name: "polygon",
                value: format!("reflex corner at vertex {}", polygon[(i + 1) % k]),
                expected: "a convex polygon (use tessellate for concave ones)",
            });
        }
    }
    Ok(polygon.to_vec())
}

/// A fan as one strip, with the swaps it needs (8.5.2: "Bármelyik háromszög-legyező átalakítható
/// háromszögsávvá (amely sok cserét fog tartalmazni)").
pub fn fan_to_strip(fan: &[u32]) -> Option<Vec<u32>> {
    encode_strip(&expand_fan(fan)).map(|e| e.indices)
}

/// A strip encoded from an ordered list of triangles.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct EncodedStrip {
    /// The vertex sequence.
    pub indices: Vec<u32>,
    /// Swaps sent as a repeated vertex.
    pub swaps: usize,
    /// Whether the first vertex was doubled to keep the winding.
    pub winding_fix: bool,
}

/// Encodes triangles, each sharing an edge with the one before and a different edge with the
/// one after, as one strip with swaps: `None` when the list is not such a sequence.
///
/// The first triangle is sent in its own winding starting at the vertex it does not share
/// with the second; when the rest of the strip needs its other two vertices the other way
/// round, they are exchanged and the first vertex doubled instead of spending a swap. Each
/// later triangle costs one vertex, plus one for a swap when it leaves through the edge of the
/// older register vertex.
pub fn encode_strip(tris: &[[u32; 3]]) -> Option<EncodedStrip> {
    let first = *tris.first()?;
    if tris.len() == 1 {
        return Some(EncodedStrip {
            indices: first.to_vec(),
            swaps: 0,
            winding_fix: false,
        });
    }
    let shared = |t: [u32; 3], u: [u32; 3]| t.iter().filter(|v| u.contains(v)).count();
    let t1 = tris[1];
    let k0 = (0..3).find(|&k| !t1.contains(&first[k]))?;
    if shared(first, t1) != 2 {
        return None;
    }
    let (s0, mut s1, mut s2) = (first[k0], first[(k0 + 1) % 3], first[(k0 + 2) % 3]);
    let mut out = Vec::with_capacity(tris.len() + 4);
    let mut winding_fix = false;
    // With registers (s1, s2) the second triangle leaves through (s2, x1) for free; if the
    // third triangle wants (s1, x1), exchange s1, s2 and double s0 to keep the winding.
    if tris.len() > 2 {
        let x1 = third(t1, s1, s2)?;
        let t2 = tris[2];
        if t2.contains(&s1) && t2.contains(&x1) && !t2.contains(&s2) {
            std::mem::swap(&mut s1, &mut s2);
            winding_fix = true;
            out.push(s0);
        }
    }
    out.extend_from_slice(&[s0, s1, s2]);
    let (mut a, mut b) = (s1, s2);
    let mut swaps = 0;
    for i in 1..tris.len() {
        let t = tris[i];
        let x = third(t, a, b)?;
        if let Some(&next) = tris.get(i + 1) {
            let via_b = next.contains(&b) && next.contains(&x);
            let via_a = next.contains(&a) && next.contains(&x);
            if via_b {
                out.push(x);
                (a, b) = (b, x);
            } else if via_a {
                out.push(a);
                out.push(x);
                swaps += 1;
                (a, b) = (a, x);
            } else {
                return None;
            }
        } else {
            out.push(x);
        }
    }
    Some(EncodedStrip {
        indices: out,
        swaps,
        winding_fix,
    })
}

/// The vertex of `t` other than `a` and `b`, when `t` holds both.
fn third(t: [u32; 3], a: u32, b: u32) -> Option<u32> {
    if !(t.contains(&a) && t.contains(&b)) || a == b {
        return None;
    }
    t.iter().copied().find(|&v| v != a && v != b)
}

/// Where [`check_strips`] found a difference.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("strip triangles differ from the input: {missing_count} missing (first {missing:?}), {extra_count} extra (first {extra:?})")]
pub struct StripMismatch {
    /// Number of input triangles not drawn (with their winding).
    pub missing_count: usize,
    /// The first few of them, canonically rotated.
    pub missing: Vec<[u32; 3]>,
    /// Number of drawn triangles not in the input.
    pub extra_count: usize,
    /// The first few of them.
    pub extra: Vec<[u32; 3]>,
}

/// Expands a strip index buffer (with `restart` when it uses primitive restart) and checks that
/// it draws exactly the input's triangles, each with its winding, as a multiset; input triangles
/// with a repeated index are left out of the comparison (a strip cannot draw them).
pub fn check_strips(
    input: &[[u32; 3]],
    indices: &[u32],
    restart: Option<u32>,
) -> Result<(), StripMismatch> {
    let drawable: Vec<[u32; 3]> = input
        .iter()
        .copied()
        .filter(|&t| !repeats_index(t))
        .collect();
    compare_sets(&drawable, &expand_strip(indices, restart))
}

/// Compares two triangle lists as oriented multisets.
pub(crate) fn compare_sets(a: &[[u32; 3]], b: &[[u32; 3]]) -> Result<(), StripMismatch> {
    let a = canonical_triangle_set(a);
    let b = canonical_triangle_set(b);
    if a == b {
        return Ok(());
    }
    let (mut i, mut j) = (0, 0);
    let (mut missing, mut extra) = (Vec::new(), Vec::new());
    while i < a.len() || j < b.len() {
        match (a.get(i), b.get(j)) {
            (Some(x), Some(y)) if x == y => {
                i += 1;
                j += 1;
            }
            (Some(x), Some(y)) if x < y => {
                missing.push(*x);
                i += 1;
            }
            (Some(x), None) => {
                missing.push(*x);
                i += 1;
            }
            (_, Some(y)) => {
                extra.push(*y);
                j += 1;
            }
            (None, None) => break,
        }
    }
    Err(StripMismatch {
        missing_count: missing.len(),
        extra_count: extra.len(),
        missing: missing.into_iter().take(8).collect(),
        extra: extra.into_iter().take(8).collect(),
    })
}

const NONE: u32 = u32::MAX;

struct StripBuilder<'a> {
    tris: &'a [[u32; 3]],
    adj: Vec<[u32; 3]>,
    used: Vec<bool>,
    /// Trial stamp per triangle: taken by the trial strip being built.
    stamp: Vec<u32>,
    trial: u32,
    swaps: bool,
}

impl StripBuilder<'_> {
    fn free(&self, t: u32) -> bool {
        t != NONE && !self.used[t as usize] && self.stamp[t as usize] != self.trial
    }

    /// The neighbour of `t` across the undirected edge `{a, b}`.
    fn across(&self, t: u32, a: u32, b: u32) -> u32 {
        let tri = self.tris[t as usize];
        for k in 0..3 {
            let (u, v) = (tri[k], tri[(k + 1) % 3]);
            if (u == a && v == b) || (u == b && v == a) {
                return self.adj[t as usize][k];
            }
        }
        NONE
    }

    /// Greedy walk out of `t` across `{a, b}` (`b` the newer register vertex), preferring the
    /// edge that needs no swap; returns the triangles in walk order.
    fn walk(&mut self, t: u32, mut a: u32, mut b: u32) -> Vec<u32> {
        let mut seq = Vec::new();
        let mut cur = t;
        loop {
            let n = self.across(cur, a, b);
            if !self.free(n) {
                break;
            }
            let Some(x) = third(self.tris[n as usize], a, b) else {
                break;
            };
            self.stamp[n as usize] = self.trial;
            seq.push(n);
            cur = n;
            if self.free(self.across(n, b, x)) {
                (a, b) = (b, x);
            } else if self.swaps && self.free(self.across(n, a, x)) {
                (a, b) = (a, x);
            } else {
                break;
            }
        }
        seq
    }

    fn degree(&self, t: u32) -> u32 {
        self.adj[t as usize]
            .iter()
            .filter(|&&n| n != NONE && !self.used[n as usize])
            .count() as u32
    }

    fn neighbour_degree_sum(&self, t: u32) -> u32 {
        self.adj[t as usize]
            .iter()
            .filter(|&&n| n != NONE && !self.used[n as usize])
            .map(|&n| self.degree(n))
            .sum()
    }
}

/// The improved SGI stripifier (see the module documentation). Every non-degenerate input
/// triangle ends up in exactly one strip, with its winding.
pub fn stripify(triangles: &[[u32; 3]], options: &StripOptions) -> Stripification {
    let mut b = StripBuilder {
        tris: triangles,
        adj: oriented_adjacency(triangles),
        used: vec![false; triangles.len()],
        stamp: vec![0; triangles.len()],
        trial: 0,
        swaps: options.swaps,
    };
    let mut result = Stripification::default();
    let mut heap = BinaryHeap::new();
    for (t, &tri) in triangles.iter().enumerate() {
        if repeats_index(tri) {
            b.used[t] = true;
            result.skipped_degenerate += 1;
        }
    }
    for t in 0..triangles.len() as u32 {
        if !b.used[t as usize] {
            heap.push(Reverse((b.degree(t), b.neighbour_degree_sum(t), t)));
        }
    }
    while let Some(Reverse((deg, nsum, t))) = heap.pop() {
        if b.used[t as usize] {
            continue;
        }
        // Keys go stale as neighbours are used; every change pushed a fresh entry, so a
        // stale one is simply dropped.
        if (b.degree(t), b.neighbour_degree_sum(t)) != (deg, nsum) {
            continue;
        }
        let tri = triangles[t as usize];
        let mut best: Option<(Vec<u32>, EncodedStrip)> = None;
        let consider = |seq: Vec<u32>, best: &mut Option<(Vec<u32>, EncodedStrip)>| {
            let tris: Vec<[u32; 3]> = seq.iter().map(|&i| triangles[i as usize]).collect();
            let Some(enc) = encode_strip(&tris) else {
                return;
            };
            // Joining the reversed backward part at the start triangle can need a swap that
            // neither walk made; strictly sequential strips cannot have one.
            if !options.swaps && enc.swaps > 0 {
                return;
            }
            let better = match best {
                None => true,
                Some((bs, be)) => {
                    seq.len() > bs.len()
                        || (seq.len() == bs.len() && enc.indices.len() < be.indices.len())
                }
            };
            if better {
                *best = Some((seq, enc));
            }
        };
        for k in 0..3 {
            b.trial += 1;
            b.stamp[t as usize] = b.trial;
            let (s0, s1, s2) = (tri[(k + 2) % 3], tri[k], tri[(k + 1) % 3]);
            let forward = b.walk(t, s1, s2);
            // Step 3 of the text: extend backwards from the start triangle, through either of
            // its two other edges; each try is undone so the other sees the same free set.
            for (a, c) in [(s1, s0), (s2, s0)] {
                let backward = b.walk(t, a, c);
                for &x in &backward {
                    b.stamp[x as usize] = 0;
                }
                let mut seq: Vec<u32> = backward.into_iter().rev().collect();
                seq.push(t);
                seq.extend_from_slice(&forward);
                consider(seq, &mut best);
            }
            let mut seq = vec![t];
            seq.extend_from_slice(&forward);
            consider(seq, &mut best);
        }
        let (seq, enc) = match best {
            Some(x) => x,
            None => (
                vec![t],
                encode_strip(&[tri]).unwrap_or_else(|| EncodedStrip {
                    indices: tri.to_vec(),
                    swaps: 0,
                    winding_fix: false,
                }),
            ),
        };
        for &s in &seq {
            b.used[s as usize] = true;
        }
        // Degrees of the strip's neighbours fell; their neighbours' sums with them.
        let mut touched = Vec::new();
        for &s in &seq {
            for &n in &b.adj[s as usize] {
                if n != NONE && !b.used[n as usize] {
                    touched.push(n);
                    for &m in &b.adj[n as usize] {
                        if m != NONE && !b.used[m as usize] {
                            touched.push(m);
                        }
                    }
                }
            }
        }
        touched.sort_unstable();
        touched.dedup();
        for n in touched {
            heap.push(Reverse((b.degree(n), b.neighbour_degree_sum(n), n)));
        }
        result.swaps += enc.swaps;
        result.winding_fixes += usize::from(enc.winding_fix);
        result.strips.push(enc.indices);
    }
    result
}
