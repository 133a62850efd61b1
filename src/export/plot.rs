//! Line charts of a run's per-frame numbers (update and search time, graph size, path length),
//! one run or two on the same axes, as PNG.

use super::draw::{Canvas, Rgba, BACKGROUND, ONLY_A, ONLY_B};
use super::png::Png;
use super::ExportError;
use crate::replay::RunFile;
use std::path::{Path, PathBuf};

pub struct Series {
    pub label: String,
    pub colour: Rgba,
    pub dashed: bool,
    /// A dot at every point, for series whose points are separate cases rather than a course.
    pub markers: bool,
    /// (x, y): (frame, value) in a run's charts.
    pub points: Vec<(f64, f64)>,
}

pub struct Chart {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    /// Where the y axis starts; None for zero.
    pub y_from: Option<f64>,
    pub series: Vec<Series>,
}

const WIDTH: u32 = 1000;
const HEIGHT: u32 = 420;
const INK: Rgba = [30, 30, 30, 255];
const GRID: Rgba = [225, 225, 225, 255];
const LEFT: f32 = 80.0;
const RIGHT: f32 = 20.0;
const TOP: f32 = 50.0;
const BOTTOM: f32 = 50.0;

/// Tick values from `lo` to `hi` at a round step (1, 2 or 5 times a power of ten).
pub fn ticks(lo: f64, hi: f64) -> Vec<f64> {
    let span = (hi - lo).max(1e-9);
    let raw = span / 5.0;
    let power = 10f64.powf(raw.log10().floor());
    let step = [1.0, 2.0, 5.0, 10.0]
        .into_iter()
        .map(|k| k * power)
        .find(|&s| s >= raw)
        .unwrap_or(10.0 * power);
    let first = (lo / step).ceil() as i64;
    let last = (hi / step).floor() as i64;
    (first..=last).map(|k| k as f64 * step).collect()
}

fn label(v: f64) -> String {
    if v.abs() >= 100.0 || v == v.round() {
        format!("{v:.0}")
    } else if v.abs() >= 1.0 {
        format!("{v:.1}")
    } else {
        format!("{v:.2}")
    }
}

/// The chart as PNG bytes.
pub fn render(chart: &Chart) -> Result<Vec<u8>, ExportError> {
    let mut png = Png::new(WIDTH, HEIGHT)?;
    draw(chart, &mut png);
    png.encode()
}

pub fn draw(chart: &Chart, canvas: &mut dyn Canvas) {
    let (w, h) = (WIDTH as f32, HEIGHT as f32);
    canvas.rect([0.0, 0.0], [w, h], BACKGROUND, None);
    let all = chart.series.iter().flat_map(|s| s.points.iter());
    let (mut x_max, mut y_max) = (1.0f64, 0.0f64);
    for &(x, y) in all.filter(|(x, y)| x.is_finite() && y.is_finite()) {
        x_max = x_max.max(x);
        y_max = y_max.max(y);
    }
    let y_lo = chart.y_from.unwrap_or(0.0);
    let y_max = if y_max > y_lo {
        y_lo + (y_max - y_lo) * 1.05
    } else {
        y_lo + 1.0
    };
    let (plot_w, plot_h) = (w - LEFT - RIGHT, h - TOP - BOTTOM);
    let px = |x: f64, y: f64| {
        let y = y.max(y_lo);
        [
            LEFT + (x / x_max) as f32 * plot_w,
            TOP + plot_h - ((y - y_lo) / (y_max - y_lo)) as f32 * plot_h,
        ]
    };
    for t in ticks(y_lo, y_max) {
        let [_, y] = px(0.0, t);
        canvas.line([LEFT, y], [LEFT + plot_w, y], GRID, 1.0, false);
        let text = label(t);
        let tw = canvas.text_width(&text, 12.0);
        canvas.text([LEFT - tw - 6.0, y - 4.0], &text, 12.0, INK);
    }
    for t in ticks(0.0, x_max) {
        let [x, _] = px(t, 0.0);
        canvas.line([x, TOP + plot_h], [x, TOP + plot_h + 5.0], INK, 1.0, false);
        let text = label(t);
        let tw = canvas.text_width(&text, 12.0);
        canvas.text([x - tw / 2.0, TOP + plot_h + 9.0], &text, 12.0, INK);
    }
    canvas.line([LEFT, TOP], [LEFT, TOP + plot_h], INK, 1.0, false);
    canvas.line(
        [LEFT, TOP + plot_h],
        [LEFT + plot_w, TOP + plot_h],
        INK,
        1.0,
        false,
    );
    for s in &chart.series {
        let points: Vec<[f32; 2]> = s.points.iter().map(|&(x, y)| px(x, y)).collect();
        canvas.polyline(&points, s.colour, 1.5, s.dashed);
        if s.markers {
            for &p in &points {
                canvas.circle(p, 3.5, s.colour, None);
            }
        }
    }
    canvas.text([LEFT, 12.0], &chart.title, 16.0, INK);
    canvas.text([LEFT, TOP - 16.0], &chart.y_label, 12.0, INK);
    let x_label = chart.x_label.as_str();
    let fw = canvas.text_width(x_label, 12.0);
    canvas.text(
        [LEFT + plot_w / 2.0 - fw / 2.0, h - 18.0],
        x_label,
        12.0,
        INK,
    );
    // The legend, right, on the line of the axis label.
    let mut x = w - RIGHT;
    for s in chart.series.iter().rev() {
        let tw = canvas.text_width(&s.label, 12.0);
        x -= tw + 34.0;
        canvas.line(
            [x, TOP - 12.0],
            [x + 22.0, TOP - 12.0],
            s.colour,
            3.0,
            s.dashed,
        );
        canvas.text([x + 27.0, TOP - 16.0], &s.label, 12.0, INK);
    }
}

/// The charts of one run, or of two against each other.
pub fn charts(runs: &[(String, RunFile)]) -> Vec<(&'static str, Chart)> {
    let palette: [Rgba; 2] = [ONLY_A, ONLY_B];
    type Pick = fn(&crate::replay::RunFrame) -> f64;
    let series = |name: &str, pick: Pick, colour_at: usize, dashed: bool| -> Vec<Series> {
        runs.iter()
            .enumerate()
            .map(|(k, (label, run))| Series {
                label: if runs.len() > 1 {
                    format!("{name} {label}")
                } else {
                    name.to_string()
                },
                colour: if runs.len() > 1 {
                    palette[k % 2]
                } else {
                    [[31, 119, 180, 255], [255, 127, 14, 255]][colour_at % 2]
                },
                dashed,
                markers: false,
                points: run
                    .frames
                    .iter()
                    .map(|f| (f.index as f64, pick(f)))
                    .collect(),
            })
            .collect()
    };
    let mut times = series("update", |f| f.update_ms, 0, false);
    times.extend(series("search", |f| f.search_ms, 1, true));
    vec![
        (
            "times.png",
            Chart {
                title: "Time per frame: map and graph update, path search".into(),
                x_label: "frame".into(),
                y_label: "ms".into(),
                y_from: None,
                series: times,
            },
        ),
        (
            "vertices.png",
            Chart {
                title: "Global graph: vertices".into(),
                x_label: "frame".into(),
                y_label: "vertices".into(),
                y_from: None,
                series: series("vertices", |f| f.vertices as f64, 0, false),
            },
        ),
        (
            "edges.png",
            Chart {
                title: "Global graph: edges".into(),
                x_label: "frame".into(),
                y_label: "edges".into(),
                y_from: None,
                series: series("edges", |f| f.edges as f64, 0, false),
            },
        ),
        (
            "path_length.png",
            Chart {
                title: "Path length to the goal (0 without a path)".into(),
                x_label: "frame".into(),
                y_label: "m".into(),
                y_from: None,
                series: series("refined", |f| f.path_len_m, 0, false)
                    .into_iter()
                    .chain(series("vertex path", |f| f.path_len_initial_m, 1, true))
                    .collect(),
            },
        ),
    ]
}

/// Writes every chart of `runs` into `dir`; returns the files written.
pub fn write_plots(runs: &[(String, RunFile)], dir: &Path) -> Result<Vec<PathBuf>, ExportError> {
    std::fs::create_dir_all(dir).map_err(ExportError::io(dir))?;
    let mut written = Vec::new();
    for (name, chart) in charts(runs) {
        let path = dir.join(name);
        crate::replay::files::write_atomic(&path, &render(&chart)?)
            .map_err(ExportError::io(&path))?;
        written.push(path);
    }
    Ok(written)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ticks_are_round_and_inside_the_range() {
        assert_eq!(ticks(0.0, 494.0), vec![0.0, 100.0, 200.0, 300.0, 400.0]);
        assert_eq!(
            ticks(0.0, 1.0),
            vec![0.0, 0.2, 0.4, 0.6000000000000001, 0.8, 1.0]
        );
        assert_eq!(ticks(0.0, 23.0).len(), 5);
    }
}
