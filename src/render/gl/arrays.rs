//! Client vertex arrays (GL: glVertexPointer, glColorPointer, glNormalPointer,
//! glFogCoordPointer, glTexCoordPointer per client texture unit, glInterleavedArrays), read at
//! draw time into [`Vertex`]es. An array that is not enabled gives every vertex GL's current
//! value of its attribute (the current colour, normal, fog coordinate, texture coordinates).

use crate::gpu::vertex::{Vertex, MAX_TEXTURE_UNITS};
use crate::gpu::{Error, Result};

/// Component type of a client array (GL: the `type` of gl*Pointer). Integer types are either
/// read as they are (positions, texture coordinates) or normalized (colours, normals), as GL
/// 2.1's table 2.9 converts them: unsigned c to c / (2^b − 1), signed c to
/// (2c + 1) / (2^b − 1).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ComponentType {
    /// GL_FLOAT.
    F32,
    /// GL_DOUBLE (converted to f32, as the GPU reads it).
    F64,
    /// GL_SHORT, not normalized (positions, texture coordinates).
    I16,
    /// GL_INT, not normalized (positions, texture coordinates).
    I32,
    /// GL_UNSIGNED_BYTE, normalized to [0, 1] (colours).
    U8Norm,
    /// GL_UNSIGNED_SHORT, normalized to [0, 1] (colours).
    U16Norm,
    /// GL_UNSIGNED_INT, normalized to [0, 1] (colours).
    U32Norm,
    /// GL_BYTE, normalized to [−1, 1] (colours, normals).
    I8Norm,
    /// GL_SHORT, normalized to [−1, 1] (colours, normals).
    I16Norm,
    /// GL_INT, normalized to [−1, 1] (colours, normals).
    I32Norm,
}

impl ComponentType {
    /// Bytes per component.
    pub fn size(self) -> usize {
        match self {
            Self::U8Norm | Self::I8Norm => 1,
            Self::I16 | Self::U16Norm | Self::I16Norm => 2,
            Self::F32 | Self::I32 | Self::U32Norm | Self::I32Norm => 4,
            Self::F64 => 8,
        }
    }

    /// GL's name of the type, and whether it is normalized.
    fn gl_name(self) -> &'static str {
        match self {
            Self::F32 => "GL_FLOAT",
            Self::F64 => "GL_DOUBLE",
            Self::I16 => "GL_SHORT",
            Self::I32 => "GL_INT",
            Self::U8Norm => "GL_UNSIGNED_BYTE (normalized)",
            Self::U16Norm => "GL_UNSIGNED_SHORT (normalized)",
            Self::U32Norm => "GL_UNSIGNED_INT (normalized)",
            Self::I8Norm => "GL_BYTE (normalized)",
            Self::I16Norm => "GL_SHORT (normalized)",
            Self::I32Norm => "GL_INT (normalized)",
        }
    }

    /// The value of one component stored in `bytes` (exactly [`ComponentType::size`] long,
    /// little-endian).
    fn decode(self, bytes: &[u8]) -> f32 {
        fn take<const N: usize>(bytes: &[u8]) -> [u8; N] {
            let mut out = [0; N];
            out.copy_from_slice(&bytes[..N]);
            out
        }
        // Signed normalization of GL 2.1 (table 2.9): (2c + 1) / (2^b − 1), in f64 so that
        // 32-bit values keep their precision until the final rounding.
        let signed = |c: f64, bits: i32| ((2.0 * c + 1.0) / (2f64.powi(bits) - 1.0)) as f32;
        match self {
            Self::F32 => f32::from_le_bytes(take(bytes)),
            Self::F64 => f64::from_le_bytes(take(bytes)) as f32,
            Self::I16 => f32::from(i16::from_le_bytes(take(bytes))),
            Self::I32 => i32::from_le_bytes(take(bytes)) as f32,
            Self::U8Norm => f32::from(bytes[0]) / 255.0,
            Self::U16Norm => f32::from(u16::from_le_bytes(take(bytes))) / 65535.0,
            Self::U32Norm => {
                (f64::from(u32::from_le_bytes(take(bytes))) / f64::from(u32::MAX)) as f32
            }
            Self::I8Norm => signed(f64::from(bytes[0] as i8), 8),
            Self::I16Norm => signed(f64::from(i16::from_le_bytes(take(bytes))), 16),
            Self::I32Norm => signed(f64::from(i32::from_le_bytes(take(bytes))), 32),
        }
    }
}

/// One client array (GL: gl*Pointer(size, type, stride, pointer)) over bytes the caller
/// owns. `stride` 0 means tightly packed, as in GL.
#[derive(Clone, Copy, Debug)]
pub struct ClientArray<'a> {
    /// The bytes.
    pub data: &'a [u8],
    /// Components per element (1 to 4, as the array allows).
    pub size: usize,
    /// Component type.
    pub kind: ComponentType,
    /// Bytes from one element to the next; 0 is `size` × component size.
    pub stride: usize,
    /// Byte offset of element 0.
    pub offset: usize,
}

impl<'a> ClientArray<'a> {
    /// A tightly packed `f32` array with `size` components.
    pub fn f32(data: &'a [f32], size: usize) -> Self {
        Self::of(bytemuck::cast_slice(data), size, ComponentType::F32)
    }

    /// A tightly packed `f64` array with `size` components (GL_DOUBLE).
    pub fn f64(data: &'a [f64], size: usize) -> Self {
        Self::of(bytemuck::cast_slice(data), size, ComponentType::F64)
    }

    /// A tightly packed array of `size` components of type `kind` in `data`.
    pub fn of(data: &'a [u8], size: usize, kind: ComponentType) -> Self {
        Self {
            data,
            size,
            kind,
            stride: 0,
            offset: 0,
        }
    }

    pub(crate) fn stride(&self) -> usize {
        if self.stride == 0 {
            self.size * self.kind.size()
        } else {
            self.stride
        }
    }

    /// Number of whole elements in the data.
    pub fn len(&self) -> usize {
        let element = self.size * self.kind.size();
        if self.data.len() < self.offset + element {
            0
        } else {
            (self.data.len() - self.offset - element) / self.stride() + 1
        }
    }

    /// Whether it holds no whole element.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Element `i` into the first `size` slots of `out` (the others keep their value: GL's
    /// defaults for missing components). `i` must be below [`ClientArray::len`].
    fn read(&self, i: usize, out: &mut [f32]) {
        let component = self.kind.size();
        let base = self.offset + i * self.stride();
        for (c, slot) in out.iter_mut().enumerate().take(self.size) {
            let at = base + c * component;
            *slot = self.kind.decode(&self.data[at..at + component]);
        }
    }
}

/// glInterleavedArrays formats.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[allow(missing_docs)]
pub enum InterleavedFormat {
    V2f,
    V3f,
    C4ubV2f,
    C4ubV3f,
    C3fV3f,
    N3fV3f,
    C4fN3fV3f,
    T2fV3f,
    T4fV4f,
    T2fC4ubV3f,
    T2fC3fV3f,
    T2fN3fV3f,
    T2fC4fN3fV3f,
    T4fC4fN3fV4f,
}

impl InterleavedFormat {
    /// (texture coordinate size, colour (size, type), normal?, vertex size) of the format.
    fn layout(self) -> (usize, Option<(usize, ComponentType)>, bool, usize) {
        use ComponentType::{U8Norm, F32};
        use InterleavedFormat as F;
        match self {
            F::V2f => (0, None, false, 2),
            F::V3f => (0, None, false, 3),
            F::C4ubV2f => (0, Some((4, U8Norm)), false, 2),
            F::C4ubV3f => (0, Some((4, U8Norm)), false, 3),
            F::C3fV3f => (0, Some((3, F32)), false, 3),
            F::N3fV3f => (0, None, true, 3),
            F::C4fN3fV3f => (0, Some((4, F32)), true, 3),
            F::T2fV3f => (2, None, false, 3),
            F::T4fV4f => (4, None, false, 4),
            F::T2fC4ubV3f => (2, Some((4, U8Norm)), false, 3),
            F::T2fC3fV3f => (2, Some((3, F32)), false, 3),
            F::T2fN3fV3f => (2, None, true, 3),
            F::T2fC4fN3fV3f => (2, Some((4, F32)), true, 3),
            F::T4fC4fN3fV4f => (4, Some((4, F32)), true, 4),
        }
    }
}

/// The enabled client arrays (GL: glEnableClientState + gl*Pointer). A missing array means
/// the current value of its attribute, as in GL.
#[derive(Clone, Copy, Debug, Default)]
pub struct VertexArrays<'a> {
    /// GL_VERTEX_ARRAY (required to draw): 2–4 components of GL_SHORT, GL_INT, GL_FLOAT or
    /// GL_DOUBLE.
    pub position: Option<ClientArray<'a>>,
    /// GL_COLOR_ARRAY: 3 or 4 components, floats or normalized integers.
    pub color: Option<ClientArray<'a>>,
    /// GL_NORMAL_ARRAY (glNormalPointer): 3 components of GL_BYTE, GL_SHORT, GL_INT
    /// (normalized), GL_FLOAT or GL_DOUBLE.
    pub normal: Option<ClientArray<'a>>,
    /// GL_FOG_COORD_ARRAY (glFogCoordPointer): 1 component, GL_FLOAT or GL_DOUBLE.
    pub fog_coord: Option<ClientArray<'a>>,
    /// GL_TEXTURE_COORD_ARRAY of each client texture unit (glClientActiveTexture +
    /// glTexCoordPointer): 1–4 components of GL_SHORT, GL_INT, GL_FLOAT or GL_DOUBLE. One
    /// per [`MAX_TEXTURE_UNITS`]; the length is written out because rustc (1.95) crashes
    /// (broken MIR) on `VertexArrays { .., ..other }` inside a closure when it is a constant
    /// of this crate.
    pub tex_coords: [Option<ClientArray<'a>>; 2],
    /// GL_EDGE_FLAG_ARRAY.
    pub edge_flags: Option<&'a [bool]>,
}

const _: () = assert!(
    MAX_TEXTURE_UNITS == 2,
    "VertexArrays::tex_coords has 2 units"
);

/// What one kind of array accepts (GL_INVALID_VALUE / GL_INVALID_ENUM at its gl*Pointer).
struct ArrayRule {
    name: &'static str,
    sizes: &'static [usize],
    kinds: &'static [ComponentType],
}

const UNNORMALIZED: &[ComponentType] = &[
    ComponentType::I16,
    ComponentType::I32,
    ComponentType::F32,
    ComponentType::F64,
];

const POSITION: ArrayRule = ArrayRule {
    name: "position array (glVertexPointer)",
    sizes: &[2, 3, 4],
    kinds: UNNORMALIZED,
};

const COLOR: ArrayRule = ArrayRule {
    name: "color array (glColorPointer)",
    sizes: &[3, 4],
    kinds: &[
        ComponentType::U8Norm,
        ComponentType::U16Norm,
        ComponentType::U32Norm,
        ComponentType::I8Norm,
        ComponentType::I16Norm,
        ComponentType::I32Norm,
        ComponentType::F32,
        ComponentType::F64,
    ],
};

const NORMAL: ArrayRule = ArrayRule {
    name: "normal array (glNormalPointer)",
    sizes: &[3],
    kinds: &[
        ComponentType::I8Norm,
        ComponentType::I16Norm,
        ComponentType::I32Norm,
        ComponentType::F32,
        ComponentType::F64,
    ],
};

const FOG_COORD: ArrayRule = ArrayRule {
    name: "fog coordinate array (glFogCoordPointer)",
    sizes: &[1],
    kinds: &[ComponentType::F32, ComponentType::F64],
};

const TEX_COORD: ArrayRule = ArrayRule {
    name: "texture coordinate array (glTexCoordPointer)",
    sizes: &[1, 2, 3, 4],
    kinds: UNNORMALIZED,
};

impl ArrayRule {
    /// The array's size and type are ones GL accepts here, and it holds vertex `end - 1`.
    fn check(&self, array: &ClientArray<'_>, first: usize, end: usize) -> Result<()> {
        if !self.sizes.contains(&array.size) {
            return Err(Error::OutOfRange {
                what: format!("{} size", self.name),
                value: array.size.to_string(),
                expected: format!("one of {:?} components", self.sizes),
            });
        }
        if !self.kinds.contains(&array.kind) {
            let names: Vec<&str> = self.kinds.iter().map(|k| k.gl_name()).collect();
            return Err(Error::OutOfRange {
                what: format!("{} type", self.name),
                value: array.kind.gl_name().into(),
                expected: names.join(", "),
            });
        }
        if array.len() < end {
            return Err(Error::OutOfRange {
                what: self.name.into(),
                value: format!("{} elements", array.len()),
                expected: format!("at least {end} for vertices {first}..{end}"),
            });
        }
        Ok(())
    }
}

impl<'a> VertexArrays<'a> {
    /// glInterleavedArrays(format, stride, pointer): the arrays of one interleaved block
    /// (texture coordinates on unit 0, the client-active unit GL starts with). `stride` 0 is
    /// the format's own size. Arrays the format lacks are disabled, as glInterleavedArrays
    /// disables them.
    pub fn interleaved(format: InterleavedFormat, stride: usize, data: &'a [u8]) -> Self {
        let (t, c, n, v) = format.layout();
        let mut offset = 0;
        let mut arrays = VertexArrays::default();
        let tex = (t > 0).then(|| {
            let a = (offset, t);
            offset += 4 * t;
            a
        });
        let color = c.map(|(size, kind)| {
            let a = (offset, size, kind);
            // C4UB takes 4 bytes; float colours 4 bytes a component.
            offset += size * kind.size();
            a
        });
        let normal = n.then(|| {
            let a = offset;
            offset += 12;
            a
        });
        let position = offset;
        offset += 4 * v;
        let stride = if stride == 0 { offset } else { stride };
        let array = |offset, size, kind| ClientArray {
            data,
            size,
            kind,
            stride,
            offset,
        };
        arrays.tex_coords[0] = tex.map(|(o, s)| array(o, s, ComponentType::F32));
        arrays.color = color.map(|(o, s, k)| array(o, s, k));
        arrays.normal = normal.map(|o| array(o, 3, ComponentType::F32));
        arrays.position = Some(array(position, v, ComponentType::F32));
        arrays
    }

    /// Vertices `first..first + count` as the renderer's vertex format, read now; attributes
    /// without an array take their value from `current` (GL's current attributes).
    pub(crate) fn gather(
        &self,
        first: usize,
        count: usize,
        current: &Vertex,
    ) -> Result<Vec<Vertex>> {
        let position = self.position.ok_or_else(|| {
            Error::Usage("drawing vertex arrays needs a position array (GL_VERTEX_ARRAY)".into())
        })?;
        let end = first + count;
        POSITION.check(&position, first, end)?;
        let optional = [
            (&COLOR, self.color),
            (&NORMAL, self.normal),
            (&FOG_COORD, self.fog_coord),
        ];
        let tex_coords = self.tex_coords.map(|array| (&TEX_COORD, array));
        for (rule, array) in optional.into_iter().chain(tex_coords) {
            if let Some(array) = &array {
                rule.check(array, first, end)?;
            }
        }
        let mut out = Vec::with_capacity(count);
        for i in first..end {
            let mut vertex = Vertex {
                flags: 0,
                ..*current
            };
            let mut p = [0.0, 0.0, 0.0, 1.0];
            position.read(i, &mut p);
            // A homogeneous position reaches the shaders divided by its w (w = 0 is kept as
            // it is: the shaders' w is 1).
            let w = if p[3] != 0.0 { p[3] } else { 1.0 };
            vertex.position = [p[0] / w, p[1] / w, p[2] / w];
            if let Some(c) = &self.color {
                // GL fills a missing alpha with 1.
                let mut color = [0.0, 0.0, 0.0, 1.0];
                c.read(i, &mut color);
                vertex.color = color;
            }
            if let Some(n) = &self.normal {
                n.read(i, &mut vertex.normal);
            }
            if let Some(f) = &self.fog_coord {
                f.read(i, std::slice::from_mut(&mut vertex.fog_coord));
            }
            for (unit, array) in self.tex_coords.iter().enumerate() {
                if let Some(t) = array {
                    // GL fills missing components with (0, 0, 0, 1).
                    let mut st = [0.0, 0.0, 0.0, 1.0];
                    t.read(i, &mut st);
                    vertex.tex_coords[unit] = st;
                }
            }
            out.push(vertex);
        }
        Ok(out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn current() -> Vertex {
        Vertex::new([0.0; 3], [0.25, 0.5, 0.75, 1.0])
            .with_normal([0.0, 1.0, 0.0])
            .with_fog_coord(7.0)
    }

    #[test]
    fn interleaved_layouts_match_gl() {
        // GL_C4UB_V3F: 4 colour bytes then 3 floats, stride 16.
        let mut bytes = vec![255u8, 0, 51, 255];
        for f in [1.0f32, 2.0, 3.0] {
            bytes.extend(f.to_le_bytes());
        }
        let arrays = VertexArrays::interleaved(InterleavedFormat::C4ubV3f, 0, &bytes);
        let v = arrays.gather(0, 1, &current()).expect("one vertex");
        assert_eq!(v[0].position, [1.0, 2.0, 3.0]);
        assert_eq!(v[0].color, [1.0, 0.0, 0.2, 1.0]);
        // No normal in the format: the current normal.
        assert_eq!(v[0].normal, [0.0, 1.0, 0.0]);
        // GL_T2F_C4F_N3F_V3F: 2 + 4 + 3 + 3 floats = 48 bytes, vertex at 36.
        let floats: Vec<f32> = (0..12).map(|i| i as f32).collect();
        let arrays = VertexArrays::interleaved(
            InterleavedFormat::T2fC4fN3fV3f,
            0,
            bytemuck::cast_slice(&floats),
        );
        let v = arrays.gather(0, 1, &current()).expect("one vertex");
        assert_eq!(v[0].tex_coords[0], [0.0, 1.0, 0.0, 1.0]);
        assert_eq!(v[0].color, [2.0, 3.0, 4.0, 5.0]);
        assert_eq!(v[0].normal, [6.0, 7.0, 8.0]);
        assert_eq!(v[0].position, [9.0, 10.0, 11.0]);
        assert_eq!(arrays.position.map(|p| p.stride), Some(48));
    }

    /// Each format with normals, against the byte offsets of GL 2.1 table 2.5 (written out
    /// here as (t, c, n, v, stride) in floats).
    #[test]
    fn interleaved_formats_with_normals_follow_gl_table() {
        let table = [
            (InterleavedFormat::N3fV3f, None, None, 0, 3, 6),
            (InterleavedFormat::C4fN3fV3f, None, Some(0), 4, 7, 10),
            (InterleavedFormat::T2fN3fV3f, Some(0), None, 2, 5, 8),
            (InterleavedFormat::T2fC4fN3fV3f, Some(0), Some(2), 6, 9, 12),
            (InterleavedFormat::T4fC4fN3fV4f, Some(0), Some(4), 8, 11, 15),
        ];
        for (format, t, c, n, v, stride) in table {
            // Two vertices, each float its own index, so a component's value is its offset.
            let floats: Vec<f32> = (0..2 * stride).map(|i| i as f32).collect();
            let arrays = VertexArrays::interleaved(format, 0, bytemuck::cast_slice(&floats));
            let got = arrays.gather(0, 2, &current()).expect("two vertices");
            for (k, vertex) in got.iter().enumerate() {
                let at = |o: usize| (k * stride + o) as f32;
                assert_eq!(vertex.normal, [at(n), at(n + 1), at(n + 2)], "{format:?}");
                let expected_position = if format == InterleavedFormat::T4fC4fN3fV4f {
                    // V4F: divided by w.
                    let w = at(v + 3);
                    [at(v) / w, at(v + 1) / w, at(v + 2) / w]
                } else {
                    [at(v), at(v + 1), at(v + 2)]
                };
                assert_eq!(vertex.position, expected_position, "{format:?}");
                match c {
                    Some(c) => assert_eq!(
                        vertex.color,
                        [at(c), at(c + 1), at(c + 2), at(c + 3)],
                        "{format:?}"
                    ),
                    None => assert_eq!(vertex.color, current().color, "{format:?}"),
                }
                match (t, format) {
                    (Some(t), InterleavedFormat::T4fC4fN3fV4f) => assert_eq!(
                        vertex.tex_coords[0],
                        [at(t), at(t + 1), at(t + 2), at(t + 3)]
                    ),
                    (Some(t), _) => {
                        assert_eq!(vertex.tex_coords[0], [at(t), at(t + 1), 0.0, 1.0])
                    }
                    (None, _) => assert_eq!(vertex.tex_coords[0], [0.0, 0.0, 0.0, 1.0]),
                }
                // No fog array: the current fog coordinate.
                assert_eq!(vertex.fog_coord, 7.0);
            }
        }
    }

    #[test]
    fn missing_arrays_use_the_current_attributes_and_short_arrays_are_errors() {
        let positions = [0.0f32, 0.0, 1.0, 0.0];
        let arrays = VertexArrays {
            position: Some(ClientArray::f32(&positions, 2)),
            ..Default::default()
        };
        let v = arrays.gather(0, 2, &current()).expect("two vertices");
        assert_eq!(v[1].color, [0.25, 0.5, 0.75, 1.0]);
        assert_eq!(v[1].normal, [0.0, 1.0, 0.0]);
        assert_eq!(v[1].fog_coord, 7.0);
        let err = arrays
            .gather(1, 2, &current())
            .expect_err("only 2 positions");
        assert!(err.to_string().contains("at least 3"), "{err}");
        let normals = [0.0f32, 0.0, 1.0];
        let short_normals = VertexArrays {
            normal: Some(ClientArray::f32(&normals, 3)),
            ..arrays
        };
        let err = short_normals
            .gather(0, 2, &current())
            .expect_err("1 normal");
        assert!(err.to_string().contains("normal array"), "{err}");
    }

    /// Integer normals are normalized as GL 2.1 table 2.9 says: (2c + 1) / (2^b − 1).
    #[test]
    fn integer_normals_are_normalized_as_gl_says() {
        let positions = [0.0f32; 9];
        let bytes: Vec<u8> = [-128i8, 0, 127, 63, -64, 1, 5, 6, 7]
            .iter()
            .map(|&c| c as u8)
            .collect();
        let shorts: Vec<u8> = [-32768i16, 0, 32767, 100, -101, 2, 3, 4, 5]
            .iter()
            .flat_map(|c| c.to_le_bytes())
            .collect();
        let ints: Vec<u8> = [i32::MIN, 0, i32::MAX, 1 << 20, -7, 0, 0, 0, 0]
            .iter()
            .flat_map(|c| c.to_le_bytes())
            .collect();
        let doubles = [0.125f64, -0.5, 0.75, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0];
        let cases: [(ClientArray, Vec<f64>, i32); 3] = [
            (
                ClientArray::of(&bytes, 3, ComponentType::I8Norm),
                vec![-128.0, 0.0, 127.0, 63.0, -64.0, 1.0],
                8,
            ),
            (
                ClientArray::of(&shorts, 3, ComponentType::I16Norm),
                vec![-32768.0, 0.0, 32767.0, 100.0, -101.0, 2.0],
                16,
            ),
            (
                ClientArray::of(&ints, 3, ComponentType::I32Norm),
                vec![
                    f64::from(i32::MIN),
                    0.0,
                    f64::from(i32::MAX),
                    f64::from(1 << 20),
                    -7.0,
                    0.0,
                ],
                32,
            ),
        ];
        for (array, raw, bits) in cases {
            let arrays = VertexArrays {
                position: Some(ClientArray::f32(&positions, 3)),
                normal: Some(array),
                ..Default::default()
            };
            let v = arrays.gather(0, 2, &current()).expect("two vertices");
            for (k, c) in raw.iter().enumerate() {
                let expected = ((2.0 * c + 1.0) / (2f64.powi(bits) - 1.0)) as f32;
                assert_eq!(v[k / 3].normal[k % 3], expected, "{bits}-bit component {k}");
            }
        }
        // Extremes: the largest byte is exactly 1, the smallest exactly −1.
        assert_eq!(ComponentType::I8Norm.decode(&[127]), 1.0);
        assert_eq!(ComponentType::I8Norm.decode(&[128]), -1.0);
        let arrays = VertexArrays {
            position: Some(ClientArray::f32(&positions, 3)),
            normal: Some(ClientArray::f64(&doubles, 3)),
            fog_coord: Some(ClientArray::f64(&doubles[..3], 1)),
            ..Default::default()
        };
        let v = arrays.gather(0, 3, &current()).expect("three vertices");
        assert_eq!(v[0].normal, [0.125, -0.5, 0.75]);
        assert_eq!(
            v.iter().map(|v| v.fog_coord).collect::<Vec<_>>(),
            [0.125, -0.5, 0.75]
        );
    }

    #[test]
    fn types_and_sizes_gl_refuses_are_errors() {
        let positions = [0.0f32; 6];
        let bytes = [0u8; 8];
        let base = VertexArrays {
            position: Some(ClientArray::f32(&positions, 3)),
            ..Default::default()
        };
        let refused = [
            // glNormalPointer has no size and no unsigned types.
            VertexArrays {
                normal: Some(ClientArray::of(&bytes, 3, ComponentType::U8Norm)),
                ..base
            },
            VertexArrays {
                normal: Some(ClientArray::f32(&positions, 2)),
                ..base
            },
            // glFogCoordPointer takes GL_FLOAT or GL_DOUBLE only.
            VertexArrays {
                fog_coord: Some(ClientArray::of(&bytes, 1, ComponentType::I16)),
                ..base
            },
            // Positions are not normalized types.
            VertexArrays {
                position: Some(ClientArray::of(&bytes, 2, ComponentType::U8Norm)),
                ..base
            },
        ];
        for arrays in refused {
            let err = arrays.gather(0, 1, &current()).expect_err("refused");
            assert!(matches!(err, Error::OutOfRange { .. }), "{err}");
        }
    }

    #[test]
    fn texture_coordinates_per_unit_fill_gl_defaults() {
        let positions = [0.0f32; 3];
        let st = [0.5f32, 0.25];
        let strq: Vec<u8> = [1i16, 2, 3, 4]
            .iter()
            .flat_map(|c| c.to_le_bytes())
            .collect();
        let arrays = VertexArrays {
            position: Some(ClientArray::f32(&positions, 3)),
            tex_coords: [
                Some(ClientArray::f32(&st, 2)),
                Some(ClientArray::of(&strq, 4, ComponentType::I16)),
            ],
            ..Default::default()
        };
        let v = arrays.gather(0, 1, &current()).expect("one vertex");
        assert_eq!(
            v[0].tex_coords,
            [[0.5, 0.25, 0.0, 1.0], [1.0, 2.0, 3.0, 4.0]]
        );
    }
}
