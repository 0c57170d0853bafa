//! Mesh invariants for tests and asserts: watertightness, consistent outward winding, normals
//! that agree with the winding, unit normals, texture coordinates in range. Topology is taken
//! on welded positions, because generators split vertices at texture seams and creases that
//! are still one point of the surface.

use std::collections::HashMap;

use glam::Vec3;

use crate::geometry::error::{Error, Result};
use crate::geometry::mesh::{Mesh, MeshPrimitive};

fn violation(check: &'static str, detail: String) -> Error {
    Error::Invariant { check, detail }
}

fn require_triangles(mesh: &Mesh, check: &'static str) -> Result<()> {
    if mesh.primitive == MeshPrimitive::Triangles {
        Ok(())
    } else {
        Err(violation(
            check,
            format!("the mesh is {}, expected triangles", mesh.primitive.name()),
        ))
    }
}

impl Mesh {
    /// The tolerance the checks weld positions with: 10⁻⁵ of the bounding box diagonal, so
    /// positions that differ only by the rounding of different angle formulas count as one.
    pub fn weld_tolerance(&self) -> f32 {
        self.bounding_box()
            .map(|b| b.size().length() * 1e-5)
            .unwrap_or(0.0)
            .max(f32::MIN_POSITIVE)
    }

    /// For each vertex, the index of the first vertex within `tolerance` of it (a position
    /// class), found through a hash grid of `tolerance`-sized cells.
    pub fn weld_positions(&self, tolerance: f32) -> Vec<u32> {
        let cell = if tolerance > 0.0 && tolerance.is_finite() {
            tolerance
        } else {
            f32::MIN_POSITIVE
        };
        let key = |p: Vec3| {
            let c = (p / cell).floor();
            [c.x as i64, c.y as i64, c.z as i64]
        };
        let mut grid: HashMap<[i64; 3], Vec<u32>> = HashMap::new();
        let mut class = Vec::with_capacity(self.positions.len());
        for (i, &p) in self.positions.iter().enumerate() {
            let k = key(p);
            let mut found = None;
            'search: for dx in -1..=1 {
                for dy in -1..=1 {
                    for dz in -1..=1 {
                        if let Some(reps) = grid.get(&[k[0] + dx, k[1] + dy, k[2] + dz]) {
                            if let Some(&r) = reps
                                .iter()
                                .find(|&&r| self.positions[r as usize].distance(p) <= tolerance)
                            {
                                found = Some(r);
                                break 'search;
                            }
                        }
                    }
                }
            }
            match found {
                Some(r) => class.push(r),
                None => {
                    grid.entry(k).or_default().push(i as u32);
                    class.push(i as u32);
                }
            }
        }
        class
    }

    /// Directed edges of the triangles on welded positions, with how often each occurs.
    fn directed_edges(&self, class: &[u32]) -> HashMap<(u32, u32), usize> {
        let mut edges = HashMap::new();
        for tri in self.triangles() {
            let Some(t) = tri
                .map(|i| class.get(i as usize).copied())
                .into_iter()
                .collect::<Option<Vec<u32>>>()
            else {
                continue;
            };
            for k in 0..3 {
                *edges.entry((t[k], t[(k + 1) % 3])).or_insert(0) += 1;
            }
        }
        edges
    }

    /// Checks that the triangles close a surface: on welded positions, no triangle is
    /// degenerate and every directed edge occurs exactly once with its reverse occurring exactly
    /// once (each edge shared by exactly two triangles that traverse it in opposite
    /// directions, so the winding is consistent).
    pub fn check_watertight(&self) -> Result<()> {
        const CHECK: &str = "watertight";
        require_triangles(self, CHECK)?;
        self.validate()?;
        if self.indices.is_empty() {
            return Err(violation(CHECK, "the mesh has no triangles".into()));
        }
        let class = self.weld_positions(self.weld_tolerance());
        for (t, [a, b, c]) in self.triangles().enumerate() {
            let w = [class[a as usize], class[b as usize], class[c as usize]];
            if w[0] == w[1] || w[1] == w[2] || w[0] == w[2] {
                return Err(violation(
                    CHECK,
                    format!(
                        "triangle {t} is degenerate: {} {} {}",
                        self.positions[a as usize],
                        self.positions[b as usize],
                        self.positions[c as usize]
                    ),
                ));
            }
        }
        let edges = self.directed_edges(&class);
        let mut sorted: Vec<_> = edges.iter().collect();
        sorted.sort();
        for (&(a, b), &count) in sorted {
            let reverse = edges.get(&(b, a)).copied().unwrap_or(0);
            if count != 1 || reverse != 1 {
                return Err(violation(
                    CHECK,
                    format!(
                        "edge {} → {} is traversed {count} time(s) and its reverse {reverse} \
                         time(s); expected once each",
                        self.positions[a as usize], self.positions[b as usize]
                    ),
                ));
            }
        }
        Ok(())
    }

    /// The boundary of an open surface: directed edges (on welded positions, as indices of
    /// representative vertices) that no triangle traverses in the opposite direction.
    /// Triangles with an index out of range are ignored.
    pub fn boundary_edges(&self) -> Vec<[u32; 2]> {
        let class = self.weld_positions(self.weld_tolerance());
        let edges = self.directed_edges(&class);
        let mut out: Vec<[u32; 2]> = edges
            .iter()
            .filter(|(&(a, b), _)| !edges.contains_key(&(b, a)))
            .flat_map(|(&(a, b), &count)| std::iter::repeat_n([a, b], count))
            .collect();
        out.sort();
        out
    }

    /// The volume enclosed by the triangles (divergence theorem), positive when a closed
    /// surface is wound counter-clockwise seen from outside. Triangles with an index out of
    /// range are ignored.
    pub fn signed_volume(&self) -> f64 {
        self.triangles()
            .filter_map(|tri| self.triangle_positions(tri))
            .map(|[p, q, r]| {
                let (p, q, r) = (p.as_dvec3(), q.as_dvec3(), r.as_dvec3());
                p.dot(q.cross(r)) / 6.0
            })
            .sum()
    }

    /// Checks that each non-degenerate triangle's vertex normals lie on its front side (the
    /// side its counter-clockwise winding faces): the mean of its corner normals has a positive
    /// dot product with the winding normal. Meshes without normals pass.
    pub fn check_normals_match_winding(&self) -> Result<()> {
        const CHECK: &str = "normals match winding";
        require_triangles(self, CHECK)?;
        self.validate()?;
        if !self.has_normals() {
            return Ok(());
        }
        for (t, ([a, b, c], face)) in self.triangles().zip(self.face_normals()).enumerate() {
            if face == Vec3::ZERO {
                continue;
            }
            let mean =
                self.normals[a as usize] + self.normals[b as usize] + self.normals[c as usize];
            if mean.dot(face) <= 0.0 {
                return Err(violation(
                    CHECK,
                    format!(
                        "triangle {t} ({}, {}, {}) faces {face} but its normals average {}",
                        self.positions[a as usize],
                        self.positions[b as usize],
                        self.positions[c as usize],
                        mean / 3.0
                    ),
                ));
            }
        }
        Ok(())
    }

    /// Checks a closed solid: watertight, positive enclosed volume (front sides out), and
    /// normals on the front sides.
    pub fn check_closed_outward(&self) -> Result<()> {
        self.check_watertight()?;
        let volume = self.signed_volume();
        if volume.is_nan() || volume <= 0.0 {
            return Err(violation(
                "outward winding",
                format!("the enclosed volume is {volume}; expected > 0 (counter-clockwise seen from outside)"),
            ));
        }
        self.check_normals_match_winding()
    }

    /// Checks that every normal has unit length within `tolerance`.
    pub fn check_unit_normals(&self, tolerance: f32) -> Result<()> {
        for (i, n) in self.normals.iter().enumerate() {
            let error = (n.length() - 1.0).abs();
            if error.is_nan() || error > tolerance {
                return Err(violation(
                    "unit normals",
                    format!("normal {i} is {n} of length {}", n.length()),
                ));
            }
        }
        Ok(())
    }

    /// Checks that every texture coordinate lies in [0, 1]² (within 10⁻⁶).
    pub fn check_tex_coords_in_unit_square(&self) -> Result<()> {
        const EPS: f32 = 1e-6;
        for (i, t) in self.tex_coords.iter().enumerate() {
            if !(t.x >= -EPS && t.x <= 1.0 + EPS && t.y >= -EPS && t.y <= 1.0 + EPS) {
                return Err(violation(
                    "texture coordinates in [0, 1]",
                    format!("tex_coord {i} is {t}"),
                ));
            }
        }
        Ok(())
    }
}
