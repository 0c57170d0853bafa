//! The object keys `tex_coords` (unit 0) and `tex_coords_units` (one entry per texture unit):
//! glTexCoord / glMultiTexCoord per listed vertex, or one of the textbook's mapping functions
//! ([`crate::geometry::texmap`]) over the object's vertices, for listed vertices, shapes and
//! meshes alike. Missing components take GL's defaults (t = 0, r = 0, q = 1).

use std::ops::Range;

use super::{finite, Ctx};
use crate::geometry::texmap::{map_primitive, Mapping, MappingFrame};
use crate::gpu::vertex::MAX_TEXTURE_UNITS;
use crate::scene::format::{ObjectSpec, TexCoordsSpec};
use crate::scene::{Error, SceneDraw};

/// One unit's source with where it was written.
struct UnitSource<'a> {
    unit: usize,
    source: &'a TexCoordsSpec,
    span: Range<usize>,
    key: String,
}

/// The units the object's keys give, checked against each other and the unit count.
fn unit_sources<'a>(
    ctx: &Ctx<'_>,
    spec: &'a ObjectSpec,
    key: &str,
) -> Result<Vec<UnitSource<'a>>, Error> {
    match (&spec.tex_coords, &spec.tex_coords_units) {
        (Some(_), Some(units)) => Err(ctx.error(
            Some(units.span()),
            format!("{key}.tex_coords_units"),
            "`tex_coords` is unit 0 of `tex_coords_units`: give one of them",
        )),
        (Some(single), None) => Ok(vec![UnitSource {
            unit: 0,
            source: single.get_ref(),
            span: single.span(),
            key: format!("{key}.tex_coords"),
        }]),
        (None, Some(units)) => {
            if units.get_ref().len() > MAX_TEXTURE_UNITS {
                return Err(ctx.error(
                    Some(units.span()),
                    format!("{key}.tex_coords_units"),
                    format!(
                        "{} units given; expected at most {MAX_TEXTURE_UNITS} (texture units \
                         0..{MAX_TEXTURE_UNITS}, GL_MAX_TEXTURE_UNITS)",
                        units.get_ref().len()
                    ),
                ));
            }
            Ok(units
                .get_ref()
                .iter()
                .enumerate()
                .map(|(unit, source)| UnitSource {
                    unit,
                    source,
                    span: units.span(),
                    key: format!("{key}.tex_coords_units[{unit}]"),
                })
                .collect())
        }
        (None, None) => Ok(Vec::new()),
    }
}

/// Writes the object's `tex_coords` / `tex_coords_units` into its draws' vertices. `listed`:
/// the draws are the object's own `vertices` (only those take explicit lists).
pub(super) fn apply(
    ctx: &Ctx<'_>,
    spec: &ObjectSpec,
    key: &str,
    draws: &mut [SceneDraw],
    listed: bool,
) -> Result<(), Error> {
    for UnitSource {
        unit,
        source,
        span,
        key,
    } in unit_sources(ctx, spec, key)?
    {
        match source {
            TexCoordsSpec::Mapping(name) => {
                let mapping = match name.as_str() {
                    "spherical" => Mapping::Spherical,
                    "cylindrical" => Mapping::Cylindrical,
                    other => {
                        return Err(ctx.error(
                            Some(span),
                            key,
                            format!(
                                "expected [[s, t], ...], \"spherical\" or \"cylindrical\", got \
                                 {other:?}"
                            ),
                        ))
                    }
                };
                map_draws(mapping, unit, draws);
            }
            TexCoordsSpec::List(list) => {
                if !listed {
                    return Err(ctx.error(
                        Some(span),
                        key,
                        "a list of texture coordinates belongs to listed `vertices`; a shape or \
                         mesh takes \"spherical\" or \"cylindrical\"",
                    ));
                }
                let values = explicit(ctx, span, &key, list, draws)?;
                let vertices = draws.iter_mut().flat_map(|d| d.vertices.iter_mut());
                for (vertex, value) in vertices.zip(values) {
                    vertex.tex_coords[unit] = value;
                }
            }
        }
    }
    Ok(())
}

/// An explicit list as (s, t, r, q) per vertex: exactly one entry per vertex, each [s], [s, t]
/// or [s, t, r] of finite numbers.
fn explicit(
    ctx: &Ctx<'_>,
    span: Range<usize>,
    key: &str,
    list: &[Vec<f32>],
    draws: &[SceneDraw],
) -> Result<Vec<[f32; 4]>, Error> {
    let vertex_count: usize = draws.iter().map(|d| d.vertices.len()).sum();
    if list.len() != vertex_count {
        return Err(ctx.error(
            Some(span),
            key,
            format!(
                "expected one texture coordinate per vertex ({vertex_count}), got {}",
                list.len()
            ),
        ));
    }
    list.iter()
        .enumerate()
        .map(|(i, components)| {
            let ekey = format!("{key}[{i}]");
            if !(1..=3).contains(&components.len()) {
                return Err(ctx.error(
                    Some(span.clone()),
                    ekey,
                    format!(
                        "expected [s], [s, t] or [s, t, r], got {} components",
                        components.len()
                    ),
                ));
            }
            finite(ctx, Some(span.clone()), &ekey, components)?;
            // GL's defaults for what glTexCoord1f / 2f / 3f leave out.
            let mut strq = crate::gpu::vertex::INITIAL_TEX_COORD;
            strq[..components.len()].copy_from_slice(components);
            Ok(strq)
        })
        .collect()
}

/// The mapping over all the object's vertices (one frame: the object's bounding box), each draw
/// unwrapped along its own primitives.
fn map_draws(mapping: Mapping, unit: usize, draws: &mut [SceneDraw]) {
    let positions = draws
        .iter()
        .flat_map(|d| d.vertices.iter().map(|v| glam::Vec3::from(v.position)));
    let Some(frame) = MappingFrame::bounding(positions) else {
        return;
    };
    for draw in draws {
        let positions: Vec<glam::Vec3> = draw
            .vertices
            .iter()
            .map(|v| glam::Vec3::from(v.position))
            .collect();
        let st = map_primitive(mapping, &frame, draw.primitive, &positions);
        for (vertex, st) in draw.vertices.iter_mut().zip(st) {
            vertex.tex_coords[unit] = [st.x, st.y, 0.0, 1.0];
        }
    }
}
