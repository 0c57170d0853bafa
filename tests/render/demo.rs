//! The built-in scenes (`ashlar demo`) against golden images in tests/golden/, each at a
//! tolerance that accepts today's render and rejects the figure's known-wrong variants.
//!
//! A pixel differs when some channel is more than 2 away from the golden. Each figure has a
//! [`Tolerance`]: how many pixels may differ at all, and how many of those may lie outside the
//! 1-px edge band (differences no displacement of one pixel explains; see `image_diff`).
//! `wrong_variants_exceed_their_figures_tolerance` renders, per figure, what a plausible bug
//! would draw (the depth test, culling, front face or shade model toggled, the stencil off,
//! the other transparency method, the whole picture one pixel off in x or in y, ...) and
//! asserts that the tolerance rejects each; it prints every measured distance
//! (`cargo test --test render demo:: -- --nocapture`).
//!
//! Refresh after an intended change with `make goldens` (ASHLAR_UPDATE_GOLDENS=1), then look
//! at the new images before committing them.

use crate::common;
use crate::image_diff::{
    difference_picture, distance, save_for_inspection, shifted, Distance, Tolerance,
};

use std::path::{Path, PathBuf};

use ashlar::gpu::state::{CullFace, FrontFace, PolygonMode, ShadeModel};
use ashlar::render::shading::{FogMode, SpecularModel};
use ashlar::render::technique::Transparency;
use ashlar::render::{RasterState, Renderer};
use ashlar::scene::{builtin, Scene};
use image::RgbaImage;

/// Largest channel difference of a matching pixel: rounding of interpolated colours and of
/// blending may differ by a step or two between drivers.
pub const CHANNEL_TOLERANCE: u8 = 2;

/// A known-wrong way to draw a figure.
pub enum Wrong {
    /// Every object's state changed.
    State(&'static str, fn(&mut RasterState)),
    /// The scene changed otherwise (its techniques, its draws).
    Scene(&'static str, fn(&mut Scene)),
    /// Another built-in figure's picture.
    Figure(&'static str),
}

/// A built-in figure: its tolerance against its golden and what it must tell apart.
pub struct Figure {
    pub name: &'static str,
    pub tolerance: Tolerance,
    /// Known-wrong variants; the 1-px shifts in x and y are added to every figure.
    pub wrong: &'static [Wrong],
}

const DEPTH_TEST_TOGGLED: Wrong =
    Wrong::State("depth test toggled", |s| s.depth_test = !s.depth_test);
const CULL_BACK: Wrong = Wrong::State("back faces culled", |s| s.cull_face = CullFace::Back);
const CULL_NONE: Wrong = Wrong::State("culling off", |s| s.cull_face = CullFace::None);
const CULL_FRONT: Wrong = Wrong::State("front faces culled", |s| s.cull_face = CullFace::Front);
const fn flipped(front_face: FrontFace) -> FrontFace {
    match front_face {
        FrontFace::Ccw => FrontFace::Cw,
        FrontFace::Cw => FrontFace::Ccw,
    }
}
const FRONT_FACE_FLIPPED: Wrong = Wrong::State("front face flipped", |s| {
    s.front_face = flipped(s.front_face)
});
/// The state's glFrontFace does not reach generated shapes, which carry their generator's
/// (`SceneDraw::front_face`): this flips every draw's own.
const EVERY_DRAW_FRONT_FACE_FLIPPED: Wrong =
    Wrong::Scene("every draw's front face flipped", |scene| {
        for object in &mut scene.objects {
            let inherited = object.state.front_face;
            for draw in &mut object.draws {
                draw.front_face = Some(flipped(draw.front_face.unwrap_or(inherited)));
            }
        }
    });
const SHADE_MODEL_FLIPPED: Wrong = Wrong::State("shade model flipped", |s| {
    s.shade_model = match s.shade_model {
        ShadeModel::Smooth => ShadeModel::Flat,
        ShadeModel::Flat | ShadeModel::Phong => ShadeModel::Smooth,
    }
});
const BACK_MODE_SWAPPED: Wrong = Wrong::State("back faces filled/lines swapped", |s| {
    s.polygon_mode.back = match s.polygon_mode.back {
        PolygonMode::Fill => PolygonMode::Line,
        _ => PolygonMode::Fill,
    }
});
const FILLED: Wrong = Wrong::State("polygons filled", |s| {
    s.polygon_mode.front = PolygonMode::Fill;
    s.polygon_mode.back = PolygonMode::Fill;
});
const POINT_SMOOTH_TOGGLED: Wrong =
    Wrong::State("point smooth toggled", |s| s.point_smooth = !s.point_smooth);
const POINT_ONE_LARGER: Wrong = Wrong::State("point size + 1", |s| s.point_size += 1.0);
const LINES_ONE_WIDER: Wrong = Wrong::State("line width + 1", |s| s.line_width += 1.0);
const LINES_WIDTH_ONE: Wrong = Wrong::State("line width 1", |s| s.line_width = 1.0);
const EDGE_FLAGS_IGNORED: Wrong = Wrong::Scene("edge flags ignored", |scene| {
    for draw in scene.objects.iter_mut().flat_map(|o| &mut o.draws) {
        draw.edge_flags = None;
    }
});
const REFLECTION_STENCIL_TOGGLED: Wrong = Wrong::Scene("mirror stencil toggled", |scene| {
    if let Some(r) = &mut scene.reflection {
        r.stencil = !r.stencil;
    }
});
const NO_REFLECTION: Wrong = Wrong::Scene("no reflection", |scene| scene.reflection = None);
const SHADOW_STENCIL_TOGGLED: Wrong = Wrong::Scene("shadow stencil toggled", |scene| {
    if let Some(s) = &mut scene.shadow {
        s.stencil = !s.stencil;
    }
});
const NO_SHADOW: Wrong = Wrong::Scene("no shadow", |scene| scene.shadow = None);
const UNSORTED: Wrong = Wrong::Scene("transparency in file order", |scene| {
    scene.transparency = Transparency::None
});
const SORTED: Wrong = Wrong::Scene("sorted instead", |scene| {
    scene.transparency = Transparency::Sorted
});
const PEELED: Wrong = Wrong::Scene("peeled instead", |scene| {
    scene.transparency = Transparency::DepthPeeling { layers: 8 }
});

const LIGHTING_OFF: Wrong = Wrong::State("lighting off", |s| s.shading.lighting = false);
const TWO_SIDE_TOGGLED: Wrong = Wrong::State("two-sided lighting toggled", |s| {
    s.shading.model.two_side = !s.shading.model.two_side
});
const SPECULAR_MODELS_ROTATED: Wrong = Wrong::State("specular models rotated", |s| {
    for material in &mut s.shading.materials {
        material.specular_model = match material.specular_model {
            SpecularModel::Blinn => SpecularModel::Phong,
            SpecularModel::Phong => SpecularModel::Schlick,
            SpecularModel::Schlick => SpecularModel::Blinn,
        }
    }
});
const GOURAUD_PER_FRAGMENT: Wrong = Wrong::State("Gouraud lit per fragment", |s| {
    if s.shade_model == ShadeModel::Smooth {
        s.shade_model = ShadeModel::Phong;
    }
});
const NO_ATTENUATION: Wrong = Wrong::State("attenuation off", |s| {
    for light in &mut s.shading.lights {
        light.attenuation = [1.0, 0.0, 0.0];
    }
});
const NO_SPOT_CONE: Wrong = Wrong::State("spot cone off", |s| {
    for light in &mut s.shading.lights {
        light.spot_cutoff = 180.0;
    }
});
const FOG_OFF: Wrong = Wrong::State("fog off", |s| s.shading.fog_enabled = false);
const FOG_MODES_ROTATED: Wrong = Wrong::State("fog modes rotated", |s| {
    s.shading.fog.mode = match s.shading.fog.mode {
        FogMode::Linear => FogMode::Exp,
        FogMode::Exp => FogMode::Exp2,
        FogMode::Exp2 => FogMode::Linear,
    }
});

const fn entry(name: &'static str, tolerance: Tolerance, wrong: &'static [Wrong]) -> Figure {
    Figure {
        name,
        tolerance,
        wrong,
    }
}

const fn tolerance(differing: usize, outside_edge_band: usize) -> Tolerance {
    Tolerance {
        differing,
        outside_edge_band,
    }
}

/// Every built-in figure, in `builtin::all()`'s order.
/// What could go wrong with listing 4.1's mantle with back faces as lines (fig. 4.1).
const MANTLE_WRONG: &[Wrong] = &[
    DEPTH_TEST_TOGGLED,
    CULL_BACK,
    FRONT_FACE_FLIPPED,
    SHADE_MODEL_FLIPPED,
    BACK_MODE_SWAPPED,
];

pub const FIGURES: &[Figure] = &[
    // Nearest wrong: shifted 1 px in y 792/0; outside the band: depth test toggled 555/165.
    entry("cylinder_depth_test", tolerance(396, 82), MANTLE_WRONG),
    // Nearest wrong: shifted 1 px in y 982/0; outside the band: depth test toggled 555/165.
    entry("cylinder_no_depth_test", tolerance(491, 82), MANTLE_WRONG),
    // Nearest wrong: shifted 1 px in y 400/0; outside the band: culling off 485/476.
    // The depth test is moot here: culled, the convex mantle never overlaps itself.
    entry(
        "cylinder_cull_back",
        tolerance(200, 200),
        &[
            CULL_NONE,
            CULL_FRONT,
            FRONT_FACE_FLIPPED,
            SHADE_MODEL_FLIPPED,
        ],
    ),
    // Nearest wrong: line width + 1 416/0; outside the band: back faces culled 420/420.
    entry(
        "winding",
        tolerance(208, 208),
        &[
            FRONT_FACE_FLIPPED,
            CULL_BACK,
            BACK_MODE_SWAPPED,
            LINES_ONE_WIDER,
        ],
    ),
    // Nearest wrong: shifted 1 px in y 600/0; outside the band: back faces filled/lines swapped 2848/2617.
    // Flipping the front face is moot: both faces are filled, flat, in the same colours.
    entry(
        "cylinder_filled_back",
        tolerance(300, 300),
        &[BACK_MODE_SWAPPED, DEPTH_TEST_TOGGLED, SHADE_MODEL_FLIPPED],
    ),
    // Nearest wrong: shifted 1 px in x 80/0; outside the band: point smooth toggled 408/384.
    entry(
        "point_square",
        tolerance(40, 40),
        &[POINT_SMOOTH_TOGGLED, POINT_ONE_LARGER],
    ),
    // Nearest wrong: shifted 1 px in x 152/0; outside the band: point size + 1 112/96.
    entry(
        "point_smooth",
        tolerance(76, 48),
        &[POINT_SMOOTH_TOGGLED, POINT_ONE_LARGER],
    ),
    // Nearest wrong: shifted 1 px in x 396/0; outside the band: as arm_blended 3200/3197.
    entry(
        "arm_rigid",
        tolerance(198, 198),
        &[Wrong::Figure("arm_blended")],
    ),
    // Nearest wrong: shifted 1 px in x 752/0; outside the band: shade model flipped 2875/2875.
    entry(
        "arm_blended",
        tolerance(376, 376),
        &[Wrong::Figure("arm_rigid"), SHADE_MODEL_FLIPPED],
    ),
    // Nearest wrong: shifted 1 px in y 1775/0; outside the band: front faces culled 194/120.
    entry(
        "orientations_slerp_squad",
        tolerance(887, 60),
        &[DEPTH_TEST_TOGGLED, CULL_FRONT],
    ),
    // Nearest wrong: shifted 1 px in x 3116/0; outside the band: line width + 1 2212/40.
    entry(
        "gear_all_edges",
        tolerance(1558, 20),
        &[Wrong::Figure("gear_edge_flags"), FILLED, LINES_ONE_WIDER],
    ),
    // Nearest wrong: shifted 1 px in x 2736/0; outside the band: line width + 1 2162/44.
    entry(
        "gear_edge_flags",
        tolerance(1368, 22),
        &[EDGE_FLAGS_IGNORED, FILLED, LINES_ONE_WIDER],
    ),
    // Nearest wrong: shifted 1 px in y 1279/0; outside the band: point smooth toggled 64/9.
    entry(
        "bezier_curve",
        tolerance(639, 4),
        &[LINES_WIDTH_ONE, POINT_SMOOTH_TOGGLED],
    ),
    // Nearest wrong: shifted 1 px in y 24249/0; outside the band: back faces culled 763/398.
    entry(
        "gallery",
        tolerance(12124, 199),
        &[DEPTH_TEST_TOGGLED, SHADE_MODEL_FLIPPED, CULL_BACK],
    ),
    // Nearest wrong: shifted 1 px in x 653/0; outside the band: front faces culled 2468/2468.
    // Not the depth test toggled: it changes 6 pixels, all in the edge band (the road is
    // drawn first and the cars stand in front of it), as close as edge noise.
    entry("car_on_road", tolerance(326, 326), &[CULL_FRONT]),
    // Nearest wrong: shifted 1 px in y 794/0; outside the band: depth test toggled 381/379.
    entry(
        "cylinder_smooth",
        tolerance(397, 189),
        &[
            SHADE_MODEL_FLIPPED,
            DEPTH_TEST_TOGGLED,
            FRONT_FACE_FLIPPED,
            BACK_MODE_SWAPPED,
        ],
    ),
    // Nearest wrong: shifted 1 px in x 2143/0; outside the band: mirror stencil toggled 3912/3912.
    entry(
        "mirror_stencil",
        tolerance(1071, 1071),
        &[
            REFLECTION_STENCIL_TOGGLED,
            NO_REFLECTION,
            FRONT_FACE_FLIPPED,
            LIGHTING_OFF,
        ],
    ),
    // Nearest wrong: shifted 1 px in x 2668/0; outside the band: mirror stencil toggled 3912/3912.
    entry(
        "mirror_no_stencil",
        tolerance(1334, 1334),
        &[
            REFLECTION_STENCIL_TOGGLED,
            NO_REFLECTION,
            FRONT_FACE_FLIPPED,
            LIGHTING_OFF,
        ],
    ),
    // Nearest wrong: shifted 1 px in x 1641/0; outside the band: depth test toggled 10/9.
    entry(
        "shadow_stencil",
        tolerance(820, 4),
        &[
            SHADOW_STENCIL_TOGGLED,
            NO_SHADOW,
            DEPTH_TEST_TOGGLED,
            LIGHTING_OFF,
        ],
    ),
    // Nearest wrong: shifted 1 px in x 1822/0; outside the band: shifted 1 px in y 3145/6.
    entry(
        "shadow_no_stencil",
        tolerance(911, 3),
        &[
            SHADOW_STENCIL_TOGGLED,
            NO_SHADOW,
            DEPTH_TEST_TOGGLED,
            LIGHTING_OFF,
        ],
    ),
    // Nearest wrong: shifted 1 px in x 1161/0; outside the band: peeled instead 10645/10645.
    // The depth test is moot: the wall is drawn first and the quads, in front of it, are
    // blended without depth writes.
    entry(
        "transparency_sorted",
        tolerance(580, 580),
        &[PEELED, UNSORTED],
    ),
    // Nearest wrong: shifted 1 px in x 1282/0; outside the band: sorted instead 10645/10645.
    entry(
        "transparency_peeled",
        tolerance(641, 641),
        &[SORTED, UNSORTED],
    ),
    // Sorting the glass whole draws its outer wall before the inner one: the near outer wall
    // under the far inner wall wherever both cover a pixel; in file order it is listing 5.4's
    // own picture (the object's blending, alpha included). Unculled, the near inner and far outer walls add
    // two more layers. Nearest wrong: shifted 1 px in y 376/0; outside the band: sorted
    // instead 18790/18790.
    entry(
        "lit_glass",
        tolerance(188, 188),
        &[SORTED, UNSORTED, CULL_NONE, LIGHTING_OFF],
    ),
    // Nearest wrong: shifted 1 px in x 32847/0; outside the band: shade model flipped (lit per
    // vertex) 5393/3747.
    entry(
        "specular_grid",
        tolerance(16423, 1873),
        &[SPECULAR_MODELS_ROTATED, SHADE_MODEL_FLIPPED, LIGHTING_OFF],
    ),
    // Nearest wrong: shifted 1 px in x 10999/0; outside the band: Gouraud lit per fragment
    // 8452/5109.
    entry(
        "shading_frequencies",
        tolerance(5499, 2554),
        &[SHADE_MODEL_FLIPPED, GOURAUD_PER_FRAGMENT, LIGHTING_OFF],
    ),
    // Nearest wrong: shifted 1 px in x 4632/0; outside the band: shade model flipped 12964/8952.
    entry(
        "spot_and_point_lights",
        tolerance(2316, 2316),
        &[
            NO_ATTENUATION,
            NO_SPOT_CONE,
            SHADE_MODEL_FLIPPED,
            LIGHTING_OFF,
        ],
    ),
    // Nearest wrong: shifted 1 px in y 526/0; outside the band: two-sided lighting toggled
    // 9662/9662. Two-sided, a flipped winding swaps the materials: the outside blue, the
    // inside orange.
    entry(
        "two_sided_cylinder",
        tolerance(263, 263),
        &[
            TWO_SIDE_TOGGLED,
            EVERY_DRAW_FRONT_FACE_FLIPPED,
            CULL_BACK,
            LIGHTING_OFF,
        ],
    ),
    // Nearest wrong: shifted 1 px in y 519/0; outside the band: back faces culled 9662/9659.
    // Flipping the winding is moot here: one-sided lighting lights both faces alike.
    entry(
        "one_sided_cylinder",
        tolerance(259, 259),
        &[TWO_SIDE_TOGGLED, CULL_BACK, LIGHTING_OFF],
    ),
    // Nearest wrong: shifted 1 px in y 8316/0; outside the band: fog modes rotated 13108/13106.
    entry(
        "fog_modes",
        tolerance(4158, 4158),
        &[FOG_OFF, FOG_MODES_ROTATED, LIGHTING_OFF],
    ),
    // Nearest wrong: shifted 1 px in y 10976/0; outside the band: shade model flipped (lit per
    // vertex) 11242/8155.
    entry(
        "teapot_lit",
        tolerance(5488, 4077),
        &[
            SHADE_MODEL_FLIPPED,
            SPECULAR_MODELS_ROTATED,
            EVERY_DRAW_FRONT_FACE_FLIPPED,
            LIGHTING_OFF,
        ],
    ),
];

/// The 1-px shifts every figure must reject, as (label, dx, dy).
pub const SHIFTS: [(&str, i32, i32); 2] =
    [("shifted 1 px in x", 1, 0), ("shifted 1 px in y", 0, 1)];

fn golden_path(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/golden")
        .join(format!("{name}.png"))
}

fn golden(name: &str) -> RgbaImage {
    let path = golden_path(name);
    image::open(&path)
        .unwrap_or_else(|e| panic!("{}: {e} (run `make goldens` to create it)", path.display()))
        .to_rgba8()
}

/// The built-in scene called `name`.
pub fn builtin(name: &str) -> builtin::Builtin {
    builtin::all()
        .into_iter()
        .find(|b| b.name == name)
        .unwrap_or_else(|| panic!("no built-in scene {name}"))
}

pub fn builtin_scene(name: &str) -> Scene {
    builtin(name).scene().expect("built-in scene parses")
}

fn render(r: &mut Renderer, scene: &Scene) -> RgbaImage {
    scene.render(r).expect("renders")
}

pub fn figure(name: &str) -> &'static Figure {
    FIGURES
        .iter()
        .find(|f| f.name == name)
        .unwrap_or_else(|| panic!("{name}: a built-in scene without a tolerance in FIGURES"))
}

#[test]
fn every_builtin_has_exactly_one_figure_entry() {
    let names: Vec<&str> = builtin::all().iter().map(|b| b.name).collect();
    let figures: Vec<&str> = FIGURES.iter().map(|f| f.name).collect();
    assert_eq!(figures, names, "FIGURES must list builtin::all() in order");
}

#[test]
fn builtin_scenes_match_their_goldens() {
    let update = std::env::var("ASHLAR_UPDATE_GOLDENS").is_ok_and(|v| v == "1");
    let mut failures = Vec::new();
    common::gpu(|r| {
        for builtin in builtin::all() {
            let image = render(r, &builtin.scene().expect("built-in scene parses"));
            let path = golden_path(builtin.name);
            if update {
                std::fs::create_dir_all(path.parent().expect("golden dir")).expect("golden dir");
                ashlar::png::save_atomic(&image, &path).expect("write golden");
                continue;
            }
            let golden = golden(builtin.name);
            assert_eq!(golden.dimensions(), image.dimensions(), "{}", builtin.name);
            let tolerance = figure(builtin.name).tolerance;
            let measured = distance(&golden, &image, CHANNEL_TOLERANCE);
            if !tolerance.accepts(measured) {
                failures.push(format!(
                    "{}: {measured} from {} (allowed: {tolerance}); this render: {}, where: {}",
                    builtin.name,
                    path.display(),
                    save_for_inspection(&image, "goldens", builtin.name),
                    save_for_inspection(
                        &difference_picture(&golden, &image, CHANNEL_TOLERANCE),
                        "goldens",
                        &format!("{}-difference", builtin.name)
                    )
                ));
            }
        }
    });
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// The picture of one wrong variant of `figure`, given today's render of it.
pub fn render_wrong(r: &mut Renderer, figure: &Figure, wrong: &Wrong) -> (String, RgbaImage) {
    let mut scene = builtin_scene(figure.name);
    match wrong {
        Wrong::State(label, change) => {
            for object in &mut scene.objects {
                change(&mut object.state);
            }
            (label.to_string(), render(r, &scene))
        }
        Wrong::Scene(label, change) => {
            change(&mut scene);
            (label.to_string(), render(r, &scene))
        }
        Wrong::Figure(other) => (format!("as {other}"), render(r, &builtin_scene(other))),
    }
}

/// The tolerance the rule of this file derives from the distance of today's render (0 on the
/// machine that made the goldens) and those of a figure's wrong variants: outside the edge
/// band halfway from today's count to the smallest larger count of any variant; then in all
/// halfway from today's count to the smallest larger count among the variants that first
/// limit does not reject (the 1-px shifts are always among them); rounded down, the first
/// no larger than the second. Halfway leaves a driver that rasterizes edges differently as
/// much room again before a wrong picture would pass. `real_gl` uses the same rule.
pub fn derived_tolerance(today: Distance, wrong: &[Distance]) -> Tolerance {
    let halfway = |from: usize, to: usize| from + (to - from) / 2;
    let outside_edge_band = wrong
        .iter()
        .map(|d| d.outside_edge_band)
        .filter(|&n| n > today.outside_edge_band)
        .min()
        .map_or(today.outside_edge_band, |n| {
            halfway(today.outside_edge_band, n)
        });
    let differing = wrong
        .iter()
        .filter(|d| d.outside_edge_band <= outside_edge_band)
        .map(|d| d.differing)
        .filter(|&n| n > today.differing)
        .min()
        .map_or(outside_edge_band.max(today.differing), |n| {
            halfway(today.differing, n)
        });
    Tolerance {
        differing,
        outside_edge_band: outside_edge_band.min(differing),
    }
}

#[test]
fn wrong_variants_exceed_their_figures_tolerance() {
    if std::env::var("ASHLAR_UPDATE_GOLDENS").is_ok_and(|v| v == "1") {
        return;
    }
    let mut failures = Vec::new();
    common::gpu(|r| {
        println!("figure | tolerance | today | wrong variants (distance from the golden)");
        for figure in FIGURES {
            let golden = golden(figure.name);
            let today = render(r, &builtin_scene(figure.name));
            let mut variants: Vec<(String, RgbaImage)> = figure
                .wrong
                .iter()
                .map(|wrong| render_wrong(r, figure, wrong))
                .collect();
            variants.extend(
                SHIFTS
                    .iter()
                    .map(|&(label, dx, dy)| (label.to_owned(), shifted(&today, dx, dy))),
            );
            let today_distance = distance(&golden, &today, CHANNEL_TOLERANCE);
            let mut row = format!("{} | {} | {today_distance}", figure.name, figure.tolerance);
            let mut measured_wrong = Vec::new();
            for (label, image) in &variants {
                let measured = distance(&golden, image, CHANNEL_TOLERANCE);
                measured_wrong.push(measured);
                row.push_str(&format!(
                    " | {label}: {}/{}",
                    measured.differing, measured.outside_edge_band
                ));
                if figure.tolerance.accepts(measured) {
                    failures.push(format!(
                        "{} {label}: {measured} is within the tolerance ({}); picture: {}",
                        figure.name,
                        figure.tolerance,
                        save_for_inspection(
                            image,
                            "wrong-variants",
                            &format!("{}-{label}", figure.name)
                        )
                    ));
                }
            }
            let derived = derived_tolerance(today_distance, &measured_wrong);
            println!(
                "{row} | derived: {}/{}",
                derived.differing, derived.outside_edge_band
            );
        }
    });
    assert!(
        failures.is_empty(),
        "wrong variants accepted:\n{}",
        failures.join("\n")
    );
}
