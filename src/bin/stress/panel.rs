//! The stress window's control panel (egui, drawn onto the surface after the present pass):
//! light count, shading and culling, tile classes, shadows, tonemap and exposure, debug view and markers, a rolling
//! plot of each pass's GPU time and the frame time, the lights-per-tile statistics, and the
//! heatmap's colour scale.

use std::collections::VecDeque;
use std::str::FromStr;

use anyhow::{anyhow, bail};
use egui::{Color32, Pos2, Rect, Rgba, Sense, Stroke, Vec2};
use tilelight::render::constants::heat_colour;
use tilelight::render::{
    Brdf, Culling, DebugView, Msaa, Pass, PassTimes, RenderOptions, ShadingMode, ShadowStats,
    Shadows, TileClasses, Tonemap,
};
use tilelight::scene::stage::Stage;
use winit::window::Window;

/// A change the panel (or a key, or a test) asks of the window. The window applies every one
/// the same way, whatever asked for it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Action {
    Lights(usize),
    Mode(ShadingMode),
    Culling(Culling),
    Classes(TileClasses),
    Brdf(Brdf),
    Shadows(Shadows),
    Msaa(Msaa),
    Tonemap(Tonemap),
    Exposure(f32),
    View(DebugView),
    Markers(bool),
}

impl FromStr for Action {
    type Err = anyhow::Error;

    /// `lights=1024`, `mode=brute`, `culling=flat`, `classes=off`, `brdf=pbr`, `shadows=64`,
    /// `msaa=4`, `tonemap=reinhard`, `exposure=2`, `view=heatmap`, `markers=false`.
    fn from_str(text: &str) -> anyhow::Result<Self> {
        let (name, value) = text
            .split_once('=')
            .ok_or_else(|| anyhow!("'{text}' is not NAME=VALUE"))?;
        let by_name = |names: &[&'static str]| {
            names
                .iter()
                .position(|n| *n == value)
                .ok_or_else(|| anyhow!("{name} is one of {}, not '{value}'", names.join(", ")))
        };
        Ok(match name {
            "lights" => Self::Lights(value.parse()?),
            "mode" => Self::Mode(ShadingMode::ALL[by_name(&ShadingMode::ALL.map(|m| m.name()))?]),
            "culling" => Self::Culling(value.parse().map_err(|e: String| anyhow!(e))?),
            "classes" => Self::Classes(value.parse().map_err(|e: String| anyhow!(e))?),
            "brdf" => Self::Brdf(value.parse().map_err(|e: String| anyhow!(e))?),
            "shadows" => Self::Shadows(value.parse().map_err(|e: String| anyhow!(e))?),
            "msaa" => Self::Msaa(value.parse().map_err(|e: String| anyhow!(e))?),
            "tonemap" => Self::Tonemap(Tonemap::ALL[by_name(&Tonemap::ALL.map(|t| t.name()))?]),
            "exposure" => Self::Exposure(value.parse()?),
            "view" => Self::View(value.parse().map_err(|e: String| anyhow!(e))?),
            "markers" => Self::Markers(value.parse()?),
            _ => bail!("no panel control is called '{name}'"),
        })
    }
}

/// One frame of the plot: its wall-clock interval and, where timed, its passes.
struct Sample {
    frame_ms: f64,
    times: Option<PassTimes>,
}

/// Frames the plot holds.
const HISTORY: usize = 240;

/// What the panel shows about the renderer, refreshed by the window.
pub struct Readout {
    /// The animated lights, which the slider sets, and every light of the scene.
    pub moving_lights: usize,
    pub total_lights: usize,
    /// Mean and most lights a tile shades, and the tiles of each class, from the latest
    /// statistics read back.
    pub lights_per_tile: Option<(f64, u32)>,
    pub tile_classes: Option<String>,
    pub recoveries: u32,
    /// The renderer's samples a pixel.
    pub msaa: Msaa,
    /// What the last frame's shadows took.
    pub shadows: ShadowStats,
}

/// The panel's shadow choices: none, the marked lights, the most important 16, 64 or 256, all.
const SHADOW_CHOICES: [Shadows; 6] = [
    Shadows::Off,
    Shadows::Marked,
    Shadows::Brightest(16),
    Shadows::Brightest(64),
    Shadows::Brightest(256),
    Shadows::All,
];

/// The panel's tile-class choices: off, or the few-light thresholds the bench sweeps.
const CLASS_CHOICES: [TileClasses; 4] = [
    TileClasses::Off,
    TileClasses::FewLights(4),
    TileClasses::FewLights(16),
    TileClasses::FewLights(64),
];

/// The panel: egui's context and window input, shown or hidden, and the plot's history. What
/// draws it lives with the device (`egui_wgpu::Renderer`), made again when the device is.
pub struct Panel {
    state: egui_winit::State,
    pub visible: bool,
    history: VecDeque<Sample>,
}

impl Panel {
    pub fn new(window: &Window, max_texture_side: usize, visible: bool) -> Self {
        Self {
            state: Self::egui_state(window, max_texture_side),
            visible,
            history: VecDeque::with_capacity(HISTORY),
        }
    }

    /// After a new device: a new egui context, so that its textures (the font atlas) are sent
    /// whole to the new device's renderer. What is shown and the plot's history carry on.
    pub fn on_new_device(&mut self, window: &Window, max_texture_side: usize) {
        self.state = Self::egui_state(window, max_texture_side);
    }

    fn egui_state(window: &Window, max_texture_side: usize) -> egui_winit::State {
        let context = egui::Context::default();
        // egui's own default fonts (its `default_fonts` feature needs a newer font crate than
        // the registry has): Ubuntu Light for text, Hack for numbers in monospace.
        for (name, data, family) in [
            (
                "Ubuntu-Light",
                epaint_default_fonts::UBUNTU_LIGHT,
                egui::FontFamily::Proportional,
            ),
            (
                "Hack",
                epaint_default_fonts::HACK_REGULAR,
                egui::FontFamily::Monospace,
            ),
        ] {
            context.add_font(egui::epaint::text::FontInsert {
                name: name.into(),
                data: egui::FontData::from_static(data),
                families: vec![egui::epaint::text::InsertFontFamily {
                    family,
                    priority: egui::epaint::text::FontPriority::Highest,
                }],
            });
        }
        egui_winit::State::new(
            context,
            egui::ViewportId::ROOT,
            window,
            Some(window.scale_factor() as f32),
            None,
            Some(max_texture_side),
        )
    }

    /// Hands a window event to egui; true when egui used it (a drag on a slider, say), so the
    /// fly camera and the keys leave it alone.
    pub fn on_window_event(&mut self, window: &Window, event: &winit::event::WindowEvent) -> bool {
        self.visible && self.state.on_window_event(window, event).consumed
    }

    pub fn record(&mut self, frame_ms: f64, times: Option<PassTimes>) {
        if self.history.len() == HISTORY {
            self.history.pop_front();
        }
        self.history.push_back(Sample { frame_ms, times });
    }

    /// Runs the panel's UI for this frame and records its drawing into `encoder`, over `view`
    /// (`size` pixels; a view without sRGB encoding, as egui blends in gamma space). Returns
    /// the changes asked for, or None when the window is gone (`window_input`).
    #[allow(clippy::too_many_arguments)]
    pub fn draw(
        &mut self,
        window: &Window,
        renderer: &mut egui_wgpu::Renderer,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        encoder: &mut wgpu::CommandEncoder,
        view: &wgpu::TextureView,
        size: [u32; 2],
        options: &RenderOptions,
        readout: &Readout,
    ) -> Option<Vec<Action>> {
        let input = window_input(&mut self.state, window)?;
        let mut actions = Vec::new();
        let history = &self.history;
        let mut output = self.state.egui_ctx().run_pass(input, |ctx| {
            egui::Window::new("tilelight")
                .default_pos([12.0, 12.0])
                .default_width(300.0)
                .show(ctx, |ui| {
                    controls(ui, options, readout, history, &mut actions)
                });
        });
        self.state
            .handle_platform_output(window, output.platform_output);
        let jobs = self
            .state
            .egui_ctx()
            .tessellate(output.shapes, output.pixels_per_point);
        for (id, deltas) in output.textures_delta.set.drain() {
            for delta in &deltas {
                renderer.update_texture(device, queue, id, delta);
            }
        }
        let screen = egui_wgpu::ScreenDescriptor {
            size_in_pixels: size,
            pixels_per_point: output.pixels_per_point,
        };
        // egui-wgpu records only into `encoder` here (no callbacks, so no extra buffers).
        let _ = renderer.update_buffers(device, queue, encoder, &jobs, &screen);
        let mut pass = encoder
            .begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("stress panel"),
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view,
                    resolve_target: None,
                    depth_slice: None,
                    ops: wgpu::Operations {
                        load: wgpu::LoadOp::Load,
                        store: wgpu::StoreOp::Store,
                    },
                })],
                ..Default::default()
            })
            .forget_lifetime();
        renderer.render(&mut pass, &jobs, &screen);
        drop(pass);
        for id in output.textures_delta.free.drain() {
            renderer.free_texture(&id);
        }
        Some(actions)
    }
}

/// egui's input for this frame, or None when the window is gone. winit 0.30 unwraps the X
/// server's answer when egui reads the window's size, so a window destroyed from outside
/// after its last event panics there before its `Destroyed` event arrives; that panic, and
/// only it, is caught here (without its message) and read as the window gone.
fn window_input(state: &mut egui_winit::State, window: &Window) -> Option<egui::RawInput> {
    let hook = std::panic::take_hook();
    std::panic::set_hook(Box::new(|_| {}));
    let input = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        state.take_egui_input(window)
    }));
    std::panic::set_hook(hook);
    input.ok()
}

/// The panel's widgets; each change becomes an [`Action`].
fn controls(
    ui: &mut egui::Ui,
    options: &RenderOptions,
    readout: &Readout,
    history: &VecDeque<Sample>,
    actions: &mut Vec<Action>,
) {
    let mut lights = readout.moving_lights;
    let slider = egui::Slider::new(&mut lights, 0..=Stage::MAX_MOVING_LIGHTS)
        .logarithmic(true)
        .text("animated lights");
    if ui.add(slider).changed() {
        actions.push(Action::Lights(lights));
    }
    let mut mode = options.mode;
    let mut culling = options.culling;
    ui.horizontal(|ui| {
        for m in ShadingMode::ALL {
            ui.selectable_value(&mut mode, m, m.name());
        }
    });
    choice(ui, "culling", &mut culling, &Culling::ALL, Culling::name);
    let mut classes = options.tile_classes;
    choice(
        ui,
        "tile classes",
        &mut classes,
        &CLASS_CHOICES,
        TileClasses::name,
    );
    let mut brdf = options.brdf;
    choice(ui, "shading model", &mut brdf, &Brdf::ALL, Brdf::name);
    let mut shadows = options.shadows;
    choice(ui, "shadows", &mut shadows, &SHADOW_CHOICES, Shadows::name);
    let mut msaa = readout.msaa;
    choice(ui, "msaa", &mut msaa, &Msaa::ALL, Msaa::name);
    let mut tonemap = options.tonemap;
    choice(ui, "tonemap", &mut tonemap, &Tonemap::ALL, Tonemap::name);
    let mut exposure = options.exposure;
    let slider = egui::Slider::new(&mut exposure, 1.0 / 64.0..=64.0)
        .logarithmic(true)
        .text("exposure");
    if ui.add(slider).changed() {
        actions.push(Action::Exposure(exposure));
    }
    let mut view = options.debug_view;
    choice(ui, "view", &mut view, &DebugView::ALL, DebugView::name);
    let mut markers = options.show_lights;
    ui.checkbox(&mut markers, "light markers");
    for (changed, action) in [
        (mode != options.mode, Action::Mode(mode)),
        (culling != options.culling, Action::Culling(culling)),
        (classes != options.tile_classes, Action::Classes(classes)),
        (brdf != options.brdf, Action::Brdf(brdf)),
        (shadows != options.shadows, Action::Shadows(shadows)),
        (msaa != readout.msaa, Action::Msaa(msaa)),
        (tonemap != options.tonemap, Action::Tonemap(tonemap)),
        (view != options.debug_view, Action::View(view)),
        (markers != options.show_lights, Action::Markers(markers)),
    ] {
        if changed {
            actions.push(action);
        }
    }
    ui.separator();
    plot(ui, history);
    ui.separator();
    match readout.lights_per_tile {
        Some((mean, max)) => ui.label(format!("lights per tile: mean {mean:.1}, most {max}")),
        None => ui.label("lights per tile: (brute force shades every light)"),
    };
    if let Some(classes) = &readout.tile_classes {
        ui.label(classes.as_str());
    }
    if let Some(lists) = history.back().and_then(|s| s.times?.list_line()) {
        ui.label(lists);
    }
    let s = readout.shadows;
    ui.label(format!(
        "shadows: {} lights, {} views ({} redrawn), {} unfit",
        s.lights, s.views, s.views_drawn, s.unfit
    ));
    if options.debug_view == DebugView::Heatmap {
        // The scale's top: the options' own, or (0) the scene's light count, as the shader.
        let top = match options.heatmap_max {
            0 => readout.total_lights.max(1) as u32,
            top => top,
        };
        heat_legend(ui, top);
    }
    if readout.recoveries > 0 {
        ui.label(format!(
            "recovered from {} lost device(s)",
            readout.recoveries
        ));
    }
    ui.label("P hides this panel");
}

/// A drop-down of `all`, each by its name, setting `value`.
fn choice<T: Copy + PartialEq, S: Into<egui::WidgetText>>(
    ui: &mut egui::Ui,
    label: &str,
    value: &mut T,
    all: &[T],
    name: fn(T) -> S,
) {
    egui::ComboBox::from_label(label)
        .selected_text(name(*value))
        .show_ui(ui, |ui| {
            for &option in all {
                ui.selectable_value(value, option, name(option));
            }
        });
}

/// Line colours of the passes, in `Pass::ALL` order (a pass past the end takes them again).
const PASS_COLOURS: [Color32; 7] = [
    Color32::from_rgb(200, 120, 255),
    Color32::from_rgb(150, 90, 200),
    Color32::from_rgb(90, 160, 255),
    Color32::from_rgb(255, 170, 40),
    Color32::from_rgb(80, 220, 220),
    Color32::from_rgb(120, 220, 120),
    Color32::from_rgb(255, 90, 90),
];

/// Each pass's GPU milliseconds and the frame time over the last frames, on one scale: the
/// frame first, then every pass of the pass list.
fn plot(ui: &mut egui::Ui, history: &VecDeque<Sample>) {
    let value = |s: &Sample, pass: Option<Pass>| match pass {
        None => Some(s.frame_ms),
        Some(pass) => s.times.map(|t| t.ms(pass)),
    };
    let series: Vec<(&str, Color32, Option<Pass>)> =
        std::iter::once(("frame", Color32::WHITE, None))
            .chain(Pass::ALL.into_iter().enumerate().map(|(i, pass)| {
                (
                    pass.title(),
                    PASS_COLOURS[i % PASS_COLOURS.len()],
                    Some(pass),
                )
            }))
            .collect();
    let top = history
        .iter()
        .flat_map(|s| {
            series
                .iter()
                .filter_map(move |&(_, _, pass)| value(s, pass))
        })
        .fold(1.0f64, f64::max);
    let (response, painter) = ui.allocate_painter(Vec2::new(300.0, 100.0), Sense::hover());
    let rect = response.rect;
    painter.rect_filled(rect, 2.0, Color32::from_gray(20));
    let point = |i: usize, ms: f64| {
        Pos2::new(
            rect.left() + rect.width() * i as f32 / (HISTORY - 1) as f32,
            rect.bottom() - rect.height() * (ms / top) as f32,
        )
    };
    for &(_, colour, pass) in &series {
        let points: Vec<Pos2> = history
            .iter()
            .enumerate()
            .filter_map(|(i, s)| Some(point(i, value(s, pass)?)))
            .collect();
        if points.len() > 1 {
            painter.line(points, Stroke::new(1.5, colour));
        }
    }
    ui.horizontal_wrapped(|ui| {
        ui.label(format!("0 to {top:.1} ms:"));
        let latest = history.back();
        for &(name, colour, pass) in &series {
            let text = match latest.and_then(|s| value(s, pass)) {
                Some(ms) => format!("{name} {ms:.2}"),
                None => format!("{name} n/a"),
            };
            ui.colored_label(colour, text);
        }
    });
}

/// The heatmap's colours from no lights to `top` lights a cell (white above).
fn heat_legend(ui: &mut egui::Ui, top: u32) {
    let (response, painter) = ui.allocate_painter(Vec2::new(300.0, 14.0), Sense::hover());
    let rect = response.rect;
    let steps = 64;
    for i in 0..steps {
        let [r, g, b] = heat_colour((i as f32 + 0.5) / steps as f32);
        let x0 = rect.left() + rect.width() * i as f32 / steps as f32;
        let x1 = rect.left() + rect.width() * (i + 1) as f32 / steps as f32;
        let segment = Rect::from_min_max(Pos2::new(x0, rect.top()), Pos2::new(x1, rect.bottom()));
        painter.rect_filled(segment, 0.0, Color32::from(Rgba::from_rgb(r, g, b)));
    }
    ui.label(format!(
        "heatmap: lights an 8x8 cell shades, 0 to {top} (white above)"
    ));
}
