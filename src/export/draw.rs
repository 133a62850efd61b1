//! A scene laid out on a canvas: map metres to pixels (north up), the layers' polygons, graph,
//! paths, robot and goal, then a legend and a scale bar. The canvas is SVG text or a pixmap.

use super::scene::{Scene, Side, Xy};

pub type Rgba = [u8; 4];

/// What a picture is drawn with; y grows downwards, units are pixels.
pub trait Canvas {
    fn line(&mut self, a: [f32; 2], b: [f32; 2], color: Rgba, width: f32, dashed: bool);
    fn polyline(&mut self, points: &[[f32; 2]], color: Rgba, width: f32, dashed: bool);
    fn circle(&mut self, centre: [f32; 2], radius: f32, fill: Rgba, stroke: Option<Rgba>);
    fn rect(&mut self, min: [f32; 2], size: [f32; 2], fill: Rgba, stroke: Option<Rgba>);
    /// Text with its top-left corner at `at`.
    fn text(&mut self, at: [f32; 2], text: &str, size: f32, color: Rgba);
    fn text_width(&self, text: &str, size: f32) -> f32;
}

pub const BACKGROUND: Rgba = [255, 255, 255, 255];
pub const ONLY_A: Rgba = [214, 39, 40, 255];
pub const ONLY_B: Rgba = [44, 160, 44, 255];
pub const SHARED: Rgba = [150, 150, 150, 255];
const INK: Rgba = [30, 30, 30, 255];
const ROBOT: Rgba = [31, 119, 180, 255];
const TRACK: Rgba = [10, 50, 120, 220];
const GOAL: Rgba = [255, 190, 0, 255];
const PATH: Rgba = [20, 20, 20, 255];
const PATH_INITIAL: Rgba = [120, 120, 120, 255];
const EDGE: Rgba = [110, 160, 225, 70];
const EDGE_VERTICAL: Rgba = [170, 120, 210, 45];
const TITLE_PX: f32 = 30.0;
/// The legend's panel on the right of the map.
pub const LEGEND_PX: u32 = 290;
/// The narrowest picture that has room for the legend and a map.
pub const MIN_WIDTH_PX: u32 = 480;

fn alpha(c: Rgba, a: u8) -> Rgba {
    [c[0], c[1], c[2], a]
}

/// The colour of a vertex kind in a single run's picture.
pub fn kind_colour(kind: &str) -> Rgba {
    match kind {
        "convex" => [255, 127, 14, 255],
        "concave" => [140, 86, 75, 255],
        "pillar" => [227, 119, 194, 255],
        "wall" => [127, 127, 127, 255],
        "sample" => [23, 190, 207, 255],
        _ => INK,
    }
}

/// Blue for the lowest layer to red for the highest.
pub fn layer_colour(layer: i32, layers: &[i32]) -> Rgba {
    let (lo, hi) = (
        layers.first().copied().unwrap_or(0),
        layers.last().copied().unwrap_or(0),
    );
    let t = if hi > lo {
        (layer - lo) as f32 / (hi - lo) as f32
    } else {
        0.0
    };
    [(40.0 + 200.0 * t) as u8, 60, (230.0 - 190.0 * t) as u8, 255]
}

fn side_colour(side: Side) -> Rgba {
    match side {
        Side::Shared => SHARED,
        Side::OnlyA => ONLY_A,
        Side::OnlyB => ONLY_B,
    }
}

/// Metres to pixels, north up, with the whole scene in view.
struct View {
    min: Xy,
    scale: f64,
    height_px: f32,
}

impl View {
    fn px(&self, p: &Xy) -> [f32; 2] {
        [
            ((p[0] - self.min[0]) * self.scale) as f32,
            self.height_px - ((p[1] - self.min[1]) * self.scale) as f32,
        ]
    }
}

fn bounds(scene: &Scene) -> (Xy, Xy) {
    let mut points: Vec<Xy> = Vec::new();
    for s in &scene.polygons {
        points.extend([s.a, s.b]);
    }
    points.extend(scene.vertices.iter().map(|v| v.xy));
    points.extend(scene.paths.iter().flat_map(|p| p.points.iter().copied()));
    points.extend(scene.track.iter().copied());
    points.extend(scene.robot);
    points.extend(scene.goal);
    let mut min = [f64::INFINITY; 2];
    let mut max = [f64::NEG_INFINITY; 2];
    for p in points
        .iter()
        .filter(|p| p[0].is_finite() && p[1].is_finite())
    {
        for k in 0..2 {
            min[k] = min[k].min(p[k]);
            max[k] = max[k].max(p[k]);
        }
    }
    if min[0] > max[0] {
        return ([-5.0, -5.0], [5.0, 5.0]);
    }
    // A margin, and at least 10 m across so a lone robot is not a dot on a blank page.
    let pad = ((max[0] - min[0]).max(max[1] - min[1]) * 0.04).max(1.0);
    for k in 0..2 {
        let extra = (10.0 - (max[k] - min[k])).max(0.0) / 2.0;
        min[k] -= pad + extra;
        max[k] += pad + extra;
    }
    (min, max)
}

/// The picture's size for a width: the scene's aspect, kept between 1:3 and 2:1 (tall).
pub fn size(scene: &Scene, width_px: u32) -> (u32, u32) {
    let (min, max) = bounds(scene);
    let aspect = ((max[1] - min[1]) / (max[0] - min[0])).clamp(1.0 / 3.0, 2.0);
    let map_w = width_px.max(MIN_WIDTH_PX) - LEGEND_PX;
    let map_h = ((map_w as f64 * aspect).round() as u32).max(360);
    (width_px.max(MIN_WIDTH_PX), map_h + TITLE_PX as u32)
}

/// A round length near a fifth of the width: 1, 2 or 5 times a power of ten, m.
fn scale_bar_length(width_m: f64) -> f64 {
    let target = width_m / 5.0;
    let power = 10f64.powf(target.log10().floor());
    [5.0, 2.0, 1.0]
        .into_iter()
        .map(|k| k * power)
        .find(|&l| l <= target)
        .unwrap_or(power)
}

pub fn draw(scene: &Scene, canvas: &mut dyn Canvas, width_px: u32) {
    let (w, h) = size(scene, width_px);
    let (min, max) = bounds(scene);
    let map_h = h as f32 - TITLE_PX;
    let map_w = (w - LEGEND_PX) as f32;
    let scale = (map_w as f64 / (max[0] - min[0])).min(map_h as f64 / (max[1] - min[1]));
    let view = View {
        min,
        scale,
        height_px: h as f32,
    };
    canvas.rect([0.0, 0.0], [w as f32, h as f32], BACKGROUND, None);
    let px = |p: &Xy| view.px(p);
    let unit = (width_px as f32 / 1200.0).max(0.5);

    for s in &scene.polygons {
        let colour = if scene.compared {
            side_colour(s.side)
        } else {
            layer_colour(s.layer, &scene.layers)
        };
        let width = if s.side == Side::Shared { 1.2 } else { 2.0 };
        canvas.line(px(&s.a), px(&s.b), colour, width * unit, false);
    }
    // Many edges are a haze, not lines: the more there are, the fainter each one.
    let faint = |c: Rgba| {
        let k = (6000.0 / scene.edges.len().max(1) as f32).min(1.0);
        alpha(c, ((c[3] as f32 * k) as u8).max(10))
    };
    for vertical in [true, false] {
        for e in scene.edges.iter().filter(|e| e.vertical == vertical) {
            let colour = match (scene.compared, e.side, vertical) {
                (false, _, false) => faint(EDGE),
                (false, _, true) => faint(EDGE_VERTICAL),
                (true, Side::Shared, _) => faint(alpha(SHARED, 70)),
                (true, side, _) => alpha(side_colour(side), 200),
            };
            canvas.line(px(&e.a), px(&e.b), colour, 0.7 * unit, false);
        }
    }
    let track: Vec<[f32; 2]> = scene.track.iter().map(px).collect();
    canvas.polyline(&track, TRACK, 2.0 * unit, false);
    for initial in [true, false] {
        for p in scene.paths.iter().filter(|p| p.initial == initial) {
            let colour = match (scene.compared, p.side, initial) {
                (false, _, true) => PATH_INITIAL,
                (false, _, false) => PATH,
                (true, Side::Shared, _) => [90, 90, 90, 255],
                (true, side, _) => side_colour(side),
            };
            let points: Vec<[f32; 2]> = p.points.iter().map(px).collect();
            let width = if initial { 1.5 } else { 3.0 };
            canvas.polyline(&points, colour, width * unit, initial);
        }
    }
    for v in &scene.vertices {
        let colour = if scene.compared {
            side_colour(v.side)
        } else {
            kind_colour(&v.kind)
        };
        let r = if scene.compared && v.side != Side::Shared {
            3.5
        } else {
            2.2
        };
        canvas.circle(px(&v.xy), r * unit, colour, None);
    }
    if let Some(goal) = &scene.goal {
        canvas.circle(px(goal), 7.0 * unit, GOAL, Some(INK));
    }
    if let Some(robot) = &scene.robot {
        canvas.circle(px(robot), 6.0 * unit, ROBOT, Some(BACKGROUND));
    }
    canvas.rect(
        [map_w, 0.0],
        [LEGEND_PX as f32, h as f32],
        [250, 250, 250, 255],
        None,
    );
    canvas.line(
        [map_w, 0.0],
        [map_w, h as f32],
        [210, 210, 210, 255],
        1.0,
        false,
    );
    legend(scene, canvas, map_w);
    scale_bar(canvas, &view, max[0] - min[0], h as f32, unit);
    canvas.rect([0.0, 0.0], [w as f32, TITLE_PX], [245, 245, 245, 255], None);
    // A long title (two run paths) steps down to the small size rather than run off the edge.
    let title_px = if canvas.text_width(&scene.title, 16.0) > w as f32 - 16.0 {
        11.0
    } else {
        16.0
    };
    canvas.text([8.0, 9.0], &scene.title, title_px, INK);
}

enum Swatch {
    Dot(Rgba),
    Line(Rgba, bool),
}

fn legend(scene: &Scene, canvas: &mut dyn Canvas, map_w: f32) {
    let mut rows: Vec<(Swatch, String)> = Vec::new();
    if scene.compared {
        rows.push((Swatch::Line(ONLY_A, false), "only in A".into()));
        rows.push((Swatch::Line(ONLY_B, false), "only in B".into()));
        rows.push((Swatch::Line(SHARED, false), "in both".into()));
        rows.push((Swatch::Line(SHARED, true), "dashed: vertex path".into()));
    } else {
        let mut kinds: Vec<&str> = scene.vertices.iter().map(|v| v.kind.as_str()).collect();
        kinds.sort_unstable();
        kinds.dedup();
        for k in kinds {
            rows.push((Swatch::Dot(kind_colour(k)), format!("{k} vertex")));
        }
        // A scene with no graph at all (a flight of the voxel A*) lists no graph.
        if !scene.vertices.is_empty() || !scene.edges.is_empty() || !scene.paths.is_empty() {
            rows.push((
                Swatch::Line(alpha(EDGE, 255), false),
                "visibility edge".into(),
            ));
            rows.push((
                Swatch::Line(alpha(EDGE_VERTICAL, 255), false),
                "edge between layers".into(),
            ));
            rows.push((Swatch::Line(PATH, false), "refined path".into()));
            rows.push((Swatch::Line(PATH_INITIAL, true), "vertex path".into()));
        }
        if let (Some(lo), Some(hi)) = (scene.layers.first(), scene.layers.last()) {
            rows.push((
                Swatch::Line(layer_colour(*lo, &scene.layers), false),
                format!("polygons of layer {lo} (low)"),
            ));
            rows.push((
                Swatch::Line(layer_colour(*hi, &scene.layers), false),
                format!("... to layer {hi} (high)"),
            ));
        }
    }
    if scene.robot.is_some() {
        let track = if scene.track.len() > 1 {
            " and its track"
        } else {
            ""
        };
        rows.push((Swatch::Dot(ROBOT), "robot".into()));
        if !track.is_empty() {
            rows.push((Swatch::Line(TRACK, false), "its track so far".into()));
        }
    }
    if scene.goal.is_some() {
        rows.push((Swatch::Dot(GOAL), "goal".into()));
    }
    let text_px = 13.0;
    let row_h = text_px + 6.0;
    let text_w = rows
        .iter()
        .map(|(_, t)| canvas.text_width(t, text_px))
        .fold(0.0, f32::max);
    let box_w = text_w + 44.0;
    let box_h = rows.len() as f32 * row_h + 10.0;
    let box_w = box_w.min(LEGEND_PX as f32 - 20.0);
    let x0 = map_w + 10.0;
    let y0 = TITLE_PX + 10.0;
    canvas.rect(
        [x0, y0],
        [box_w, box_h],
        [255, 255, 255, 230],
        Some([200, 200, 200, 255]),
    );
    for (k, (swatch, label)) in rows.iter().enumerate() {
        let y = y0 + 5.0 + k as f32 * row_h;
        let mid = y + row_h / 2.0 - 2.0;
        match swatch {
            Swatch::Dot(c) => canvas.circle([x0 + 18.0, mid], 4.5, *c, None),
            Swatch::Line(c, dashed) => {
                canvas.line([x0 + 8.0, mid], [x0 + 30.0, mid], *c, 3.0, *dashed)
            }
        }
        canvas.text([x0 + 38.0, y + 2.0], label, text_px, INK);
    }
}

fn scale_bar(canvas: &mut dyn Canvas, view: &View, width_m: f64, height: f32, unit: f32) {
    let length = scale_bar_length(width_m);
    let px = (length * view.scale) as f32;
    let (x, y) = (16.0, height - 20.0);
    canvas.rect(
        [x - 6.0, y - 22.0],
        [px + 60.0, 32.0],
        [255, 255, 255, 220],
        None,
    );
    canvas.line([x, y], [x + px, y], INK, 3.0 * unit, false);
    for end in [x, x + px] {
        canvas.line([end, y - 6.0], [end, y + 4.0], INK, 2.0, false);
    }
    let label = if length >= 1.0 {
        format!("{length:.0} m")
    } else {
        format!("{length} m")
    };
    canvas.text([x + px + 8.0, y - 7.0], &label, 13.0, INK);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_scale_bar_is_a_round_length_near_a_fifth_of_the_width() {
        assert_eq!(scale_bar_length(140.0), 20.0);
        assert_eq!(scale_bar_length(60.0), 10.0);
        assert_eq!(scale_bar_length(12.0), 2.0);
        assert_eq!(scale_bar_length(300.0), 50.0);
    }
}
