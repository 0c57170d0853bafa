//! Loading OBJ and PLY files into a [`TriMesh`].
//!
//! * OBJ through `tobj`. `tobj` says what kind of error it met but not where, so every file is
//!   first scanned line by line by [`scan_obj`], which names the line, the statement and what
//!   was expected (a malformed number, a face with fewer than three vertices, an index outside
//!   the file's vertices, a NaN coordinate). The mesh keeps the file's vertex numbering (all
//!   `v` lines, used or not): `tobj` numbers vertices per object in order of first use, and its
//!   output is mapped back through the face corners, which also checks that both parsers read
//!   the same positions.
//! * PLY (ASCII, binary little- or big-endian) through `ply-rs-bw`, a maintained fork of
//!   `ply-rs`; gzip (recognised by its magic bytes, whatever the extension) through `flate2`.
//!   The `vertex` element needs float properties `x`, `y`, `z` (`nx`, `ny`, `nz` are read as
//!   normals when all three are present; `s`, `t`, or `u`, `v`, or `texture_u`, `texture_v`, or
//!   `texture_s`, `texture_t` as texture coordinates, the first pair present in that order);
//!   the `face` element needs a list `vertex_indices` (or `vertex_index`). Other elements are
//!   read and ignored. Vertex numbering is the file's.
//!
//! Texture coordinates (OBJ `vt u [v [w]]` referenced as `v/vt` or `v/vt/vn`, PLY per vertex)
//! are kept per triangle corner in [`Loaded::tex_coords`], since an OBJ position may have a
//! different `vt` in each face (a seam). A corner without one (an OBJ face that names no `vt`
//! in a file where others do) takes GL's initial (0, 0, 0); a missing v or w is 0.
//!
//! Polygons with more than three vertices are fan-triangulated from their first vertex
//! (`(v0, v_i, v_{i+1})`), which is exact for the convex polygons such files hold (8.5.2: "egy
//! általános konvex poligont könnyen lehet háromszög-legyezővé alakítani"); concave polygons need
//! [`crate::mesh::tessellate`]. Welding ([`LoadOptions::weld`]) and the topology report are
//! applied after loading; flaws are reported, never fatal.

use std::fs::File;
use std::io::{BufRead, BufReader, Read};
use std::path::Path;

use glam::Vec3;
use ply_rs_bw::parser::{Parser, Reader};
use ply_rs_bw::ply::{BeginList, DefaultElement, Property, PropertyAccess, PropertyAccessResult};

use super::indexed::TopologyReport;
use super::{Error, Location, Result, TriMesh};

/// How to load a mesh.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct LoadOptions {
    /// Weld vertices closer than this distance ([`TriMesh::weld`]); `None` keeps them apart.
    pub weld: Option<f32>,
}

/// What the loader did besides reading: how many polygons it split, how many vertices it
/// welded, and the topology of the result.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct LoadReport {
    /// Faces of the file with more than three vertices, fan-triangulated.
    pub polygons_fanned: usize,
    /// Faces as written in the file.
    pub faces_in_file: usize,
    /// Vertices merged into another by welding.
    pub welded_vertices: usize,
    /// Topology of the loaded (and welded) mesh.
    pub topology: TopologyReport,
}

/// A loaded mesh and what the loader noticed.
#[derive(Debug, Clone)]
pub struct Loaded {
    /// The mesh.
    pub mesh: TriMesh,
    /// Texture coordinates (s, t, r) of each corner of `mesh.triangles` (same order), when the
    /// file has any.
    pub tex_coords: Option<Vec<[Vec3; 3]>>,
    /// What the loader did and found.
    pub report: LoadReport,
}

/// Loads an OBJ (`.obj`) or PLY (`.ply`, `.ply.gz`) file, chosen by extension.
///
/// # Example
///
/// ```
/// use ashlar::mesh::load::{load, LoadOptions};
///
/// let dir = std::env::temp_dir().join(format!("ashlar-doc-{}", std::process::id()));
/// std::fs::create_dir_all(&dir)?;
/// let path = dir.join("quad.obj");
/// // One quad: the loader fans it into two triangles and says so.
/// std::fs::write(&path, "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n")?;
/// let loaded = load(&path, &LoadOptions::default())?;
/// assert_eq!(loaded.mesh.positions.len(), 4);
/// assert_eq!(loaded.mesh.triangles, vec![[0, 1, 2], [0, 2, 3]]);
/// assert_eq!(loaded.report.polygons_fanned, 1);
///
/// // A missing file is an error that names it, never a panic.
/// let missing = load(dir.join("missing.ply"), &LoadOptions::default()).unwrap_err();
/// assert!(missing.to_string().contains("missing.ply"));
/// # std::fs::remove_dir_all(&dir)?;
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn load(path: impl AsRef<Path>, options: &LoadOptions) -> Result<Loaded> {
    let path = path.as_ref();
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().to_ascii_lowercase())
        .unwrap_or_default();
    let read = if name.ends_with(".obj") {
        load_obj_mesh(path)?
    } else if name.ends_with(".ply") || name.ends_with(".ply.gz") {
        load_ply_mesh(path)?
    } else {
        return Err(Error::UnknownFormat {
            path: path.to_path_buf(),
        });
    };
    finish(read, options)
}

/// Loads an OBJ file (see the module documentation).
pub fn load_obj(path: impl AsRef<Path>, options: &LoadOptions) -> Result<Loaded> {
    finish(load_obj_mesh(path.as_ref())?, options)
}

/// Loads a PLY file, gzipped or not (see the module documentation).
pub fn load_ply(path: impl AsRef<Path>, options: &LoadOptions) -> Result<Loaded> {
    finish(load_ply_mesh(path.as_ref())?, options)
}

/// What a reader made of a file, before welding.
struct FileMesh {
    mesh: TriMesh,
    /// Per triangle corner, as [`Loaded::tex_coords`].
    tex_coords: Option<Vec<[Vec3; 3]>>,
    polygons_fanned: usize,
    faces: usize,
}

fn finish(read: FileMesh, o: &LoadOptions) -> Result<Loaded> {
    let FileMesh {
        mesh,
        tex_coords,
        polygons_fanned,
        faces,
    } = read;
    // Welding renumbers vertices but keeps the triangles and their order, so the corners'
    // texture coordinates stay aligned.
    let (mesh, welded) = match o.weld {
        Some(tol) => {
            let before = mesh.positions.len();
            let (m, _) = mesh.weld(tol)?;
            let after = m.positions.len();
            (m, before - after)
        }
        None => (mesh, 0),
    };
    let topology = mesh.topology();
    Ok(Loaded {
        mesh,
        tex_coords,
        report: LoadReport {
            polygons_fanned,
            faces_in_file: faces,
            welded_vertices: welded,
            topology,
        },
    })
}

fn io_error(path: &Path, source: std::io::Error) -> Error {
    Error::Io {
        path: path.to_path_buf(),
        source,
    }
}

/// Fan triangulation of one face (its vertices, or any per-corner value); `false` when it has
/// fewer than three corners.
fn fan<T: Copy>(face: &[T], out: &mut Vec<[T; 3]>) -> bool {
    if face.len() < 3 {
        return false;
    }
    for i in 1..face.len() - 1 {
        out.push([face[0], face[i], face[i + 1]]);
    }
    true
}

// ---------------------------------------------------------------------------------------------
// OBJ

fn load_obj_mesh(path: &Path) -> Result<FileMesh> {
    let text = std::fs::read(path).map_err(|e| io_error(path, e))?;
    let text = String::from_utf8_lossy(&text);
    let scan = scan_obj(path, &text)?;
    let options = tobj::LoadOptions {
        single_index: false,
        triangulate: false,
        ignore_points: true,
        ignore_lines: true,
    };
    // tobj insists on two numbers per `vt`; the scan has read them already (one to three, as
    // OBJ allows), so tobj gets placeholders that keep the numbering.
    let tobj_text: std::borrow::Cow<'_, str> = if scan.tex_coords.is_empty() {
        text.as_ref().into()
    } else {
        text.lines()
            .map(|l| {
                if l.split_whitespace().next() == Some("vt") {
                    "vt 0 0\n".to_owned()
                } else {
                    format!("{l}\n")
                }
            })
            .collect::<String>()
            .into()
    };
    let (models, _materials) = tobj::load_obj_buf(&mut tobj_text.as_bytes(), &options, |_| {
        // Materials do not matter for geometry; a missing .mtl must not fail the load.
        Err(tobj::LoadError::OpenFileFailed)
    })
    .map_err(|source| Error::Obj {
        path: path.to_path_buf(),
        source,
    })?;
    // tobj numbers vertices per object in order of first use; the file's numbering is what
    // users and the other tools see. Both keep the faces and their corners in file order, so
    // the k-th corner of tobj's output is the k-th vertex reference of the scan: that maps
    // tobj's vertices back to the file's, and checks that both read the same positions.
    let corners: Vec<u32> = scan.faces.iter().flatten().copied().collect();
    let mismatch = |corner: usize| Error::ObjMismatch {
        path: path.to_path_buf(),
        corner,
    };
    let mut normals: Vec<Option<Vec3>> = vec![None; scan.positions.len()];
    let mut normals_consistent = true;
    let mut any_normal = false;
    let mut k = 0usize;
    for model in &models {
        let m = &model.mesh;
        for (c, &i) in m.indices.iter().enumerate() {
            let file_vertex = *corners.get(k).ok_or_else(|| mismatch(k))? as usize;
            let i = i as usize;
            let p = m
                .positions
                .get(3 * i..3 * i + 3)
                .ok_or_else(|| mismatch(k))?;
            let q = scan.positions[file_vertex];
            if [p[0], p[1], p[2]].map(f32::to_bits) != q.to_array().map(f32::to_bits) {
                return Err(mismatch(k));
            }
            if let Some(&n) = m.normal_indices.get(c) {
                let n = n as usize;
                if let Some(v) = m.normals.get(3 * n..3 * n + 3) {
                    any_normal = true;
                    let nv = Vec3::new(v[0], v[1], v[2]);
                    match normals[file_vertex] {
                        None => normals[file_vertex] = Some(nv),
                        // A position with two normals is a crease the positions-only mesh
                        // cannot hold: drop the normals rather than pick one.
                        Some(old) if old != nv => normals_consistent = false,
                        Some(_) => {}
                    }
                }
            }
            k += 1;
        }
    }
    if k != corners.len() {
        return Err(mismatch(k));
    }
    let mut mesh = TriMesh {
        positions: scan.positions,
        triangles: Vec::new(),
        normals: None,
    };
    let mut fanned = 0;
    let mut corner_tex = Vec::new();
    let any_tex = scan.face_tex_coords.iter().flatten().any(Option::is_some);
    for (face, tex) in scan.faces.iter().zip(&scan.face_tex_coords) {
        if face.len() > 3 {
            fanned += 1;
        }
        fan(face, &mut mesh.triangles);
        if any_tex {
            let corners: Vec<Vec3> = tex
                .iter()
                .map(|vt| vt.map_or(Vec3::ZERO, |k| scan.tex_coords[k as usize]))
                .collect();
            fan(&corners, &mut corner_tex);
        }
    }
    // Unreferenced vertices have no normal; they get zero so the list stays per vertex.
    if any_normal && normals_consistent {
        mesh.normals = Some(
            normals
                .into_iter()
                .map(|n| n.unwrap_or(Vec3::ZERO))
                .collect(),
        );
    }
    mesh.validate()?;
    Ok(FileMesh {
        mesh,
        tex_coords: any_tex.then_some(corner_tex),
        polygons_fanned: fanned,
        faces: scan.faces.len(),
    })
}

/// What [`scan_obj`] read: the file's vertices and faces in its own numbering (0-based).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ObjScan {
    /// Positions of the `v` statements, in file order.
    pub positions: Vec<Vec3>,
    /// Faces as 0-based vertex numbers, negative references resolved.
    pub faces: Vec<Vec<u32>>,
    /// Texture coordinates (u, v, w) of the `vt` statements, in file order; missing ones 0.
    pub tex_coords: Vec<Vec3>,
    /// Per face, per corner, the 0-based `vt` it names (`None` for `v` and `v//vn`).
    pub face_tex_coords: Vec<Vec<Option<u32>>>,
}

/// Checks an OBJ text statement by statement, for the errors `tobj` would report without a
/// line: numbers that do not parse or are not finite, faces with fewer than three vertices,
/// vertex references of zero or outside the file's vertices. Returns the vertices and faces
/// in the file's numbering.
pub fn scan_obj(path: &Path, text: &str) -> Result<ObjScan> {
    let mut scan = ObjScan::default();
    let count_statements = |keyword: &str| {
        text.lines()
            .filter(|l| l.split_whitespace().next() == Some(keyword))
            .count()
    };
    let vertex_total = count_statements("v");
    let tex_total = count_statements("vt");
    let mut vertices_so_far = 0usize;
    let syntax = |line: usize, statement: &str, expected: &'static str| Error::ObjSyntax {
        path: path.to_path_buf(),
        location: Location::Line(line),
        statement: statement.trim().to_string(),
        expected,
    };
    for (i, raw) in text.lines().enumerate() {
        let line = i + 1;
        let content = raw.split('#').next().unwrap_or("");
        let mut words = content.split_whitespace();
        let Some(keyword) = words.next() else {
            continue;
        };
        match keyword {
            "v" | "vn" | "vt" => {
                let (min, expected) = match keyword {
                    "v" => (3, "`v x y z [w]` with three or four numbers"),
                    "vn" => (3, "`vn x y z` with three numbers"),
                    _ => (1, "`vt u [v [w]]` with one to three numbers"),
                };
                let mut count = 0;
                let mut xyz = [0.0f32; 3];
                for (k, w) in words.enumerate() {
                    let value: f32 = w.parse().map_err(|_| syntax(line, raw, expected))?;
                    if k < 3 {
                        xyz[k] = value;
                    }
                    if keyword != "vn" && k < 3 && !value.is_finite() {
                        let axes = if keyword == "v" {
                            ['x', 'y', 'z']
                        } else {
                            ['u', 'v', 'w']
                        };
                        return Err(Error::NonFinite {
                            path: path.to_path_buf(),
                            location: Location::Line(line),
                            axis: axes[k],
                            value,
                        });
                    }
                    count += 1;
                }
                if count < min {
                    return Err(syntax(line, raw, expected));
                }
                if keyword == "v" {
                    vertices_so_far += 1;
                    scan.positions.push(Vec3::from(xyz));
                } else if keyword == "vt" {
                    scan.tex_coords.push(Vec3::from(xyz));
                }
            }
            "f" => {
                let refs: Vec<&str> = words.collect();
                if refs.len() < 3 {
                    return Err(Error::ShortFace {
                        path: path.to_path_buf(),
                        location: Location::Line(line),
                        count: refs.len(),
                    });
                }
                let mut face = Vec::with_capacity(refs.len());
                let mut face_tex = Vec::with_capacity(refs.len());
                for r in refs {
                    let mut parts = r.split('/');
                    let first = parts.next().unwrap_or("");
                    face_tex.push(match parts.next().filter(|vt| !vt.is_empty()) {
                        None => None,
                        Some(vt) => Some(
                            vt.parse::<i64>()
                                .ok()
                                .and_then(|k| {
                                    resolve_reference(k, tex_total, scan.tex_coords.len())
                                })
                                .ok_or_else(|| {
                                    syntax(
                                        line,
                                        raw,
                                        "`vt` references naming a texture coordinate of the file \
                                         (1..=count of `vt`, or negative counting back)",
                                    )
                                })?,
                        ),
                    });
                    let index: i64 = first.parse().map_err(|_| {
                        syntax(
                            line,
                            raw,
                            "vertex references `v`, `v/vt`, `v//vn` or `v/vt/vn` with integer v",
                        )
                    })?;
                    let resolved = resolve_reference(index, vertex_total, vertices_so_far)
                        .ok_or_else(|| Error::IndexOutOfRange {
                            path: path.to_path_buf(),
                            location: Location::Line(line),
                            index,
                            vertex_count: vertex_total,
                        })?;
                    face.push(resolved);
                }
                scan.faces.push(face);
                scan.face_tex_coords.push(face_tex);
            }
            _ => {}
        }
    }
    Ok(scan)
}

/// An OBJ reference as a 0-based index: positive references count from 1 over the whole
/// file (`total` statements); negative ones count back from the last of the `so_far`
/// statements before the face. `None` when it names none.
fn resolve_reference(index: i64, total: usize, so_far: usize) -> Option<u32> {
    if index > 0 && index as usize <= total {
        u32::try_from(index - 1).ok()
    } else if index < 0 && index.unsigned_abs() as usize <= so_far {
        u32::try_from(so_far as i64 + index).ok()
    } else {
        None
    }
}

// ---------------------------------------------------------------------------------------------
// PLY

/// A `vertex` element as the parser fills it.
#[derive(Default)]
struct PlyVertex {
    p: [f32; VERTEX_PROPS.len()],
    set: u16,
}

const VERTEX_PROPS: [&str; 14] = [
    "x",
    "y",
    "z",
    "nx",
    "ny",
    "nz",
    "s",
    "t",
    "u",
    "v",
    "texture_u",
    "texture_v",
    "texture_s",
    "texture_t",
];
/// Index in [`VERTEX_PROPS`] of the first texture-coordinate property; pairs follow in order of
/// preference.
const FIRST_TEX_PROP: usize = 6;

impl PropertyAccess for PlyVertex {
    fn new() -> Self {
        Self::default()
    }
    fn set_property(&mut self, name: &str, property: Property) -> PropertyAccessResult {
        match VERTEX_PROPS.iter().position(|&n| n == name) {
            Some(k) => match property.to_f32_lossy() {
                Some(v) => {
                    self.p[k] = v;
                    self.set |= 1 << k;
                    PropertyAccessResult::Set
                }
                None => PropertyAccessResult::UnsupportedType,
            },
            None => PropertyAccessResult::Ignored,
        }
    }
    fn set_float(&mut self, name: &str, v: f32) -> PropertyAccessResult {
        self.set_property(name, Property::Float(v))
    }
}

/// A `face` element as the parser fills it.
#[derive(Default)]
struct PlyFace {
    ints: Vec<i32>,
    uints: Vec<u32>,
    other: Vec<i64>,
}

fn is_face_list(name: &str) -> bool {
    name == "vertex_indices" || name == "vertex_index"
}

impl PropertyAccess for PlyFace {
    fn new() -> Self {
        Self::default()
    }
    fn set_property(&mut self, name: &str, property: Property) -> PropertyAccessResult {
        if !is_face_list(name) {
            return PropertyAccessResult::Ignored;
        }
        self.other = match property {
            Property::ListChar(v) => v.into_iter().map(i64::from).collect(),
            Property::ListUChar(v) => v.into_iter().map(i64::from).collect(),
            Property::ListShort(v) => v.into_iter().map(i64::from).collect(),
            Property::ListUShort(v) => v.into_iter().map(i64::from).collect(),
            Property::ListInt(v) => v.into_iter().map(i64::from).collect(),
            Property::ListUInt(v) => v.into_iter().map(i64::from).collect(),
            _ => return PropertyAccessResult::UnsupportedType,
        };
        PropertyAccessResult::Set
    }
    fn begin_list_int(&mut self, name: &str, _len: usize) -> BeginList<'_, i32> {
        if is_face_list(name) {
            BeginList::Fill(&mut self.ints)
        } else {
            BeginList::UseSetter
        }
    }
    fn begin_list_uint(&mut self, name: &str, _len: usize) -> BeginList<'_, u32> {
        if is_face_list(name) {
            BeginList::Fill(&mut self.uints)
        } else {
            BeginList::UseSetter
        }
    }
}

impl PlyFace {
    fn indices(&self) -> Vec<i64> {
        if !self.ints.is_empty() {
            self.ints.iter().map(|&i| i64::from(i)).collect()
        } else if !self.uints.is_empty() {
            self.uints.iter().map(|&i| i64::from(i)).collect()
        } else {
            self.other.clone()
        }
    }
}

fn open_maybe_gz(path: &Path) -> Result<Box<dyn BufRead>> {
    let file = File::open(path).map_err(|e| io_error(path, e))?;
    let mut reader = BufReader::new(file);
    let magic = reader.fill_buf().map_err(|e| io_error(path, e))?;
    if magic.starts_with(&[0x1f, 0x8b]) {
        Ok(Box::new(BufReader::new(flate2::read::GzDecoder::new(
            reader,
        ))))
    } else {
        Ok(Box::new(reader))
    }
}

fn load_ply_mesh(path: &Path) -> Result<FileMesh> {
    let source = open_maybe_gz(path)?;
    read_ply_mesh(path, source)
}

/// Reads a PLY stream (already decompressed, e.g. from memory); `path` only names it in
/// errors.
pub fn read_ply(path: &Path, source: impl Read, options: &LoadOptions) -> Result<Loaded> {
    finish(read_ply_mesh(path, source)?, options)
}

fn read_ply_mesh(path: &Path, source: impl Read) -> Result<FileMesh> {
    let ply_err = |source| Error::Ply {
        path: path.to_path_buf(),
        source,
    };
    let mut reader = Reader::new(BufReader::new(source));
    let header = Parser::<DefaultElement>::new()
        .read_header(&mut reader)
        .map_err(ply_err)?;
    let ascii = matches!(header.encoding, ply_rs_bw::ply::Encoding::Ascii);
    let vertex_def = header
        .elements
        .get("vertex")
        .ok_or_else(|| Error::MissingElement {
            path: path.to_path_buf(),
            element: "vertex",
        })?;
    let face_def = header
        .elements
        .get("face")
        .ok_or_else(|| Error::MissingElement {
            path: path.to_path_buf(),
            element: "face",
        })?;
    for axis in ["x", "y", "z"] {
        match vertex_def.properties.get(axis).map(|p| &p.data_type) {
            Some(ply_rs_bw::ply::PropertyType::Scalar(_)) => {}
            _ => {
                return Err(Error::BadProperty {
                    path: path.to_path_buf(),
                    element: "vertex".into(),
                    property: axis.into(),
                    expected: "a scalar property (e.g. `property float x`)",
                })
            }
        }
    }
    let face_prop = face_def
        .properties
        .iter()
        .find(|(name, _)| is_face_list(name))
        .map(|(_, p)| p.data_type.clone());
    match face_prop {
        Some(ply_rs_bw::ply::PropertyType::List(_, ref t))
            if !matches!(
                t,
                ply_rs_bw::ply::ScalarType::Float | ply_rs_bw::ply::ScalarType::Double
            ) => {}
        _ => {
            return Err(Error::BadProperty {
                path: path.to_path_buf(),
                element: "face".into(),
                property: "vertex_indices".into(),
                expected: "an integer list (e.g. `property list uchar int vertex_indices`)",
            })
        }
    }
    let mut vertices: Vec<PlyVertex> = Vec::new();
    let mut faces: Vec<PlyFace> = Vec::new();
    let mut vertex_line = None;
    let mut face_line = None;
    for (name, def) in &header.elements {
        // The parser reports element k of an ASCII payload at this line plus k.
        let start = reader.line().max(1);
        match name.as_str() {
            "vertex" => {
                vertex_line = ascii.then_some(start);
                vertices = Parser::<PlyVertex>::new()
                    .read_payload_for_element(&mut reader, def, &header)
                    .map_err(ply_err)?;
            }
            "face" => {
                face_line = ascii.then_some(start);
                faces = Parser::<PlyFace>::new()
                    .read_payload_for_element(&mut reader, def, &header)
                    .map_err(ply_err)?;
            }
            _ => {
                Parser::<DefaultElement>::new()
                    .read_payload_for_element(&mut reader, def, &header)
                    .map_err(ply_err)?;
            }
        }
    }
    let at = |element: &str, index: usize, first: Option<usize>| Location::Element {
        element: element.to_string(),
        index,
        line: first.map(|l| l + index),
    };
    let has_normals = ["nx", "ny", "nz"]
        .iter()
        .all(|n| vertex_def.properties.contains_key(*n));
    let tex_pair = (FIRST_TEX_PROP..VERTEX_PROPS.len()).step_by(2).find(|&k| {
        vertex_def.properties.contains_key(VERTEX_PROPS[k])
            && vertex_def.properties.contains_key(VERTEX_PROPS[k + 1])
    });
    let mut mesh = TriMesh::default();
    let mut normals = Vec::new();
    let mut tex_coords = Vec::new();
    for (i, v) in vertices.iter().enumerate() {
        let checked = [(0, 'x'), (1, 'y'), (2, 'z')].into_iter().chain(
            tex_pair
                .map(|k| [(k, 's'), (k + 1, 't')])
                .into_iter()
                .flatten(),
        );
        for (k, axis) in checked {
            if !v.p[k].is_finite() {
                return Err(Error::NonFinite {
                    path: path.to_path_buf(),
                    location: at("vertex", i, vertex_line),
                    axis,
                    value: v.p[k],
                });
            }
        }
        mesh.positions.push(Vec3::new(v.p[0], v.p[1], v.p[2]));
        if has_normals {
            normals.push(Vec3::new(v.p[3], v.p[4], v.p[5]));
        }
        if let Some(k) = tex_pair {
            tex_coords.push(Vec3::new(v.p[k], v.p[k + 1], 0.0));
        }
    }
    if has_normals {
        mesh.normals = Some(normals);
    }
    let n = mesh.positions.len();
    let mut fanned = 0;
    for (i, f) in faces.iter().enumerate() {
        let idx = f.indices();
        let mut face = Vec::with_capacity(idx.len());
        for &k in &idx {
            if k < 0 || k as usize >= n {
                return Err(Error::IndexOutOfRange {
                    path: path.to_path_buf(),
                    location: at("face", i, face_line),
                    index: k,
                    vertex_count: n,
                });
            }
            face.push(k as u32);
        }
        if !fan(&face, &mut mesh.triangles) {
            return Err(Error::ShortFace {
                path: path.to_path_buf(),
                location: at("face", i, face_line),
                count: face.len(),
            });
        }
        if face.len() > 3 {
            fanned += 1;
        }
    }
    let corner_tex = tex_pair.map(|_| {
        mesh.triangles
            .iter()
            .map(|t| t.map(|v| tex_coords[v as usize]))
            .collect()
    });
    Ok(FileMesh {
        mesh,
        tex_coords: corner_tex,
        polygons_fanned: fanned,
        faces: faces.len(),
    })
}
