//! Validated meshes of convex polygons: the input of the polygon-aligned BSP tree (C3) and of
//! the solid BSP (C4), and the plane arithmetic both share.

use std::collections::HashMap;

use glam::{DVec3, Quat, Vec3};

use super::ray::{Aabb, Plane, TriangleMesh};
use super::{check_finite, index_u32, Error, Result};

/// A plane `n · x + d = 0` in double precision; the trees split and clip in f64 so that the
/// f32 input is the only source of error worth an epsilon.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct DPlane {
    pub n: DVec3,
    pub d: f64,
}

impl DPlane {
    pub fn dist(&self, p: DVec3) -> f64 {
        self.n.dot(p) + self.d
    }

    pub fn flipped(&self) -> Self {
        Self {
            n: -self.n,
            d: -self.d,
        }
    }

    pub fn to_plane(self) -> Plane {
        Plane {
            normal: self.n.as_vec3(),
            d: self.d as f32,
        }
    }
}

/// A mesh of planar convex polygons, counter-clockwise seen from the front (GL's default
/// front face), so each polygon's plane has its positive side in front.
///
/// Construction checks finiteness, index ranges, at least three corners, planarity and
/// convexity (a corner may be collinear with its neighbours). Degenerate (zero-area) polygons
/// are *skipped and counted*, as in [`TriangleMesh`]: they keep their index but take part in
/// no tree, except in the closedness check of [`PolygonMesh::check_closed`], where their edges
/// still count.
#[derive(Clone, Debug, PartialEq)]
pub struct PolygonMesh {
    positions: Vec<Vec3>,
    polygons: Vec<Vec<u32>>,
    planes: Vec<Option<DPlane>>,
    degenerate: Vec<u32>,
    bounds: Option<Aabb>,
}

impl PolygonMesh {
    /// Validates and wraps the mesh; errors name the first offending vertex or polygon.
    pub fn new(positions: Vec<Vec3>, polygons: Vec<Vec<u32>>) -> Result<Self> {
        index_u32("polygon list", polygons.len())?;
        if let Some((vertex, &position)) =
            positions.iter().enumerate().find(|(_, p)| !p.is_finite())
        {
            return Err(Error::NonFiniteVertex { vertex, position });
        }
        let mut planes = Vec::with_capacity(polygons.len());
        let mut degenerate = Vec::new();
        let mut bounds: Option<Aabb> = None;
        for (id, poly) in polygons.iter().enumerate() {
            if poly.len() < 3 {
                return Err(Error::PolygonTooSmall {
                    polygon: id,
                    count: poly.len(),
                });
            }
            let mut corners = Vec::with_capacity(poly.len());
            for &index in poly {
                let p = positions
                    .get(index as usize)
                    .ok_or(Error::PolygonIndexOutOfRange {
                        polygon: id,
                        index,
                        vertex_count: positions.len(),
                    })?;
                corners.push(p.as_dvec3());
            }
            let plane = convex_plane(id, &corners)?;
            if plane.is_none() {
                degenerate.push(id as u32);
            } else if let Some(b) = Aabb::from_points(corners.iter().map(|c| c.as_vec3())) {
                bounds = Some(bounds.map_or(b, |all| all.union(b)));
            }
            planes.push(plane);
        }
        Ok(Self {
            positions,
            polygons,
            planes,
            degenerate,
            bounds,
        })
    }

    /// The triangles of `mesh` as polygons, numbered as the triangles (degenerate ones are
    /// skipped and counted again).
    pub fn from_triangles(mesh: &TriangleMesh) -> Result<Self> {
        Self::new(
            mesh.positions().to_vec(),
            mesh.triangles().iter().map(|t| t.to_vec()).collect(),
        )
    }

    /// A closed box: centre, half extents (each > 0) along the axes of `rotation`, six quads
    /// facing out, in the order −x, +x, −y, +y, −z, +z of the box's own frame.
    pub fn cuboid(center: Vec3, half_extents: Vec3, rotation: Quat) -> Result<Self> {
        check_finite("cuboid centre", center)?;
        check_finite("cuboid half extents", half_extents)?;
        if !half_extents.cmpgt(Vec3::ZERO).all() {
            return Err(Error::InvalidParameter {
                what: "cuboid half extent",
                value: f64::from(half_extents.min_element()),
                expected: "a length > 0 on every axis",
            });
        }
        if !rotation.is_finite() || !rotation.is_normalized() {
            return Err(Error::InvalidParameter {
                what: "cuboid rotation length",
                value: f64::from(rotation.length()),
                expected: "a unit quaternion",
            });
        }
        // Corner i has x, y, z at the +side where bit 0, 1, 2 of i is set.
        let positions = (0..8)
            .map(|i| {
                let sign = Vec3::new(
                    if i & 1 != 0 { 1.0 } else { -1.0 },
                    if i & 2 != 0 { 1.0 } else { -1.0 },
                    if i & 4 != 0 { 1.0 } else { -1.0 },
                );
                center + rotation * (sign * half_extents)
            })
            .collect();
        let faces = [
            [0, 4, 6, 2],
            [1, 3, 7, 5],
            [0, 1, 5, 4],
            [2, 6, 7, 3],
            [0, 2, 3, 1],
            [4, 5, 7, 6],
        ];
        Self::new(positions, faces.iter().map(|f| f.to_vec()).collect())
    }

    /// All meshes in one, vertex indices renumbered and polygons numbered in order.
    pub fn merge(meshes: &[PolygonMesh]) -> Result<Self> {
        let mut positions = Vec::new();
        let mut polygons = Vec::new();
        for m in meshes {
            let base = index_u32("merged vertex list", positions.len() + m.positions.len())?
                - m.positions.len() as u32;
            positions.extend_from_slice(&m.positions);
            polygons.extend(
                m.polygons
                    .iter()
                    .map(|p| p.iter().map(|&i| i + base).collect::<Vec<u32>>()),
            );
        }
        Self::new(positions, polygons)
    }

    /// The vertex positions as given.
    pub fn positions(&self) -> &[Vec3] {
        &self.positions
    }

    /// The polygons as given, degenerate ones included.
    pub fn polygons(&self) -> &[Vec<u32>] {
        &self.polygons
    }

    /// Indices of the polygons skipped as degenerate, ascending.
    pub fn degenerate_polygons(&self) -> &[u32] {
        &self.degenerate
    }

    /// The plane of polygon `id` (front = counter-clockwise side); `None` when degenerate or
    /// out of range.
    pub fn plane(&self, id: u32) -> Option<Plane> {
        self.planes
            .get(id as usize)
            .copied()
            .flatten()
            .map(DPlane::to_plane)
    }

    /// The corners of polygon `id`; `None` when out of range.
    pub fn polygon(&self, id: u32) -> Option<Vec<Vec3>> {
        let poly = self.polygons.get(id as usize)?;
        Some(poly.iter().map(|&i| self.positions[i as usize]).collect())
    }

    /// A box holding every non-degenerate polygon; `None` when there is none.
    pub fn bounds(&self) -> Option<Aabb> {
        self.bounds
    }

    /// Whether every edge has an opposite edge, so the mesh bounds solids (SPEC C4).
    ///
    /// Vertices are matched by position, not index, so meshes that repeat a corner for each
    /// face (as OBJ files with normals do) still count as closed. Fails with
    /// [`Error::OpenMesh`] naming the first edge without a partner.
    pub fn check_closed(&self) -> Result<()> {
        let mut canonical: HashMap<[u32; 3], u32> = HashMap::new();
        let ids: Vec<u32> = (0..self.positions.len())
            .map(|i| {
                let key = self.positions[i].to_array().map(f32::to_bits);
                *canonical.entry(key).or_insert(i as u32)
            })
            .collect();
        let mut balance: HashMap<(u32, u32), i64> = HashMap::new();
        let edges = |poly: &[u32]| -> Vec<(u32, u32)> {
            (0..poly.len())
                .map(|i| {
                    (
                        ids[poly[i] as usize],
                        ids[poly[(i + 1) % poly.len()] as usize],
                    )
                })
                .collect()
        };
        for poly in &self.polygons {
            for (a, b) in edges(poly).into_iter().filter(|(a, b)| a != b) {
                let key = (a.min(b), a.max(b));
                *balance.entry(key).or_insert(0) += if a < b { 1 } else { -1 };
            }
        }
        for (id, poly) in self.polygons.iter().enumerate() {
            for (k, (a, b)) in edges(poly).into_iter().enumerate() {
                if a != b && balance.get(&(a.min(b), a.max(b))).copied().unwrap_or(0) != 0 {
                    let n = poly.len();
                    return Err(Error::OpenMesh {
                        polygon: id,
                        from: poly[k],
                        to: poly[(k + 1) % n],
                    });
                }
            }
        }
        Ok(())
    }

    /// The non-degenerate polygons with their corners and planes, in f64.
    pub(crate) fn usable(&self) -> impl Iterator<Item = (u32, Vec<DVec3>, DPlane)> + '_ {
        self.polygons
            .iter()
            .zip(&self.planes)
            .enumerate()
            .filter_map(|(id, (poly, plane))| {
                let plane = (*plane)?;
                let corners = poly
                    .iter()
                    .map(|&i| self.positions[i as usize].as_dvec3())
                    .collect();
                Some((id as u32, corners, plane))
            })
    }
}

/// The polygon's plane by Newell's method, after checking planarity and convexity; `None` for a
/// zero-area polygon. Tolerances are relative to the polygon's size and position, so that f32
/// rounding of a rotated quad is not mistaken for a bend.
fn convex_plane(id: usize, corners: &[DVec3]) -> Result<Option<DPlane>> {
    let n = corners.len();
    let mut newell = DVec3::ZERO;
    for i in 0..n {
        let (a, b) = (corners[i], corners[(i + 1) % n]);
        newell += DVec3::new(
            (a.y - b.y) * (a.z + b.z),
            (a.z - b.z) * (a.x + b.x),
            (a.x - b.x) * (a.y + b.y),
        );
    }
    let lo = corners.iter().copied().fold(corners[0], DVec3::min);
    let hi = corners.iter().copied().fold(corners[0], DVec3::max);
    let size = (hi - lo).length();
    let magnitude = lo.abs().max(hi.abs()).max_element();
    // |newell| is twice the area; compare it with size² so the test is scale-free.
    if newell.length().is_nan() || newell.length() <= 1e-7 * size * size {
        return Ok(None);
    }
    let normal = newell.normalize();
    let centroid = corners.iter().copied().sum::<DVec3>() / n as f64;
    let plane = DPlane {
        n: normal,
        d: -normal.dot(centroid),
    };
    let tolerance = 1e-5 * (size + magnitude);
    let deviation = corners
        .iter()
        .map(|&c| plane.dist(c).abs())
        .fold(0.0, f64::max);
    if deviation > tolerance {
        return Err(Error::NonPlanarPolygon {
            polygon: id,
            deviation,
            tolerance,
        });
    }
    // A reflex corner first, so the error names the corner that bends the wrong way.
    for i in 0..n {
        let (prev, here, next) = (corners[(i + n - 1) % n], corners[i], corners[(i + 1) % n]);
        let (e1, e2) = (here - prev, next - here);
        if normal.dot(e1.cross(e2)) < -tolerance * (e1.length() + e2.length()) {
            return Err(Error::NonConvexPolygon {
                polygon: id,
                corner: i,
            });
        }
    }
    // Then every corner on the inner side of every edge: catches polygons that wind around
    // more than once, which turn the right way at every corner.
    for i in 0..n {
        let (a, b) = (corners[i], corners[(i + 1) % n]);
        let inward = normal.cross(b - a);
        let edge = (b - a).length();
        if edge <= tolerance {
            continue;
        }
        for (k, &c) in corners.iter().enumerate() {
            if inward.dot(c - a) < -tolerance * edge {
                return Err(Error::NonConvexPolygon {
                    polygon: id,
                    corner: k,
                });
            }
        }
    }
    Ok(Some(plane))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cuboid_is_closed_and_faces_out() {
        let m = PolygonMesh::cuboid(
            Vec3::ONE,
            Vec3::new(1.0, 2.0, 3.0),
            Quat::from_rotation_z(0.3),
        )
        .expect("valid test input");
        m.check_closed().expect("valid test input");
        for id in 0..6 {
            let plane = m.plane(id).expect("valid test input");
            assert!(plane.signed_distance(Vec3::ONE) < 0.0, "face {id} faces in");
        }
    }

    #[test]
    fn open_and_concave_meshes_are_refused() {
        let square = vec![Vec3::ZERO, Vec3::X, Vec3::new(1.0, 1.0, 0.0), Vec3::Y];
        let open =
            PolygonMesh::new(square.clone(), vec![vec![0, 1, 2, 3]]).expect("valid test input");
        assert!(matches!(
            open.check_closed(),
            Err(Error::OpenMesh { polygon: 0, .. })
        ));
        let dart = vec![
            Vec3::ZERO,
            Vec3::new(2.0, 0.0, 0.0),
            Vec3::new(0.5, 0.5, 0.0),
            Vec3::new(0.0, 2.0, 0.0),
        ];
        assert_eq!(
            PolygonMesh::new(dart, vec![vec![0, 1, 2, 3]]),
            Err(Error::NonConvexPolygon {
                polygon: 0,
                corner: 2
            })
        );
    }
}
