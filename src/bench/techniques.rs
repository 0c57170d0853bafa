//! `ashlar bench techniques`: what the multi-pass techniques cost per frame, against the same
//! scene drawn plainly in the same run (the built-in demo scenes at each size).
//!
//! For every size: the mirror scene plain and with its reflection (stencil and not), the
//! shadow scene plain and with its shadow, the transparent-quads scene plain (scene order),
//! sorted, and depth-peeled with 1, 2, 4 and 8 layers (every layer drawn: no early end) and
//! with the occlusion-query early end. Each cell is the median of `frames` frames (record,
//! submit, wait) after `warmup` unmeasured ones.

use std::time::Instant;

use serde::Serialize;

use super::{slope, Stats};
use crate::render::technique::{
    render_frame, DepthPeeling, FrameResources, PlanarShadow, Reflection, SortedTransparency,
    Technique,
};
use crate::render::Renderer;
use crate::scene::{builtin, Scene};

/// What to run.
#[derive(Clone, Debug, Serialize)]
pub struct TechniqueBenchOptions {
    /// Square target sizes.
    pub sizes: Vec<u32>,
    /// Measured frames per cell.
    pub frames: usize,
    /// Unmeasured frames before each cell.
    pub warmup: usize,
    /// Layer counts for the fixed-layer peeling cells.
    pub layers: Vec<u32>,
}

impl Default for TechniqueBenchOptions {
    fn default() -> Self {
        Self {
            sizes: vec![512, 1024],
            // Plain frames take well under a millisecond here; many frames steady the medians
            // and the whole suite still runs in seconds.
            frames: 30,
            warmup: 3,
            layers: vec![1, 2, 4, 8],
        }
    }
}

/// One measured configuration.
#[derive(Clone, Debug, Serialize)]
pub struct TechniqueCell {
    /// Square size.
    pub size: u32,
    /// Scene (built-in name).
    pub scene: &'static str,
    /// What was drawn: `plain`, `reflection`, `peel 4 layers`, ….
    pub technique: String,
    /// Frame time.
    pub frame: Stats,
    /// Median minus the plain median of the same scene and size.
    pub cost_ms: f64,
    /// Median / the plain median of the same scene and size.
    pub ratio_to_plain: f64,
    /// Depth-peeling layers drawn (0 otherwise).
    pub layers_drawn: u32,
}

/// The run.
#[derive(Clone, Debug, Serialize)]
pub struct TechniqueReport {
    /// Device name.
    pub device: String,
    /// What was run.
    pub options: TechniqueBenchOptions,
    /// Cells in run order.
    pub cells: Vec<TechniqueCell>,
    /// Per size: the cost of one more peeling layer, the least-squares slope of frame time
    /// over layer count (ms per layer).
    pub peel_ms_per_layer: Vec<(u32, f64)>,
}

fn builtin_scene(name: &str) -> crate::Result<Scene> {
    let builtin = builtin::all()
        .into_iter()
        .find(|b| b.name == name)
        .ok_or_else(|| crate::gpu::Error::Usage(format!("no built-in scene {name}")))?;
    Ok(builtin.scene()?)
}

fn time_frames(
    renderer: &mut Renderer,
    scene: &Scene,
    size: u32,
    techniques: &[&dyn Technique],
    options: &TechniqueBenchOptions,
) -> crate::Result<(Stats, u32)> {
    let target = renderer.create_target(size, size)?;
    let frame = scene.frame();
    let mut resources = FrameResources::default();
    let mut samples = Vec::with_capacity(options.frames);
    let mut layers = 0;
    for i in 0..options.warmup + options.frames {
        let start = Instant::now();
        let report = render_frame(renderer, &target, &frame, techniques, &mut resources)
            .map_err(|e| crate::gpu::Error::Usage(e.to_string()))?;
        renderer.finish()?;
        if i >= options.warmup {
            samples.push(start.elapsed().as_secs_f64() * 1e3);
        }
        layers = report.peel_layers;
    }
    Ok((Stats::of(&samples), layers))
}

/// Runs every cell.
pub fn run(
    renderer: &mut Renderer,
    options: &TechniqueBenchOptions,
) -> crate::Result<TechniqueReport> {
    if options.sizes.is_empty() || options.frames == 0 || options.layers.is_empty() {
        return Err(crate::gpu::Error::Usage(
            "technique bench: give at least one size, one frame and one layer count".into(),
        )
        .into());
    }
    let mirror_scene = builtin_scene("mirror_stencil")?;
    let shadow_scene = builtin_scene("shadow_stencil")?;
    let quads_scene = builtin_scene("transparency_peeled")?;
    let reflection = mirror_scene
        .reflection
        .ok_or_else(|| crate::gpu::Error::Usage("mirror_stencil has no [reflection]".into()))?;
    let unstenciled = Reflection {
        stencil: false,
        ..reflection
    };
    let shadow = shadow_scene
        .shadow
        .clone()
        .ok_or_else(|| crate::gpu::Error::Usage("shadow_stencil has no [shadow]".into()))?;
    let shadow_unstenciled = PlanarShadow {
        stencil: false,
        ..shadow.clone()
    };
    let mut cells = Vec::new();
    let mut peel_ms_per_layer = Vec::new();
    for &size in &options.sizes {
        let mut runs: Vec<(&'static str, String, Vec<&dyn Technique>)> = vec![
            ("mirror_stencil", "plain".into(), vec![]),
            ("mirror_stencil", "reflection".into(), vec![&reflection]),
            (
                "mirror_stencil",
                "reflection, no stencil".into(),
                vec![&unstenciled],
            ),
            ("shadow_stencil", "plain".into(), vec![]),
            ("shadow_stencil", "shadow".into(), vec![&shadow]),
            (
                "shadow_stencil",
                "shadow, no stencil".into(),
                vec![&shadow_unstenciled],
            ),
            ("transparency_peeled", "plain".into(), vec![]),
            (
                "transparency_peeled",
                "sorted".into(),
                vec![&SortedTransparency],
            ),
        ];
        let peels: Vec<DepthPeeling> = options
            .layers
            .iter()
            .map(|&layers| DepthPeeling {
                layers,
                early_end: false,
            })
            .chain(std::iter::once(DepthPeeling {
                layers: MAX_EARLY_END_LAYERS,
                early_end: true,
            }))
            .collect();
        for peel in &peels {
            let label = if peel.early_end {
                format!("peel, early end (≤ {} layers)", peel.layers)
            } else {
                format!("peel {} layers", peel.layers)
            };
            runs.push(("transparency_peeled", label, vec![peel]));
        }
        let mut plain_ms = 0.0;
        let mut layer_points = Vec::new();
        for (scene_name, technique, techniques) in runs {
            let scene = match scene_name {
                "mirror_stencil" => &mirror_scene,
                "shadow_stencil" => &shadow_scene,
                _ => &quads_scene,
            };
            let (frame, layers_drawn) = time_frames(renderer, scene, size, &techniques, options)?;
            if technique == "plain" {
                plain_ms = frame.median_ms;
            }
            if technique.starts_with("peel ") {
                layer_points.push((f64::from(layers_drawn), frame.median_ms));
            }
            cells.push(TechniqueCell {
                size,
                scene: scene_name,
                technique,
                frame,
                cost_ms: frame.median_ms - plain_ms,
                ratio_to_plain: if plain_ms > 0.0 {
                    frame.median_ms / plain_ms
                } else {
                    0.0
                },
                layers_drawn,
            });
        }
        peel_ms_per_layer.push((size, slope(&layer_points)));
    }
    Ok(TechniqueReport {
        device: renderer.device().info().name.clone(),
        options: options.clone(),
        cells,
        peel_ms_per_layer,
    })
}

/// Most layers of the early-end cell (it stops at the first empty layer before that).
pub const MAX_EARLY_END_LAYERS: u32 = 8;

/// The report as a table.
pub fn table(report: &TechniqueReport) -> String {
    let mut out = format!(
        "{}: median frame ms (min–max) of {} frames after {} warm-up; cost and ratio against the same scene drawn plainly\n",
        report.device, report.options.frames, report.options.warmup
    );
    out.push_str(&format!(
        "{:>5} {:<20} {:<30} {:>9} {:>17} {:>9} {:>7}\n",
        "size", "scene", "technique", "frame", "min–max", "cost", "ratio"
    ));
    for c in &report.cells {
        out.push_str(&format!(
            "{:>5} {:<20} {:<30} {:>9.2} {:>8.2}–{:<8.2} {:>+9.2} {:>7.2}\n",
            c.size,
            c.scene,
            c.technique,
            c.frame.median_ms,
            c.frame.min_ms,
            c.frame.max_ms,
            c.cost_ms,
            c.ratio_to_plain
        ));
    }
    let distinct_layers = {
        let mut layers = report.options.layers.clone();
        layers.sort_unstable();
        layers.dedup();
        layers.len()
    };
    for (size, ms) in &report.peel_ms_per_layer {
        if distinct_layers < 2 {
            out.push_str(&format!(
                "{size}²: cost per peeling layer: n/a (give two or more --layers)\n"
            ));
        } else {
            out.push_str(&format!(
                "{size}²: one more peeling layer costs {ms:.2} ms (slope over the fixed-layer cells)\n"
            ));
        }
    }
    out
}
