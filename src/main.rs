//! `ashlar`: headless rendering of scene files and the textbook's figures on Vulkan.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use clap::{Parser, Subcommand};

use ashlar::gpu::{adapter, Instance, Validation};
use ashlar::render::{Renderer, RendererOptions};
use ashlar::scene;

/// Headless Vulkan renderer with OpenGL semantics.
#[derive(Parser, Debug)]
#[command(name = "ashlar", version, about)]
struct Cli {
    /// Device to use: an index from `ashlar info` or part of its name (default: discrete >
    /// integrated > virtual > CPU; ASHLAR_DEVICE sets it too).
    #[arg(long, global = true)]
    device: Option<String>,
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Show the Vulkan devices and what the renderer uses of the selected one.
    Info {
        /// Machine-readable JSON instead of a table.
        #[arg(long)]
        json: bool,
    },
    /// Render a scene file to a PNG.
    Render {
        /// The scene (TOML; see the README's "Scene format").
        scene: PathBuf,
        /// Output PNG. Written only when rendering succeeded.
        #[arg(short, long)]
        output: PathBuf,
        /// Output size WIDTHxHEIGHT, overriding the scene's [output] size.
        #[arg(long, value_parser = parse_size)]
        size: Option<(u32, u32)>,
    },
    /// Cast rays at a mesh: one ray per line of RAYS.csv (`ox,oy,oz,dx,dy,dz`), one result per
    /// line on stdout (`index,hit,t,triangle,u,v`; triangles numbered as in the file).
    Ray {
        /// The mesh (OBJ, PLY, PLY.gz).
        mesh: PathBuf,
        /// The rays.
        #[arg(long)]
        rays: PathBuf,
        /// Acceleration: none (brute force), aabsp (kd-tree), bsp (polygon-aligned BSP).
        #[arg(long, value_enum, default_value = "aabsp")]
        accel: Accel,
    },
    /// Sweep a shape from one point to another against a closed mesh (HitCheckBSP, listing
    /// 7.1) and print whether and where it first touches.
    Sweep {
        /// The closed mesh (OBJ, PLY, PLY.gz).
        mesh: PathBuf,
        /// point, sphere:R or cylinder:R,H (vertical, bottom centred on the path).
        #[arg(long, value_parser = parse_shape)]
        shape: ashlar::collision::Shape,
        /// Start x,y,z.
        #[arg(long, value_parser = parse_point)]
        from: glam::Vec3,
        /// End x,y,z.
        #[arg(long, value_parser = parse_point)]
        to: glam::Vec3,
    },
    /// Polygon techniques on a mesh file (OBJ, PLY, PLY.gz).
    Mesh {
        #[command(subcommand)]
        action: MeshAction,
    },
    /// Render the view-dependent LOD terrain of a heightfield PNG and print its triangle count.
    Terrain {
        /// 16- or 8-bit greyscale PNG of heights.
        dem: PathBuf,
        /// Camera position x,y,z in world units (x, z across the grid, y up); it looks at the
        /// grid's centre.
        #[arg(long, value_parser = parse_point)]
        camera: glam::Vec3,
        /// Grid spacing in the heights' units (e.g. 80 for the Jacksboro DEM: metres).
        #[arg(long, default_value_t = 1.0)]
        cell: f32,
        /// Screen-space error threshold in pixels.
        #[arg(long, default_value_t = 4.0)]
        threshold: f32,
        /// Vertical field of view in degrees.
        #[arg(long, default_value_t = 60.0)]
        fov: f32,
        /// Output size WIDTHxHEIGHT.
        #[arg(long, value_parser = parse_size, default_value = "640x480")]
        size: (u32, u32),
        /// Output PNG.
        #[arg(short, long)]
        output: PathBuf,
    },
    /// Run every data path (immediate, vertex arrays, VBOs, display lists) over the same
    /// scene and report frame, recording, submit and GPU times; or the same scene lit, or the
    /// multi-pass techniques (see README "Benchmarks").
    Bench(Box<BenchArgs>),
    /// Render the built-in scenes (the textbook's figures) into a directory.
    Demo {
        /// Output directory (created if missing).
        #[arg(long, default_value = "out")]
        out: PathBuf,
    },
}

/// `ashlar bench`'s arguments: the suite and every suite's flags (a flag given to a suite it
/// does not belong to is a usage error).
#[derive(clap::Args, Debug)]
struct BenchArgs {
    /// What to measure: `data-paths` (the default; every option below but `--sizes`,
    /// `--layers` and `--lights` applies), `lighting` (the torus grid unlit, then lit with
    /// `--lights` lights per vertex and per fragment, as ratios to the unlit frame; takes the
    /// data-path options and `--lights`, strategies default to vbo-static; writes
    /// lighting.json, lighting.csv, lighting.png) or `techniques` (mirror, shadow,
    /// transparency and depth-peeling cost per frame at `--sizes`; takes `--frames`,
    /// `--warmup`, `--layers`, `--out`; writes techniques.json).
    #[arg(value_enum, default_value = "data-paths")]
    suite: BenchSuite,
    /// Square sizes of the techniques suite, comma separated (default 512,1024).
    #[arg(long, value_delimiter = ',')]
    sizes: Option<Vec<u32>>,
    /// Fixed layer counts of the techniques suite's depth-peeling cells (default 1,2,4,8).
    #[arg(long, value_delimiter = ',')]
    layers: Option<Vec<u32>>,
    /// Enabled light counts of the lighting suite's lit frames, comma separated, each 0..=8
    /// (default 0,1,2,4,8; 0 is GL_LIGHTING on with no light: emission + global ambient).
    #[arg(long, value_delimiter = ',')]
    lights: Option<Vec<usize>>,
    /// A short sweep that finishes in under a minute on a 2-core CPU.
    #[arg(long)]
    quick: bool,
    /// Object (torus) counts, comma separated (default 1,100,1000,10000; quick 1,100,1000;
    /// lighting 1,100,1000, quick 1,100).
    #[arg(long, value_delimiter = ',')]
    objects: Option<Vec<usize>>,
    /// Tube segments per torus.
    #[arg(long)]
    sides: Option<usize>,
    /// Ring segments per torus (one quad strip each).
    #[arg(long)]
    rings: Option<usize>,
    /// Measured frames per cell.
    #[arg(long)]
    frames: Option<usize>,
    /// Warm-up frames per cell.
    #[arg(long)]
    warmup: Option<usize>,
    /// Strategies, comma separated (default all; lighting: vbo-static; in data-paths the first
    /// is the ratio baseline, in lighting each strategy's unlit frame is its own).
    #[arg(long, value_delimiter = ',', value_enum)]
    strategies: Option<Vec<ashlar::bench::Strategy>>,
    /// Target size WIDTHxHEIGHT.
    #[arg(long, value_parser = parse_size)]
    size: Option<(u32, u32)>,
    /// Directory for the suite's files (bench.json, bench.csv and bench.png for data-paths;
    /// created if missing).
    #[arg(long, default_value = "out/bench")]
    out: PathBuf,
    /// Frames in flight, comma separated to sweep (1..=8): the CPU records frame N+1
    /// while up to N−1 earlier ones render.
    #[arg(long, value_delimiter = ',', default_value = "1",
          value_parser = clap::value_parser!(u8).range(1..=8))]
    frames_in_flight: Vec<u8>,
    /// How completed command buffers are recycled, comma separated to sweep.
    #[arg(
        long,
        value_delimiter = ',',
        value_enum,
        default_value = "reset-buffer"
    )]
    recycle: Vec<ashlar::gpu::CommandRecycle>,
    /// Recording threads, comma separated to sweep: 0 records inline into the frame's
    /// primary; T >= 1 records the VBO strategies' draws on T threads into secondaries
    /// (other strategies are skipped for T >= 1).
    #[arg(long, value_delimiter = ',', default_value = "0",
          value_parser = clap::value_parser!(u8).range(0..=64))]
    threads: Vec<u8>,
    /// One render pass and queue submission per object instead of one per frame
    /// (recording time then includes the submissions).
    #[arg(long)]
    submit_per_object: bool,
    /// No progress bar.
    #[arg(long)]
    no_progress: bool,
}

impl BenchArgs {
    /// The flags of the torus-grid suites (data-paths, lighting) and whether each was given.
    fn grid_flags(&self) -> [(&'static str, bool); 11] {
        [
            ("--objects", self.objects.is_some()),
            ("--strategies", self.strategies.is_some()),
            ("--sides", self.sides.is_some()),
            ("--rings", self.rings.is_some()),
            ("--size", self.size.is_some()),
            ("--quick", self.quick),
            ("--frames-in-flight", self.frames_in_flight != [1]),
            (
                "--recycle",
                self.recycle != [ashlar::gpu::CommandRecycle::ResetBuffer],
            ),
            ("--threads", self.threads != [0]),
            ("--submit-per-object", self.submit_per_object),
            ("--no-progress", self.no_progress),
        ]
    }

    /// The techniques suite's flags and whether each was given.
    fn technique_flags(&self) -> [(&'static str, bool); 2] {
        [
            ("--sizes", self.sizes.is_some()),
            ("--layers", self.layers.is_some()),
        ]
    }

    /// Exits with a usage error when a flag of `flags`, which belong to `suites`, was given.
    fn refuse(&self, flags: &[(&'static str, bool)], suites: &[&str]) {
        if let Some((flag, _)) = flags.iter().find(|(_, given)| *given) {
            wrong_suite(flag, suites)
        }
    }

    /// The torus-grid options: `base` (the suite's defaults, or its quick ones with
    /// `--quick`) with every given flag applied.
    fn grid_options(
        &self,
        full: ashlar::bench::BenchOptions,
        quick: ashlar::bench::BenchOptions,
    ) -> ashlar::bench::BenchOptions {
        let mut options = if self.quick { quick } else { full };
        if let Some(objects) = &self.objects {
            options.objects = objects.clone();
        }
        options.sides = self.sides.unwrap_or(options.sides);
        options.rings = self.rings.unwrap_or(options.rings);
        options.frames = self.frames.unwrap_or(options.frames);
        options.warmup = self.warmup.unwrap_or(options.warmup);
        if let Some(strategies) = &self.strategies {
            options.strategies = strategies.clone();
        }
        if let Some((w, h)) = self.size {
            options.width = w;
            options.height = h;
        }
        options.frames_in_flight = self
            .frames_in_flight
            .iter()
            .map(|&f| usize::from(f))
            .collect();
        options.recycle = self.recycle.clone();
        options.threads = self.threads.iter().map(|&t| usize::from(t)).collect();
        options.submit_per_object = self.submit_per_object;
        options.progress =
            !self.no_progress && std::io::IsTerminal::is_terminal(&std::io::stderr());
        options
    }
}

/// `ashlar bench SUITE`: refuses another suite's flags, then runs the suite.
fn bench_command(device: &Option<String>, args: &BenchArgs) -> ashlar::Result<()> {
    let lights_flag = [("--lights", args.lights.is_some())];
    match args.suite {
        BenchSuite::Techniques => {
            args.refuse(&args.grid_flags(), &["data-paths", "lighting"]);
            args.refuse(&lights_flag, &["lighting"]);
            let mut options = ashlar::bench::techniques::TechniqueBenchOptions::default();
            options.sizes = args.sizes.clone().unwrap_or(options.sizes);
            options.layers = args.layers.clone().unwrap_or(options.layers);
            options.frames = args.frames.unwrap_or(options.frames);
            options.warmup = args.warmup.unwrap_or(options.warmup);
            bench_techniques(device, &options, &args.out)
        }
        BenchSuite::DataPaths => {
            args.refuse(&args.technique_flags(), &["techniques"]);
            args.refuse(&lights_flag, &["lighting"]);
            let options = args.grid_options(
                ashlar::bench::BenchOptions::full(),
                ashlar::bench::BenchOptions::quick(),
            );
            bench(device, &options, &args.out)
        }
        BenchSuite::Lighting => {
            args.refuse(&args.technique_flags(), &["techniques"]);
            let (full, quick) = (
                ashlar::bench::lighting::LightingBenchOptions::full(),
                ashlar::bench::lighting::LightingBenchOptions::quick(),
            );
            let options = ashlar::bench::lighting::LightingBenchOptions {
                lights: args.lights.clone().unwrap_or(full.lights),
                grid: args.grid_options(full.grid, quick.grid),
            };
            bench_lighting(device, &options, &args.out)
        }
    }
}

/// A bench flag given to a suite it does not belong to: a usage error (exit status 2).
/// `suites` names the suites it belongs to.
fn wrong_suite(flag: &str, suites: &[&str]) -> ! {
    use clap::CommandFactory;
    let commands: Vec<String> = suites
        .iter()
        .map(|s| format!("`ashlar bench {s}`"))
        .collect();
    Cli::command()
        .error(
            clap::error::ErrorKind::ArgumentConflict,
            format!(
                "{flag} belongs to the {} suite ({})",
                suites.join(" or "),
                commands.join(", ")
            ),
        )
        .exit()
}

/// The benchmark suites of `ashlar bench`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
enum BenchSuite {
    /// Every GL data path over the torus grid.
    DataPaths,
    /// The torus grid lit (0..8 lights, per vertex and per fragment) against it unlit.
    Lighting,
    /// The multi-pass techniques against plain frames.
    Techniques,
}

fn parse_size(text: &str) -> Result<(u32, u32), String> {
    let (w, h) = text
        .split_once(['x', 'X'])
        .ok_or_else(|| format!("expected WIDTHxHEIGHT such as 640x480, got {text:?}"))?;
    let parse = |s: &str, what: &str| -> Result<u32, String> {
        let n: u32 = s
            .trim()
            .parse()
            .map_err(|_| format!("{what} {s:?} is not a whole number"))?;
        if n == 0 || i64::from(n) > scene::load::MAX_SIZE {
            return Err(format!(
                "{what} must be 1..={}, got {n}",
                scene::load::MAX_SIZE
            ));
        }
        Ok(n)
    };
    Ok((parse(w, "width")?, parse(h, "height")?))
}

fn renderer(device: &Option<String>) -> ashlar::Result<Renderer> {
    Ok(Renderer::new(&RendererOptions {
        device: device.clone(),
        ..RendererOptions::default()
    })?)
}

fn info(device: &Option<String>, json: bool) -> ashlar::Result<()> {
    let instance = Instance::new(Validation::Off)?;
    let adapters = adapter::enumerate(&instance)?;
    let selected = adapter::select(&instance, device.as_deref())?;
    if json {
        let value = serde_json::json!({
            "selected": selected.info.index,
            "gl_max_lights": ashlar::render::shading::MAX_LIGHTS,
            "gl_max_clip_planes": ashlar::render::raster::MAX_CLIP_PLANES,
            "gl_max_texture_units": ashlar::gpu::vertex::MAX_TEXTURE_UNITS,
            "devices": adapters.iter().map(|a| &a.info).collect::<Vec<_>>(),
        });
        println!(
            "{}",
            serde_json::to_string_pretty(&value).unwrap_or_default()
        );
        return Ok(());
    }
    println!("Vulkan devices:");
    for a in &adapters {
        let mark = if a.info.index == selected.info.index {
            "*"
        } else {
            " "
        };
        println!(
            "  {mark} {}: {} ({:?}, Vulkan {})",
            a.info.index, a.info.name, a.info.kind, a.info.api_version
        );
    }
    let i = &selected.info;
    let f = &i.features;
    let l = &i.limits;
    let rows: Vec<(&str, String)> = vec![
        ("device", i.name.clone()),
        ("type", format!("{:?}", i.kind)),
        ("API version", i.api_version.clone()),
        (
            "driver",
            format!("{} {}", i.driver_name, i.driver_info)
                .trim()
                .to_owned(),
        ),
        ("driver version (raw)", i.driver_version.to_string()),
        (
            "vendor / device id",
            format!("{:#06x} / {:#06x}", i.vendor_id, i.device_id),
        ),
        ("graphics queue family", i.queue_family.to_string()),
        ("depth/stencil format", i.depth_stencil_format.clone()),
        (
            "maxImageDimension1D/2D/3D (texture sizes)",
            format!(
                "{} / {} / {}",
                l.max_image_dimension_1d, l.max_image_dimension_2d, l.max_image_dimension_3d
            ),
        ),
        (
            "samplerAnisotropy (GL_TEXTURE_MAX_ANISOTROPY)",
            if f.sampler_anisotropy {
                format!("yes, up to {}", l.max_sampler_anisotropy)
            } else {
                "no (only 1)".into()
            },
        ),
        (
            "customBorderColors (GL_TEXTURE_BORDER_COLOR)",
            if f.custom_border_colors {
                "yes, any colour".into()
            } else {
                "no: only (0,0,0,0), (0,0,0,1), (1,1,1,1); others are errors".to_string()
            },
        ),
        (
            "borderColorSwizzleFromImage (compact L/LA textures)",
            if f.border_color_swizzle {
                "yes: R8 / R8G8 with a swizzle".into()
            } else {
                "no: luminance stored as RGBA8".to_string()
            },
        ),
        (
            "GL_MAX_TEXTURE_UNITS",
            ashlar::gpu::vertex::MAX_TEXTURE_UNITS.to_string(),
        ),
        (
            "maxFramebufferWidth/Height",
            format!("{} x {}", l.max_framebuffer_width, l.max_framebuffer_height),
        ),
        (
            "lineWidthRange (granularity)",
            format!("{:?} ({})", l.line_width_range, l.line_width_granularity),
        ),
        (
            "pointSizeRange (granularity)",
            format!("{:?} ({})", l.point_size_range, l.point_size_granularity),
        ),
        ("strictLines", l.strict_lines.to_string()),
        (
            "maxPushConstantsSize",
            l.max_push_constants_size.to_string(),
        ),
        (
            "maxDrawIndirectCount",
            l.max_draw_indirect_count.to_string(),
        ),
        ("timestampPeriod (ns)", l.timestamp_period.to_string()),
        (
            "GL_MAX_LIGHTS",
            ashlar::render::shading::MAX_LIGHTS.to_string(),
        ),
        (
            "GL_MAX_CLIP_PLANES (maxClipDistances)",
            format!(
                "{} ({}; fewer than 6: tested per fragment)",
                ashlar::render::raster::MAX_CLIP_PLANES,
                l.max_clip_distances
            ),
        ),
        (
            "minUniformBufferOffsetAlignment",
            l.min_uniform_buffer_offset_alignment.to_string(),
        ),
        ("wideLines (glLineWidth > 1)", f.wide_lines.to_string()),
        ("largePoints (glPointSize > 1)", f.large_points.to_string()),
        (
            "fillModeNonSolid (glPolygonMode)",
            f.fill_mode_non_solid.to_string(),
        ),
        (
            "geometryShader (per-face polygon modes)",
            f.geometry_shader.to_string(),
        ),
        (
            "provokingVertexLast (GL flat shading)",
            f.provoking_vertex_last.to_string(),
        ),
        ("indexTypeUint8", f.index_type_uint8.to_string()),
        (
            "stippledRectangularLines (glLineStipple)",
            f.stippled_rectangular_lines.to_string(),
        ),
        ("multiDrawIndirect", f.multi_draw_indirect.to_string()),
        (
            "pipelineStatisticsQuery",
            f.pipeline_statistics_query.to_string(),
        ),
        ("timestamps", f.timestamps.to_string()),
    ];
    let width = rows.iter().map(|(k, _)| k.len()).max().unwrap_or(0);
    println!("\nSelected device:");
    for (key, value) in rows {
        println!("  {key:<width$}  {value}");
    }
    Ok(())
}

fn render(
    device: &Option<String>,
    scene_path: &Path,
    output: &Path,
    size: Option<(u32, u32)>,
) -> ashlar::Result<()> {
    let mut scene = scene::load(scene_path)?;
    if let Some((w, h)) = size {
        scene.width = w;
        scene.height = h;
    }
    let mut renderer = renderer(device)?;
    let image = scene.render(&mut renderer)?;
    ashlar::png::save_atomic(&image, output)?;
    println!("{} ({}x{})", output.display(), scene.width, scene.height);
    Ok(())
}

fn io_error(path: &Path, e: std::io::Error) -> ashlar::Error {
    ashlar::Error::Output {
        path: path.to_path_buf(),
        message: e.to_string(),
    }
}

/// The renderer of a benchmark: benchmarks measure the renderer, not the validation layer
/// (ASHLAR_VALIDATION=1 still turns it on). Creates `out` first.
fn bench_renderer(device: &Option<String>, out: &Path) -> ashlar::Result<Renderer> {
    std::fs::create_dir_all(out).map_err(|e| io_error(out, e))?;
    Ok(Renderer::new(&RendererOptions {
        device: device.clone(),
        validation: Validation::Off,
        ..RendererOptions::default()
    })?)
}

/// Writes a report as pretty JSON to `path`, atomically (a failed run never leaves a
/// half-written report behind).
fn write_json(path: &Path, report: &impl serde::Serialize) -> ashlar::Result<()> {
    let text = serde_json::to_string_pretty(report).map_err(|e| ashlar::Error::Output {
        path: path.to_path_buf(),
        message: e.to_string(),
    })?;
    ashlar::png::write_atomic(path, text.as_bytes())
}

/// Writes `name`.json, `name`.csv and the plot `name`.png into `out`, each atomically, and
/// says so; a plot that fails is a warning (the JSON and CSV hold every figure).
fn write_report(
    out: &Path,
    name: &str,
    report: &impl serde::Serialize,
    csv: &str,
    plot: impl FnOnce(&Path) -> Result<(), String>,
) -> ashlar::Result<()> {
    let json = out.join(format!("{name}.json"));
    write_json(&json, report)?;
    let csv_path = out.join(format!("{name}.csv"));
    ashlar::png::write_atomic(&csv_path, csv.as_bytes())?;
    let png = out.join(format!("{name}.png"));
    match plot(&png) {
        Ok(()) => println!(
            "wrote {}, {}, {}",
            json.display(),
            csv_path.display(),
            png.display()
        ),
        Err(message) => {
            println!("wrote {}, {}", json.display(), csv_path.display());
            eprintln!("warning: no plot ({}): {message}", png.display());
        }
    }
    Ok(())
}

fn bench_techniques(
    device: &Option<String>,
    options: &ashlar::bench::techniques::TechniqueBenchOptions,
    out: &Path,
) -> ashlar::Result<()> {
    let mut renderer = bench_renderer(device, out)?;
    let report = ashlar::bench::techniques::run(&mut renderer, options)?;
    print!("{}", ashlar::bench::techniques::table(&report));
    let json = out.join("techniques.json");
    write_json(&json, &report)?;
    println!("wrote {}", json.display());
    Ok(())
}

fn bench(
    device: &Option<String>,
    options: &ashlar::bench::BenchOptions,
    out: &Path,
) -> ashlar::Result<()> {
    if options.objects.is_empty() || options.strategies.is_empty() {
        return Err(ashlar::Error::Output {
            path: out.to_path_buf(),
            message: "nothing to run: give at least one object count and one strategy".into(),
        });
    }
    let mut renderer = bench_renderer(device, out)?;
    let report = ashlar::bench::run(&mut renderer, options)?;
    print!("{}", ashlar::bench::table(&report));
    write_report(out, "bench", &report, &ashlar::bench::csv(&report), |png| {
        ashlar::bench::plot::write(&report, png)
    })?;
    if report.cells.iter().any(|c| !c.identical) {
        eprintln!(
            "warning: some strategies rendered a different image than vbo_static (column 'same')"
        );
    }
    Ok(())
}

fn bench_lighting(
    device: &Option<String>,
    options: &ashlar::bench::lighting::LightingBenchOptions,
    out: &Path,
) -> ashlar::Result<()> {
    use ashlar::bench::lighting;
    let mut renderer = bench_renderer(device, out)?;
    let report = lighting::run(&mut renderer, options)?;
    print!("{}", lighting::table(&report));
    write_report(out, "lighting", &report, &lighting::csv(&report), |png| {
        ashlar::bench::plot::write_lighting(&report, png)
    })?;
    if report.cells.iter().any(|c| !c.identical) {
        eprintln!(
            "warning: some strategies rendered a different lit image than the first (column 'same')"
        );
    }
    Ok(())
}

fn demo(device: &Option<String>, out: &Path) -> ashlar::Result<()> {
    std::fs::create_dir_all(out).map_err(|e| ashlar::Error::Output {
        path: out.to_path_buf(),
        message: format!("cannot create the directory: {e}"),
    })?;
    let mut renderer = renderer(device)?;
    println!("rendering on {}", renderer.device().info().name);
    for builtin in scene::builtin::all() {
        let scene = builtin.scene()?;
        let image = scene.render(&mut renderer)?;
        let png = out.join(format!("{}.png", builtin.name));
        ashlar::png::save_atomic(&image, &png)?;
        let toml = out.join(format!("{}.toml", builtin.name));
        std::fs::write(&toml, &builtin.toml).map_err(|e| ashlar::Error::Output {
            path: toml.clone(),
            message: e.to_string(),
        })?;
        println!("  {}  {}", png.display(), builtin.description);
    }
    Ok(())
}

/// `ashlar mesh` subcommands.
#[derive(Subcommand, Debug)]
enum MeshAction {
    /// Counts, topology, and ACMR/ATVR (FIFO 8, 16, 32) in file order and after reordering.
    Stats {
        /// The mesh.
        file: PathBuf,
    },
    /// Triangle strips (SGI stripifier with swaps); `-o x.txt` writes one strip per line as
    /// 0-based vertex indices of the input.
    Strip {
        /// The mesh.
        file: PathBuf,
        /// Strip list output.
        #[arg(short, long)]
        output: Option<PathBuf>,
    },
    /// Reorder triangles for the vertex cache (Forsyth); vertex numbering is kept, only the
    /// triangle order changes. `-o x.obj|x.ply`.
    Optimize {
        /// The mesh.
        file: PathBuf,
        /// Output mesh.
        #[arg(short, long)]
        output: Option<PathBuf>,
    },
    /// Quadric-error simplification to a fraction of the triangles; the vertex list is kept
    /// (removed vertices stay, unused). `-o x.obj|x.ply`.
    Simplify {
        /// The mesh.
        file: PathBuf,
        /// Fraction of the triangles to keep, in (0, 1].
        #[arg(long, default_value_t = 0.5)]
        ratio: f64,
        /// Output mesh.
        #[arg(short, long)]
        output: Option<PathBuf>,
    },
}

fn acmr_line(triangles: &[[u32; 3]]) -> String {
    use ashlar::mesh::cache::{simulate, CachePolicy};
    let indices: Vec<u32> = triangles.iter().flatten().copied().collect();
    [8, 16, 32]
        .iter()
        .map(|&size| {
            let s = simulate(&indices, size, CachePolicy::Fifo);
            format!("FIFO {size}: ACMR {:.3} ATVR {:.3}", s.acmr(), s.atvr())
        })
        .collect::<Vec<_>>()
        .join(", ")
}

fn mesh_command(action: &MeshAction) -> ashlar::Result<()> {
    use ashlar::mesh::{cache, load, save, simplify, strip, LoadOptions};
    let file = match action {
        MeshAction::Stats { file }
        | MeshAction::Strip { file, .. }
        | MeshAction::Optimize { file, .. }
        | MeshAction::Simplify { file, .. } => file,
    };
    let loaded = load(file, &LoadOptions::default())?;
    let mesh = loaded.mesh;
    match action {
        MeshAction::Stats { .. } => {
            println!(
                "{}: {} vertices, {} triangles",
                file.display(),
                mesh.positions.len(),
                mesh.triangles.len()
            );
            println!("topology: {}", mesh.topology());
            println!("file order:   {}", acmr_line(&mesh.triangles));
            println!(
                "Forsyth order: {}",
                acmr_line(&cache::forsyth_order(&mesh.triangles))
            );
        }
        MeshAction::Strip { output, .. } => {
            let strips = strip::stripify(&mesh.triangles, &strip::StripOptions::default());
            let lengths = strips.lengths();
            let indices: usize = strips.strips.iter().map(Vec::len).sum();
            println!(
                "{} strips, {indices} indices ({} with primitive restart), mean {:.1} triangles per strip, longest {}",
                strips.strips.len(),
                strips.restart_indices().len(),
                lengths.iter().sum::<usize>() as f64 / lengths.len().max(1) as f64,
                lengths.iter().max().unwrap_or(&0)
            );
            if let Some(out) = output {
                let text: String = strips
                    .strips
                    .iter()
                    .map(|s| {
                        s.iter()
                            .map(|i| i.to_string())
                            .collect::<Vec<_>>()
                            .join(" ")
                            + "\n"
                    })
                    .collect();
                ashlar::png::write_atomic(out, text.as_bytes())?;
            }
        }
        MeshAction::Optimize { output, .. } => {
            let ordered = cache::forsyth_order(&mesh.triangles);
            println!("before: {}", acmr_line(&mesh.triangles));
            println!("after:  {}", acmr_line(&ordered));
            if let Some(out) = output {
                let result = ashlar::mesh::TriMesh {
                    triangles: ordered,
                    ..mesh
                };
                save::save(&result, out)?;
            }
        }
        MeshAction::Simplify { ratio, output, .. } => {
            if !(*ratio > 0.0 && *ratio <= 1.0) {
                return Err(ashlar::Error::Input {
                    path: file.clone(),
                    line: None,
                    message: format!("--ratio must be in (0, 1], got {ratio}"),
                });
            }
            let target = ((mesh.triangles.len() as f64 * ratio).round() as usize).max(1);
            let mut progressive = simplify::simplify(
                &mesh,
                &simplify::SimplifyOptions {
                    target_triangles: Some(target),
                    ..Default::default()
                },
            )?;
            let level = progressive.level_for_triangles(target);
            progressive.set_level(level);
            let result = progressive.mesh();
            let diagonal = mesh
                .bounds()
                .map_or(1.0, |(lo, hi)| f64::from((hi - lo).length()));
            let hausdorff = simplify::hausdorff_distance(&mesh, &result);
            println!(
                "{} -> {} triangles ({} collapses), largest quadric error {:.3e}, Hausdorff distance {:.3e} ({:.3} % of the diagonal)",
                mesh.triangles.len(),
                result.triangles.len(),
                level,
                progressive.error_at(level),
                hausdorff,
                hausdorff / diagonal * 100.0
            );
            if let Some(out) = output {
                save::save(&result, out)?;
            }
        }
    }
    Ok(())
}

/// How `ashlar terrain` looks at the heightfield.
struct TerrainView {
    camera: glam::Vec3,
    cell: f32,
    threshold: f32,
    fov: f32,
    size: (u32, u32),
}

fn terrain(
    device: &Option<String>,
    dem: &Path,
    view: TerrainView,
    output: &Path,
) -> ashlar::Result<()> {
    use ashlar::mesh::terrain::{Bintree, Heightfield, TerrainCamera};
    let TerrainView {
        camera,
        cell,
        threshold,
        fov,
        size,
    } = view;
    if !(cell.is_finite()
        && cell > 0.0
        && threshold.is_finite()
        && threshold > 0.0
        && fov > 0.0
        && fov < 180.0)
    {
        return Err(ashlar::Error::Input {
            path: dem.to_owned(),
            line: None,
            message: format!("expected --cell > 0, --threshold > 0 and 0 < --fov < 180, got {cell}, {threshold}, {fov}"),
        });
    }
    let field = Heightfield::from_png(dem, glam::Vec2::splat(cell))?;
    let (width, depth) = (field.width as f32 * cell, field.height as f32 * cell);
    let tree = Bintree::new(field, 16).map_err(|e| ashlar::Error::Input {
        path: dem.to_owned(),
        line: None,
        message: e.to_string(),
    })?;
    let lod = tree.refine(
        &TerrainCamera {
            position: camera,
            fov_y: fov.to_radians(),
            viewport_height: size.1 as f32,
        },
        threshold,
    )?;
    println!(
        "{} triangles, {} vertices",
        lod.mesh.triangles.len(),
        lod.mesh.positions.len()
    );
    let (lo, hi) = lod
        .mesh
        .bounds()
        .unwrap_or((glam::Vec3::ZERO, glam::Vec3::ONE));
    let span = (hi.y - lo.y).max(1e-6);
    let vertices: Vec<ashlar::gpu::Vertex> = lod
        .mesh
        .positions
        .iter()
        .map(|p| {
            let h = (p.y - lo.y) / span;
            ashlar::gpu::Vertex::new(
                p.to_array(),
                [0.2 + 0.6 * h, 0.5 + 0.3 * h, 0.2 + 0.5 * h, 1.0],
            )
        })
        .collect();
    let indices: Vec<u32> = lod.mesh.triangles.iter().flatten().copied().collect();
    let mut renderer = ashlar::render::Renderer::new(&ashlar::render::RendererOptions {
        device: device.clone(),
        ..Default::default()
    })?;
    let target = renderer.create_target(size.0, size.1)?;
    let center = glam::Vec3::new(width / 2.0, (lo.y + hi.y) / 2.0, depth / 2.0);
    let state = ashlar::render::RasterState {
        depth_test: true,
        polygon_mode: ashlar::render::FacePolygonModes::both(ashlar::gpu::state::PolygonMode::Fill),
        ..Default::default()
    };
    {
        let mut pass = renderer.begin_pass(
            &target,
            &ashlar::render::Clear {
                color: Some([0.6, 0.75, 0.95, 1.0]),
                ..Default::default()
            },
        )?;
        let far = (camera - center).length() + width.max(depth) * 2.0;
        pass.draw_elements(
            &ashlar::render::Draw {
                primitive: ashlar::geometry::Primitive::Triangles,
                vertices: &vertices,
                edge_flags: None,
                modelview: ashlar::math::look_at(camera, center, glam::Vec3::Y),
                projection: ashlar::math::perspective(fov, size.0 as f32 / size.1 as f32, 1.0, far),
                state: &state,
            },
            ashlar::render::Elements::U32(&indices),
        )?;
        pass.end()?;
    }
    let image = renderer.read_color(&target)?;
    ashlar::png::save_atomic(&image, output)
}

/// Ray acceleration structures.
#[derive(Clone, Copy, Debug, clap::ValueEnum)]
enum Accel {
    /// Every triangle.
    None,
    /// Axis-aligned BSP (kd-tree).
    Aabsp,
    /// Polygon-aligned BSP.
    Bsp,
}

fn parse_point(text: &str) -> Result<glam::Vec3, String> {
    let values: Result<Vec<f32>, _> = text.split(',').map(|v| v.trim().parse::<f32>()).collect();
    match values {
        Ok(v) if v.len() == 3 && v.iter().all(|x| x.is_finite()) => {
            Ok(glam::Vec3::new(v[0], v[1], v[2]))
        }
        _ => Err(format!(
            "expected x,y,z (three finite numbers), got {text:?}"
        )),
    }
}

fn parse_shape(text: &str) -> Result<ashlar::collision::Shape, String> {
    use ashlar::collision::Shape;
    let numbers = |s: &str| -> Result<Vec<f32>, String> {
        s.split(',')
            .map(|v| v.trim().parse::<f32>().map_err(|e| format!("{v:?}: {e}")))
            .collect()
    };
    let shape = match text.split_once(':') {
        None if text == "point" => Shape::Point,
        Some(("sphere", r)) => match numbers(r)?.as_slice() {
            [radius] => Shape::Sphere { radius: *radius },
            _ => return Err(format!("expected sphere:R, got {text:?}")),
        },
        Some(("cylinder", rh)) => match numbers(rh)?.as_slice() {
            [radius, height] => Shape::Cylinder {
                radius: *radius,
                height: *height,
            },
            _ => return Err(format!("expected cylinder:R,H, got {text:?}")),
        },
        _ => {
            return Err(format!(
                "expected point, sphere:R or cylinder:R,H, got {text:?}"
            ))
        }
    };
    Ok(shape)
}

fn load_triangles(path: &Path) -> ashlar::Result<ashlar::collision::TriangleMesh> {
    let loaded = ashlar::mesh::load(path, &ashlar::mesh::LoadOptions::default())?;
    ashlar::collision::TriangleMesh::new(loaded.mesh.positions, loaded.mesh.triangles).map_err(
        |e| ashlar::Error::Input {
            path: path.to_owned(),
            line: None,
            message: e.to_string(),
        },
    )
}

/// Every triangle, as `--accel none` asks.
struct BruteForce<'m>(&'m ashlar::collision::TriangleMesh);

impl ashlar::collision::RayCast for BruteForce<'_> {
    fn nearest_hit(&self, ray: &ashlar::collision::Ray) -> Option<ashlar::collision::Hit> {
        self.0.nearest_hit_brute_force(ray)
    }

    fn bounds(&self) -> Option<ashlar::collision::Aabb> {
        ashlar::collision::RayCast::bounds(self.0)
    }
}

fn ray(mesh: &Path, rays: &Path, accel: Accel) -> ashlar::Result<()> {
    use ashlar::collision::{BspOptions, KdOptions, KdTree, Ray, RayCast, TriangleBsp};
    use std::io::Write;
    let mesh_data = load_triangles(mesh)?;
    let text = std::fs::read_to_string(rays).map_err(|e| ashlar::Error::Input {
        path: rays.to_owned(),
        line: None,
        message: format!("cannot read: {e}"),
    })?;
    let mut parsed = Vec::new();
    for (i, line) in text.lines().enumerate() {
        let bad = |message: String| ashlar::Error::Input {
            path: rays.to_owned(),
            line: Some(i + 1),
            message,
        };
        let line = line.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let values: Result<Vec<f32>, _> =
            line.split(',').map(|v| v.trim().parse::<f32>()).collect();
        let values = values.map_err(|e| bad(format!("expected numbers ox,oy,oz,dx,dy,dz: {e}")))?;
        let [ox, oy, oz, dx, dy, dz] = values[..] else {
            return Err(bad(format!(
                "expected 6 comma-separated numbers ox,oy,oz,dx,dy,dz, got {}",
                values.len()
            )));
        };
        let ray = Ray::new(glam::Vec3::new(ox, oy, oz), glam::Vec3::new(dx, dy, dz))
            .map_err(|e| bad(e.to_string()))?;
        parsed.push(ray);
    }
    let caster: Box<dyn RayCast + '_> = match accel {
        Accel::None => Box::new(BruteForce(&mesh_data)),
        Accel::Aabsp => Box::new(KdTree::build(&mesh_data, KdOptions::default())),
        Accel::Bsp => Box::new(TriangleBsp::build(&mesh_data, &BspOptions::default())?),
    };
    let stdout = std::io::stdout();
    let mut out = std::io::BufWriter::new(stdout.lock());
    let write_error = |e: std::io::Error| ashlar::Error::Output {
        path: "<stdout>".into(),
        message: e.to_string(),
    };
    writeln!(out, "index,hit,t,triangle,u,v").map_err(write_error)?;
    for (index, ray) in parsed.iter().enumerate() {
        match caster.nearest_hit(ray) {
            Some(h) => writeln!(out, "{index},1,{},{},{},{}", h.t, h.triangle, h.u, h.v),
            None => writeln!(out, "{index},0,,,,"),
        }
        .map_err(write_error)?;
    }
    out.flush().map_err(write_error)
}

fn sweep(
    mesh: &Path,
    shape: &ashlar::collision::Shape,
    from: glam::Vec3,
    to: glam::Vec3,
) -> ashlar::Result<()> {
    use ashlar::collision::{PolygonMesh, SolidBsp, SolidBspOptions};
    let triangles = load_triangles(mesh)?;
    let solid = PolygonMesh::from_triangles(&triangles)
        .and_then(|p| SolidBsp::build(&p, &SolidBspOptions::default()))
        .map_err(|e| ashlar::Error::Input {
            path: mesh.to_owned(),
            line: None,
            message: e.to_string(),
        })?;
    match solid.sweep(shape, from, to)? {
        None => println!("no contact"),
        Some(hit) => {
            let p = hit.point;
            match hit.normal {
                Some(n) => println!(
                    "contact at t = {} (point {}, {}, {}), plane normal {}, {}, {}",
                    hit.t, p.x, p.y, p.z, n.x, n.y, n.z
                ),
                None => println!(
                    "already touching at the start (point {}, {}, {})",
                    p.x, p.y, p.z
                ),
            }
        }
    }
    Ok(())
}

fn main() -> ExitCode {
    env_logger::Builder::from_env(env_logger::Env::default().default_filter_or("warn")).init();
    let cli = Cli::parse();
    let result = match &cli.command {
        Command::Info { json } => info(&cli.device, *json),
        Command::Render {
            scene,
            output,
            size,
        } => render(&cli.device, scene, output, *size),
        Command::Demo { out } => demo(&cli.device, out),
        Command::Ray { mesh, rays, accel } => ray(mesh, rays, *accel),
        Command::Mesh { action } => mesh_command(action),
        Command::Terrain {
            dem,
            camera,
            cell,
            threshold,
            fov,
            size,
            output,
        } => terrain(
            &cli.device,
            dem,
            TerrainView {
                camera: *camera,
                cell: *cell,
                threshold: *threshold,
                fov: *fov,
                size: *size,
            },
            output,
        ),
        Command::Sweep {
            mesh,
            shape,
            from,
            to,
        } => sweep(mesh, shape, *from, *to),
        Command::Bench(args) => bench_command(&cli.device, args),
    };
    let status = match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(error) => {
            eprintln!("error: {error}");
            ExitCode::FAILURE
        }
    };
    validation_status().unwrap_or(status)
}

/// Under `ASHLAR_VALIDATION=1`, exit status 3 when the validation layer reported an error at
/// any time (teardown included) or a device was never destroyed: a run that works only by
/// luck must not look like a success to the tests and scripts that demand validation. Every
/// renderer is gone by the time `main` calls this.
fn validation_status() -> Option<ExitCode> {
    let demanded = std::env::var("ASHLAR_VALIDATION").as_deref() == Ok("1");
    let problems = validation_problems(
        demanded,
        ashlar::gpu::process_validation_errors(),
        ashlar::gpu::live_devices(),
    );
    for problem in &problems {
        eprintln!("error: {problem}");
    }
    (!problems.is_empty()).then(|| ExitCode::from(VALIDATION_EXIT_STATUS))
}

/// The exit status of a run the validation layer (or a leaked device) faults.
const VALIDATION_EXIT_STATUS: u8 = 3;

/// What makes a run fail validation: only when validation was demanded, any error the layer
/// reported and any device still alive at exit.
fn validation_problems(demanded: bool, errors: u64, live_devices: usize) -> Vec<String> {
    let mut problems = Vec::new();
    if !demanded {
        return problems;
    }
    if errors > 0 {
        problems.push(format!(
            "the Vulkan validation layer reported {errors} error(s), logged above"
        ));
    }
    if live_devices > 0 {
        problems.push(format!(
            "{live_devices} Vulkan device(s) were never destroyed (a leaked Arc<Device>)"
        ));
    }
    problems
}

#[cfg(test)]
mod tests {
    use super::validation_problems;

    #[test]
    fn validation_faults_a_run_only_when_demanded() {
        assert!(validation_problems(false, 5, 2).is_empty());
        assert!(validation_problems(true, 0, 0).is_empty());
        let errors = validation_problems(true, 2, 0);
        assert_eq!(errors.len(), 1);
        assert!(errors[0].contains("reported 2 error(s)"), "{errors:?}");
        let leaked = validation_problems(true, 0, 1);
        assert_eq!(leaked.len(), 1);
        assert!(
            leaked[0].contains("1 Vulkan device(s) were never destroyed"),
            "{leaked:?}"
        );
        assert_eq!(validation_problems(true, 1, 1).len(), 2);
    }
}
