//! The bench report's PNG charts: each scene's update time per frame and path quality per
//! query, drawn with the run charts' renderer.

use super::report::{Report, SceneReport};
use super::targets::{peer, QUALITY_PCT};
use super::{io, BenchError};
use crate::export::plot::{render, Chart, Series};
use crate::replay::files::write_atomic;
use std::path::{Path, PathBuf};

const BLUE: [u8; 4] = [31, 119, 180, 255];
const ORANGE: [u8; 4] = [255, 127, 14, 255];
const GREEN: [u8; 4] = [44, 160, 44, 255];
const GREY: [u8; 4] = [150, 150, 150, 255];

/// Writes every scene's charts into `dir`; returns the files written.
pub fn write_plots(report: &Report, dir: &Path) -> Result<Vec<PathBuf>, BenchError> {
    let mut written = Vec::new();
    for scene in &report.scenes {
        let mut charts = vec![(format!("update_{}.png", scene.scene), update_chart(scene))];
        if !scene.queries.is_empty() {
            charts.push((format!("quality_{}.png", scene.scene), quality_chart(scene)));
        }
        for (name, chart) in charts {
            let path = dir.join(name);
            let png = render(&chart).map_err(|e| BenchError::Input(e.to_string()))?;
            write_atomic(&path, &png).map_err(io(&path))?;
            written.push(path);
        }
    }
    Ok(written)
}

fn update_chart(scene: &SceneReport) -> Chart {
    let per_frame = scene
        .update_ms
        .iter()
        .enumerate()
        .map(|(i, &ms)| (i as f64, ms))
        .collect();
    let p50 = scene.update.p50;
    Chart {
        title: format!("{}: graph update per frame, p50 {p50:.1} ms", scene.scene),
        x_label: "frame".into(),
        y_label: "ms".into(),
        y_from: None,
        series: vec![
            Series {
                label: "update".into(),
                colour: BLUE,
                dashed: false,
                markers: false,
                points: per_frame,
            },
            Series {
                label: "p50".into(),
                colour: GREY,
                dashed: true,
                markers: false,
                points: vec![(0.0, p50), (scene.update_ms.len().max(1) as f64 - 1.0, p50)],
            },
        ],
    }
}

fn quality_chart(scene: &SceneReport) -> Chart {
    let per_query = |quality: &dyn Fn(usize) -> Option<f64>| -> Vec<(f64, f64)> {
        (0..scene.queries.len())
            .filter_map(|i| Some((i as f64, quality(i)?)))
            .collect()
    };
    let q = &scene.queries;
    let mut series = vec![
        Series {
            label: "ours, refined".into(),
            colour: BLUE,
            dashed: false,
            markers: true,
            points: per_query(&|i| q[i].quality(q[i].refined_m)),
        },
        Series {
            label: "ours, initial".into(),
            colour: ORANGE,
            dashed: true,
            markers: true,
            points: per_query(&|i| q[i].quality(q[i].initial_m)),
        },
    ];
    if q.iter().any(|r| peer(r, "BITstar").is_some()) {
        series.push(Series {
            label: "BIT*, best in budget".into(),
            colour: GREEN,
            dashed: true,
            markers: true,
            points: per_query(&|i| q[i].quality(peer(&q[i], "BITstar")?.best_m)),
        });
    }
    let last = (q.len() as f64 - 1.0).max(1.0);
    series.push(Series {
        label: format!("target {QUALITY_PCT} %"),
        colour: GREY,
        dashed: true,
        markers: false,
        points: vec![(0.0, QUALITY_PCT), (last, QUALITY_PCT)],
    });
    let lowest = series
        .iter()
        .flat_map(|s| s.points.iter().map(|p| p.1))
        .fold(QUALITY_PCT, f64::min);
    Chart {
        title: format!("{}: path quality per query", scene.scene),
        x_label: "query".into(),
        y_label: "ground truth / length, %".into(),
        // Room below the lowest point; the axis would hide the differences from zero.
        y_from: Some(((lowest - 1.0) / 5.0).floor() * 5.0),
        series,
    }
}
