//! `ashlar bench lighting`: what GL lighting costs per frame on the data-path bench's torus
//! grid, against the same grid drawn unlit in the same run.
//!
//! For every submission variant, object count and strategy (`vbo_static` by default): the
//! unlit frame (the ratio baseline), then the same frame lit with 0, 1, 2, 4, 8 lights per
//! vertex (Gouraud: GL_SMOOTH) and per fragment (Ashlar's Phong shade model). The lights are
//! positional, spread on a circle above the grid, attenuated, and the material is shiny, so
//! the diffuse, specular and attenuation terms all run; 0 lights is GL_LIGHTING on with no
//! light enabled (emission and global ambient only). Each torus has its own material colour,
//! so every torus streams a new lighting block, as a scene of different objects does; the
//! strips of one torus rebind it. The summary gives the cost of one more light: the
//! least-squares slope of the frame median over the light counts, per frequency.

use std::collections::HashMap;

use glam::Mat4;
use serde::Serialize;

use super::{scene, slope, BenchOptions, Measured, Strategy, Variant};
use crate::gpu::state::ShadeModel;
use crate::render::shading::{
    Faces, LightIndex, LightModelParam, LightParam, MaterialParam, ShadingOp, MAX_LIGHTS,
};
use crate::render::{RasterState, Renderer};

/// Where the lighting equation is evaluated.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Frequency {
    /// Per vertex, colours interpolated (GL_SMOOTH).
    Gouraud,
    /// Per fragment with interpolated normals and eye positions ([`ShadeModel::Phong`]).
    Phong,
}

impl Frequency {
    /// Both, in table order.
    pub const ALL: [Frequency; 2] = [Frequency::Gouraud, Frequency::Phong];

    /// The name used in tables and files.
    pub fn name(self) -> &'static str {
        match self {
            Frequency::Gouraud => "gouraud",
            Frequency::Phong => "phong",
        }
    }

    /// The shade model that lights at this frequency.
    pub fn shade_model(self) -> ShadeModel {
        match self {
            Frequency::Gouraud => ShadeModel::Smooth,
            Frequency::Phong => ShadeModel::Phong,
        }
    }
}

/// A lit frame: how many lights, evaluated how often.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize)]
pub struct Lit {
    /// Lighting frequency.
    pub frequency: Frequency,
    /// Enabled lights (0..=8).
    pub lights: usize,
}

/// What to run.
#[derive(Clone, Debug, Serialize)]
pub struct LightingBenchOptions {
    /// The torus grid, frames, strategies and submission variants, as the data-path bench
    /// takes them.
    #[serde(flatten)]
    pub grid: BenchOptions,
    /// Enabled light counts of the lit frames (each 0..=8).
    pub lights: Vec<usize>,
}

impl LightingBenchOptions {
    /// The default sweep: 1, 100 and 1 000 tori (one torus filling the target: the fragment
    /// cost; a thousand small ones: the per-vertex and per-draw cost), through `vbo_static`,
    /// with 0, 1, 2, 4 and 8 lights.
    pub fn full() -> Self {
        Self {
            grid: BenchOptions {
                objects: vec![1, 100, 1000],
                strategies: vec![Strategy::VboStatic],
                ..BenchOptions::full()
            },
            lights: vec![0, 1, 2, 4, 8],
        }
    }

    /// `--quick`: the quick data-path grid (smaller tori and target, fewer frames) at 1 and
    /// 100 tori.
    pub fn quick() -> Self {
        Self {
            grid: BenchOptions {
                objects: vec![1, 100],
                strategies: vec![Strategy::VboStatic],
                ..BenchOptions::quick()
            },
            ..Self::full()
        }
    }

    /// The frames of one (variant, object count, strategy), baseline first: unlit, then
    /// every frequency × light count.
    pub fn frames(&self) -> Vec<Option<Lit>> {
        std::iter::once(None)
            .chain(Frequency::ALL.iter().flat_map(|&frequency| {
                self.lights
                    .iter()
                    .map(move |&lights| Some(Lit { frequency, lights }))
            }))
            .collect()
    }

    /// Checks the ranges the sweep relies on.
    pub fn check(&self) -> Result<(), crate::gpu::Error> {
        self.grid.check()?;
        let range = |value: String, expected: &str| crate::gpu::Error::OutOfRange {
            what: "bench lights".into(),
            value,
            expected: expected.into(),
        };
        if self.lights.is_empty() {
            return Err(range("an empty list".into(), "at least one light count"));
        }
        match self.lights.iter().find(|&&n| n > MAX_LIGHTS) {
            Some(n) => Err(range(n.to_string(), &format!("0..={MAX_LIGHTS}"))),
            None => Ok(()),
        }
    }
}

/// One measured frame configuration.
#[derive(Clone, Debug, Serialize)]
pub struct LightingCell {
    /// What it ran and its times.
    #[serde(flatten)]
    pub measured: Measured,
    /// The lighting, `None` for the unlit baseline.
    pub lit: Option<Lit>,
    /// Vertex, index and uniform-block bytes streamed per frame: lit frames stream each
    /// torus's draw and lighting blocks.
    pub bytes_streamed: u64,
    /// Whether its final image equals the first strategy's for the same object count and
    /// lighting, pixel for pixel.
    pub identical: bool,
    /// How many pixels differ from that image.
    pub differing_pixels: usize,
    /// Frame median / the unlit frame's median of the same variant, object count and
    /// strategy in this run.
    pub ratio_to_unlit: f64,
}

/// The cost of one more light.
#[derive(Clone, Debug, Serialize)]
pub struct LightCost {
    /// Data path.
    pub strategy: Strategy,
    /// Submission variant.
    pub variant: Variant,
    /// Objects per frame.
    pub objects: usize,
    /// Lighting frequency.
    pub frequency: Frequency,
    /// Least-squares slope of the frame median over the light counts (ms per light).
    pub ms_per_light: f64,
    /// The same slope as a fraction of the unlit frame's median.
    pub ratio_per_light: f64,
}

/// The run.
#[derive(Clone, Debug, Serialize)]
pub struct LightingReport {
    /// Device name.
    pub device: String,
    /// Whether validation was on (it slows everything).
    pub validation: bool,
    /// What was run.
    pub options: LightingBenchOptions,
    /// Triangles per torus.
    pub triangles_per_object: usize,
    /// Cells in run order.
    pub cells: Vec<LightingCell>,
    /// Per (variant, object count, strategy, frequency): the cost of one more light (empty
    /// with fewer than two distinct light counts).
    pub light_costs: Vec<LightCost>,
}

/// GL_SHININESS of every torus: a tight highlight, so the specular term is real work.
pub const SHININESS: f32 = 48.0;

/// A colour on the hue circle at `t` (turns), fully saturated towards the mid-grey.
fn hue(t: f32) -> [f32; 4] {
    let channel = |offset: f32| 0.5 + 0.5 * (std::f32::consts::TAU * (t - offset)).cos();
    [channel(0.0), channel(1.0 / 3.0), channel(2.0 / 3.0), 1.0]
}

/// The state every torus of a `lit` frame on a `width × height` grid shares: GL_LIGHTING,
/// `lit.lights` positional lights on a circle above the grid's centre with constant, linear
/// and quadratic attenuation (about ½ at the grid's half-size), the shade model of the
/// frequency, GL_RESCALE_NORMAL (the placements scale uniformly) and a white specular
/// material of [`SHININESS`]. The view is the identity here, so the lights are set under an
/// identity modelview: their eye positions are the grid's coordinates.
pub fn lit_state(lit: Lit, width: u32, height: u32) -> RasterState {
    let mut state = scene::unlit_state();
    state.shade_model = lit.frequency.shade_model();
    let size = width.min(height) as f32;
    let (cx, cy) = (width as f32 / 2.0, height as f32 / 2.0);
    // Light colours shrink with the count so that eight lights do not saturate every pixel
    // (the cost is the same; the image stays readable).
    let intensity = (2.0 / lit.lights.max(1) as f32).min(1.0);
    let mut ops = vec![
        ShadingOp::Lighting(true),
        ShadingOp::RescaleNormal(true),
        ShadingOp::LightModel(LightModelParam::Ambient([0.2, 0.2, 0.2, 1.0])),
        ShadingOp::Material(
            Faces::FrontAndBack,
            MaterialParam::Specular([0.9, 0.9, 0.9, 1.0]),
        ),
        ShadingOp::Material(Faces::FrontAndBack, MaterialParam::Shininess(SHININESS)),
    ];
    for (i, index) in (0..lit.lights).filter_map(|i| Some((i, LightIndex::new(i)?))) {
        let angle = std::f32::consts::TAU * (i as f32 + 0.25) / lit.lights as f32;
        let tint = hue(i as f32 / lit.lights as f32).map(|c| (0.6 + 0.4 * c) * intensity);
        let colour = [tint[0], tint[1], tint[2], 1.0];
        ops.extend([
            ShadingOp::LightEnabled(index, true),
            ShadingOp::Light(index, LightParam::Diffuse(colour)),
            ShadingOp::Light(index, LightParam::Specular(colour)),
            ShadingOp::Light(
                index,
                LightParam::Position([
                    cx + 0.35 * size * angle.cos(),
                    cy + 0.35 * size * angle.sin(),
                    0.5 * size,
                    1.0,
                ]),
            ),
            ShadingOp::Light(index, LightParam::ConstantAttenuation(1.0)),
            ShadingOp::Light(index, LightParam::LinearAttenuation(1.0 / size)),
            ShadingOp::Light(index, LightParam::QuadraticAttenuation(1.0 / (size * size))),
        ]);
    }
    for op in ops {
        state.shading.apply(op, Mat4::IDENTITY);
    }
    state
}

/// The state of each of `objects` tori in a `lit` frame: [`lit_state`] with its own ambient
/// and diffuse material colour.
pub fn lit_states(lit: Lit, objects: usize, width: u32, height: u32) -> Vec<RasterState> {
    let shared = lit_state(lit, width, height);
    (0..objects)
        .map(|i| {
            let mut state = shared;
            // Golden-ratio steps around the hue circle: neighbours differ.
            let colour = hue(i as f32 * 0.618_034);
            state.shading.apply(
                ShadingOp::Material(
                    Faces::FrontAndBack,
                    MaterialParam::AmbientAndDiffuse(colour),
                ),
                Mat4::IDENTITY,
            );
            state
        })
        .collect()
}

/// Runs every cell.
pub fn run(
    renderer: &mut Renderer,
    options: &LightingBenchOptions,
) -> crate::Result<LightingReport> {
    options.check()?;
    let grid = &options.grid;
    let frames = options.frames();
    let sweep = super::Sweep::new(renderer, grid, |v| {
        grid.strategies_for(v).count() * grid.objects.len() * frames.len()
    })?;
    let unlit = vec![scene::unlit_state()];
    // The first image of each (object count, lighting), which every other strategy and
    // variant must reproduce.
    let mut images: HashMap<(usize, Option<Lit>), image::RgbaImage> = HashMap::new();
    let mut cells = Vec::new();
    sweep.run(renderer, |renderer, variant| {
        let strategies: Vec<Strategy> = grid.strategies_for(&variant.variant).collect();
        for &objects in &grid.objects {
            let placements = scene::grid(objects, grid.width, grid.height);
            for &strategy in &strategies {
                let mut unlit_ms = None;
                for &lit in &frames {
                    let states = match lit {
                        None => unlit.clone(),
                        Some(lit) => lit_states(lit, objects, grid.width, grid.height),
                    };
                    let label = format!("{} × {objects}, {}", strategy.name(), lit_label(lit));
                    let run = variant.cell(renderer, &placements, &states, strategy, &label)?;
                    let measured = run.measured(strategy, variant.variant, objects);
                    let median = measured.frame.median_ms;
                    // `frames` starts with the unlit frame.
                    let unlit_median = *unlit_ms.get_or_insert(median);
                    let differing_pixels = match images.get(&(objects, lit)) {
                        Some(image) => run.differing_pixels(image),
                        None => {
                            images.insert((objects, lit), run.image.clone());
                            0
                        }
                    };
                    cells.push(LightingCell {
                        measured,
                        lit,
                        bytes_streamed: run.bytes_streamed,
                        identical: differing_pixels == 0,
                        differing_pixels,
                        ratio_to_unlit: median / unlit_median.max(1e-9),
                    });
                }
            }
        }
        Ok(())
    })?;
    let light_costs = light_costs(&cells, distinct(&options.lights));
    Ok(LightingReport {
        device: renderer.device().info().name.clone(),
        validation: renderer.device().instance().validation_enabled(),
        options: options.clone(),
        triangles_per_object: grid.triangles_per_object(),
        cells,
        light_costs,
    })
}

/// How many different values `values` holds.
fn distinct(values: &[usize]) -> usize {
    let mut values = values.to_vec();
    values.sort_unstable();
    values.dedup();
    values.len()
}

/// The slope of frame time over light count per (variant, object count, strategy,
/// frequency), in run order; none with fewer than two distinct light counts.
fn light_costs(cells: &[LightingCell], distinct_lights: usize) -> Vec<LightCost> {
    if distinct_lights < 2 {
        return Vec::new();
    }
    // Each unlit cell heads the lit cells of its (variant, object count, strategy).
    let unlit_cells = cells.iter().filter(|c| c.lit.is_none());
    unlit_cells
        .flat_map(|unlit| {
            Frequency::ALL.iter().map(move |&frequency| {
                let points = lit_points(cells, unlit, frequency, |c| c.measured.frame.median_ms);
                let ms_per_light = slope(&points);
                let unlit = &unlit.measured;
                LightCost {
                    strategy: unlit.strategy,
                    variant: unlit.variant,
                    objects: unlit.objects,
                    frequency,
                    ms_per_light,
                    ratio_per_light: ms_per_light / unlit.frame.median_ms.max(1e-9),
                }
            })
        })
        .collect()
}

/// (light count, `value`) of the cells lit at `frequency` in the configuration of the
/// `unlit` cell, in run order.
pub fn lit_points(
    cells: &[LightingCell],
    unlit: &LightingCell,
    frequency: Frequency,
    value: impl Fn(&LightingCell) -> f64,
) -> Vec<(f64, f64)> {
    cells
        .iter()
        .filter(|c| c.measured.same_configuration(&unlit.measured))
        .filter_map(|c| match c.lit {
            Some(lit) if lit.frequency == frequency => Some((lit.lights as f64, value(c))),
            _ => None,
        })
        .collect()
}

/// `unlit`, or e.g. `phong, 4 lights`.
fn lit_label(lit: Option<Lit>) -> String {
    match lit {
        None => "unlit".into(),
        Some(lit) => format!("{}, {} lights", lit.frequency.name(), lit.lights),
    }
}

/// The report as a table, the cost per light after it.
pub fn table(report: &LightingReport) -> String {
    let grid = &report.options.grid;
    let mut out = format!(
        "{} tori of {} triangles at {}x{} on {} (validation {}), {} frames after {} warm-up, {}; ms per frame, median (min..max); ratio = frame median / the unlit frame of the same strategy, variant and object count in this run\n",
        grid.objects.iter().map(|n| n.to_string()).collect::<Vec<_>>().join("/"),
        report.triangles_per_object,
        grid.width,
        grid.height,
        report.device,
        if report.validation { "on" } else { "off" },
        grid.frames,
        grid.warmup,
        if grid.submit_per_object { "a submission per object" } else { "a submission per frame" }
    );
    out.push_str(&format!(
        "lit: positional lights with attenuation on a circle above the grid, white specular of shininess {SHININESS}, each torus its own material colour (a new lighting block per torus, every draw: 'streamed' is the uniform and vertex bytes per frame); gouraud = per vertex (GL_SMOOTH), phong = per fragment; 0 lights = GL_LIGHTING on, no light enabled (emission + global ambient)\n"
    ));
    out.push_str(&format!(
        "{} {:<8} {:>6} {} {:>9} {:>7} {:>4}\n",
        Measured::table_key_header(),
        "shading",
        "lights",
        Measured::table_times_header(),
        "streamed",
        "ratio",
        "same"
    ));
    for c in &report.cells {
        let row = &c.measured;
        out.push_str(&format!(
            "{} {:<8} {:>6} {} {:>8}K {:>7.2} {:>4}\n",
            row.table_key(),
            shading_name(c.lit),
            c.lit.map_or("-".to_owned(), |l| l.lights.to_string()),
            row.table_times(),
            c.bytes_streamed / 1024,
            c.ratio_to_unlit,
            super::same(c.identical)
        ));
    }
    if report.light_costs.is_empty() {
        out.push_str("cost per added light: n/a (give two or more --lights)\n");
    } else {
        let lights: Vec<String> = report
            .options
            .lights
            .iter()
            .map(|n| n.to_string())
            .collect();
        out.push_str(&format!(
            "cost per added light (least-squares slope of the frame median over {} lights):\n",
            lights.join("/")
        ));
        for k in &report.light_costs {
            out.push_str(&format!(
                "  {:<15} {:<20} {:>7} tori {:<8} {:>+9.3} ms per light ({:>+6.3} × the unlit frame)\n",
                k.strategy.name(),
                k.variant.label(),
                k.objects,
                k.frequency.name(),
                k.ms_per_light,
                k.ratio_per_light
            ));
        }
    }
    out
}

/// `unlit`, `gouraud` or `phong`.
pub fn shading_name(lit: Option<Lit>) -> &'static str {
    lit.map_or("unlit", |l| l.frequency.name())
}

/// The report as CSV: one line per cell, the data-path CSV's columns with `shading` and
/// `lights` (empty for the unlit frame) after `objects`.
pub fn csv(report: &LightingReport) -> String {
    let mut out = format!(
        "{},shading,lights,{},bytes_streamed,identical,ratio_to_unlit\n",
        Measured::CSV_KEY_HEADER,
        Measured::CSV_TIMES_HEADER
    );
    for c in &report.cells {
        let row = &c.measured;
        out.push_str(&format!(
            "{},{},{},{},{},{},{:.4}\n",
            row.csv_key(),
            shading_name(c.lit),
            c.lit.map_or(String::new(), |l| l.lights.to_string()),
            row.csv_times(),
            c.bytes_streamed,
            c.identical,
            c.ratio_to_unlit
        ));
    }
    out
}
