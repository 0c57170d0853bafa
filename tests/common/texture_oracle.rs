//! A CPU reference sampler for the texturing tests: GL's texture lookup (GL 2.1 §3.8.8,
//! textbook 6.1) written out from the specification, sharing no code with Ashlar.
//!
//! - wrap modes per axis on texel indices: GL_REPEAT, GL_MIRRORED_REPEAT, GL_CLAMP_TO_EDGE,
//!   GL_CLAMP_TO_BORDER (indices −1 and size read the border colour);
//! - GL_NEAREST: the texel under u = s·width (i = ⌊u⌋); GL_LINEAR: the 2 (2×2, 2×2×2)
//!   texels around u − ½, weighted by the fraction (bilinear, equation 6.1 of the textbook);
//! - the level of detail λ = log2 ρ + bias, ρ the larger of the lengths of (∂u/∂x, ∂v/∂x,
//!   ∂w/∂x) and (∂u/∂y, ∂v/∂y, ∂w/∂y) in texels, the derivatives given by the caller;
//! - magnification (mag filter, level 0) where λ ≤ 0, else minification: GL_NEAREST /
//!   GL_LINEAR on level 0, *_MIPMAP_NEAREST on level ⌈λ + ½⌉ − 1 (0 for λ ≤ ½),
//!   *_MIPMAP_LINEAR between levels ⌊λ⌋ and ⌊λ⌋ + 1 by the fraction of λ (trilinear), every
//!   level clamped to the last one.
//!
//! GL sets the mag/min switch c to 0.5 for GL_LINEAR magnification with a *_MIPMAP_NEAREST
//! minification; Vulkan has no such c (it switches at 0), so this oracle switches at 0, as
//! Ashlar can. Texels are RGBA floats: convert a base format with [`rgba_of_base`].
#![allow(dead_code)]

/// GL_TEXTURE_WRAP_*.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum OracleWrap {
    Repeat,
    MirroredRepeat,
    ClampToEdge,
    ClampToBorder,
}

/// GL_NEAREST / GL_LINEAR within one level.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum OracleFilter {
    Nearest,
    Linear,
}

/// The six GL_TEXTURE_MIN_FILTER values: the filter within a level and, for the mipmapped
/// ones, how levels are chosen.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum OracleMin {
    /// GL_NEAREST or GL_LINEAR: level 0 only.
    Level0(OracleFilter),
    /// GL_*_MIPMAP_NEAREST: the nearest level.
    MipmapNearest(OracleFilter),
    /// GL_*_MIPMAP_LINEAR: between the two nearest levels.
    MipmapLinear(OracleFilter),
}

/// One mip level: RGBA texels, row 0 = t's first row, slice 0 first.
#[derive(Clone, Debug, PartialEq)]
pub struct OracleLevel {
    pub width: usize,
    pub height: usize,
    pub depth: usize,
    pub texels: Vec<[f32; 4]>,
}

impl OracleLevel {
    fn texel(&self, i: usize, j: usize, k: usize) -> [f32; 4] {
        self.texels[(k * self.height + j) * self.width + i]
    }
}

/// A texture: 1, 2 or 3 dimensions (axes beyond are ignored), its levels, its border colour
/// (already in GL's RGBA for the base format).
#[derive(Clone, Debug, PartialEq)]
pub struct OracleTexture {
    pub dims: usize,
    pub levels: Vec<OracleLevel>,
    pub border: [f32; 4],
}

/// The sampling state.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OracleSampler {
    pub wrap: [OracleWrap; 3],
    pub mag: OracleFilter,
    pub min: OracleMin,
    pub lod_bias: f32,
}

/// Screen-space derivatives of (s, t, r): ∂/∂x and ∂/∂y.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Derivatives {
    pub dx: [f32; 3],
    pub dy: [f32; 3],
}

/// GL's RGBA of a texel of a base format with `channels` channels (8-bit): luminance
/// (L, L, L, 1), luminance-alpha (L, L, L, A), RGB (R, G, B, 1), RGBA.
pub fn rgba_of_base(texel: &[u8]) -> [f32; 4] {
    let f = |b: u8| f32::from(b) / 255.0;
    match *texel {
        [l] => [f(l), f(l), f(l), 1.0],
        [l, a] => [f(l), f(l), f(l), f(a)],
        [r, g, b] => [f(r), f(g), f(b), 1.0],
        [r, g, b, a] => [f(r), f(g), f(b), f(a)],
        _ => panic!("a texel has 1 to 4 channels, not {}", texel.len()),
    }
}

impl OracleLevel {
    /// A level from base-format bytes (`channels` per texel).
    pub fn from_base(
        width: usize,
        height: usize,
        depth: usize,
        channels: usize,
        bytes: &[u8],
    ) -> Self {
        assert_eq!(bytes.len(), width * height * depth * channels, "level size");
        Self {
            width,
            height,
            depth,
            texels: bytes.chunks_exact(channels).map(rgba_of_base).collect(),
        }
    }
}

/// The texel index a wrap mode makes of `i` on an axis of `size` texels; `None` for the
/// border (GL_CLAMP_TO_BORDER outside the texture).
pub fn wrap_index(wrap: OracleWrap, i: i64, size: usize) -> Option<usize> {
    let n = size as i64;
    let index = match wrap {
        OracleWrap::Repeat => i.rem_euclid(n),
        OracleWrap::ClampToEdge => i.clamp(0, n - 1),
        OracleWrap::ClampToBorder => {
            if i < 0 || i >= n {
                return None;
            }
            i
        }
        OracleWrap::MirroredRepeat => {
            // GL 4.6 §8.14.2: (size − 1) − mirror((i mod 2·size) − size), mirror(a) = a for
            // a ≥ 0, else −(1 + a).
            let a = i.rem_euclid(2 * n) - n;
            let mirrored = if a >= 0 { a } else { -(1 + a) };
            (n - 1) - mirrored
        }
    };
    Some(index as usize)
}

/// The candidate texels and weights of one axis: nearest gives one, linear two.
fn axis_taps(
    filter: OracleFilter,
    coord: f32,
    size: usize,
    wrap: OracleWrap,
) -> Vec<(Option<usize>, f32)> {
    let u = coord * size as f32;
    match filter {
        OracleFilter::Nearest => {
            // At s = 1 exactly ⌊u⌋ = size: the edge texel when clamped to the edge, texel 0
            // when repeated, the border when clamped to it.
            vec![(wrap_index(wrap, u.floor() as i64, size), 1.0)]
        }
        OracleFilter::Linear => {
            let base = (u - 0.5).floor();
            let alpha = (u - 0.5) - base;
            let i0 = base as i64;
            vec![
                (wrap_index(wrap, i0, size), 1.0 - alpha),
                (wrap_index(wrap, i0 + 1, size), alpha),
            ]
        }
    }
}

impl OracleTexture {
    /// One level sampled with `filter` at (s, t, r).
    pub fn sample_level(
        &self,
        level: usize,
        filter: OracleFilter,
        wrap: [OracleWrap; 3],
        coord: [f32; 3],
    ) -> [f32; 4] {
        let lvl = &self.levels[level];
        let sizes = [lvl.width, lvl.height, lvl.depth];
        let taps: Vec<Vec<(Option<usize>, f32)>> = (0..3)
            .map(|axis| {
                if axis < self.dims {
                    axis_taps(filter, coord[axis], sizes[axis], wrap[axis])
                } else {
                    vec![(Some(0), 1.0)]
                }
            })
            .collect();
        let mut sum = [0.0f32; 4];
        for &(i, wi) in &taps[0] {
            for &(j, wj) in &taps[1] {
                for &(k, wk) in &taps[2] {
                    let weight = wi * wj * wk;
                    let texel = match (i, j, k) {
                        (Some(i), Some(j), Some(k)) => lvl.texel(i, j, k),
                        _ => self.border,
                    };
                    for c in 0..4 {
                        sum[c] += weight * texel[c];
                    }
                }
            }
        }
        sum
    }

    /// GL's λ before the bias: log2 ρ, ρ from the derivatives scaled to level 0's texels.
    pub fn lambda_base(&self, derivatives: &Derivatives) -> f32 {
        let level = &self.levels[0];
        let sizes = [level.width, level.height, level.depth];
        let length = |d: &[f32; 3]| {
            (0..self.dims)
                .map(|axis| (d[axis] * sizes[axis] as f32).powi(2))
                .sum::<f32>()
                .sqrt()
        };
        length(&derivatives.dx).max(length(&derivatives.dy)).log2()
    }

    /// GL's texture lookup at (s, t, r) with the given derivatives.
    pub fn sample(
        &self,
        sampler: &OracleSampler,
        coord: [f32; 3],
        derivatives: &Derivatives,
    ) -> [f32; 4] {
        let lambda = self.lambda_base(derivatives) + sampler.lod_bias;
        self.sample_at_lambda(sampler, coord, lambda)
    }

    /// GL's texture lookup at (s, t, r) for a given λ (bias included).
    pub fn sample_at_lambda(
        &self,
        sampler: &OracleSampler,
        coord: [f32; 3],
        lambda: f32,
    ) -> [f32; 4] {
        let last = self.levels.len() - 1;
        if lambda <= 0.0 {
            return self.sample_level(0, sampler.mag, sampler.wrap, coord);
        }
        match sampler.min {
            OracleMin::Level0(filter) => self.sample_level(0, filter, sampler.wrap, coord),
            OracleMin::MipmapNearest(filter) => {
                let level = if lambda <= 0.5 {
                    0
                } else {
                    ((lambda + 0.5).ceil() - 1.0) as usize
                };
                self.sample_level(level.min(last), filter, sampler.wrap, coord)
            }
            OracleMin::MipmapLinear(filter) => {
                let d1 = (lambda.floor() as usize).min(last);
                if d1 == last {
                    return self.sample_level(last, filter, sampler.wrap, coord);
                }
                let fraction = lambda - lambda.floor();
                let t1 = self.sample_level(d1, filter, sampler.wrap, coord);
                let t2 = self.sample_level(d1 + 1, filter, sampler.wrap, coord);
                std::array::from_fn(|c| (1.0 - fraction) * t1[c] + fraction * t2[c])
            }
        }
    }
}
