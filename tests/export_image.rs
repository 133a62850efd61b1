//! `airfar export image` makes real pictures: SVG that parses and PNG that decodes, with the
//! run's graph in them; two identical runs compare without red or green, two different ones
//! with both; bad arguments are refused in one line.

mod common;

use airfar::export::draw::LEGEND_PX;
use common::refuse::assert_refused;
use common::runs::{airfar_ok, replay_garage_mini as replay};
use std::path::Path;
use std::process::Command;

fn export(run: &Path, out: &Path, extra: &[&str]) {
    let mut args = vec![
        "export",
        "image",
        run.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
    ];
    args.extend(extra);
    airfar_ok(&args);
}

/// Pixels of the map (left of the legend) that are plainly red and plainly green, and all
/// that are not white.
fn red_and_green(png: &Path) -> (usize, usize, usize) {
    let pixmap = tiny_skia::Pixmap::load_png(png).unwrap();
    let map_w = pixmap.width() - LEGEND_PX;
    red_and_green_in(&pixmap, map_w)
}

fn red_and_green_in(pixmap: &tiny_skia::Pixmap, map_w: u32) -> (usize, usize, usize) {
    let (mut red, mut green, mut inked) = (0, 0, 0);
    for y in 0..pixmap.height() {
        for x in 0..map_w {
            let p = pixmap.pixel(x, y).unwrap();
            let (r, g, b) = (p.red(), p.green(), p.blue());
            if (r, g, b) != (255, 255, 255) {
                inked += 1;
            }
            if r > 150 && g < 100 && b < 100 {
                red += 1;
            }
            if g > 120 && r < 100 && b < 100 {
                green += 1;
            }
        }
    }
    (red, green, inked)
}

#[test]
fn a_frame_becomes_an_svg_and_a_png_with_the_graph_in_them() {
    let tmp = tempfile::tempdir().unwrap();
    let run = tmp.path().join("run");
    replay(&run, &[]);
    let svg = tmp.path().join("frame.svg");
    export(&run, &svg, &["--frame", "20"]);
    let text = std::fs::read_to_string(&svg).unwrap();
    let doc = roxmltree::Document::parse(&text).expect("the SVG parses");
    let count = |tag: &str| doc.descendants().filter(|n| n.has_tag_name(tag)).count();
    // Every vertex and edge of the frame is drawn, as the run records their counts.
    let record = common::run_record(&run);
    let frame = &record["frames"][20];
    let (vertices, edges) = (
        frame["vertices"].as_u64().unwrap(),
        frame["edges"].as_u64().unwrap(),
    );
    assert!(vertices > 400 && edges > 4_000, "frame 20: {frame}");
    assert!(
        count("circle") as u64 >= vertices,
        "{} circles",
        count("circle")
    );
    assert!(count("line") as u64 >= edges, "{} lines", count("line"));
    assert!(text.contains("frame 20"), "the title names the frame");
    assert!(
        text.contains("convex vertex") && text.contains(" m</text>"),
        "legend and scale bar"
    );

    let png = tmp.path().join("frame.png");
    export(&run, &png, &["--width", "900"]);
    let pixmap = tiny_skia::Pixmap::load_png(&png).expect("the PNG decodes");
    assert_eq!(pixmap.width(), 900);
    let (_, _, inked) = red_and_green(&png);
    let map = ((pixmap.width() - LEGEND_PX) * pixmap.height()) as usize;
    assert!(inked * 20 > map, "{inked} of {map} map pixels drawn on");

    // One layer only draws less.
    let layer = tmp.path().join("layer.svg");
    export(&run, &layer, &["--frame", "20", "--layer", "1"]);
    let one = std::fs::read_to_string(&layer).unwrap();
    assert!(one.matches("<circle").count() < text.matches("<circle").count());
}

#[test]
fn two_identical_runs_have_no_red_or_green_and_two_different_ones_have_both() {
    let tmp = tempfile::tempdir().unwrap();
    let (a, b) = (tmp.path().join("a"), tmp.path().join("b"));
    replay(&a, &[]);
    let config = tmp.path().join("p.yaml");
    std::fs::write(&config, "remove_after_misses: 5\n").unwrap();
    replay(&b, &["--config", config.to_str().unwrap()]);
    let same = tmp.path().join("same.png");
    export(&a, &same, &["--frame", "10", "--vs", a.to_str().unwrap()]);
    let (red, green, inked) = red_and_green(&same);
    assert_eq!((red, green), (0, 0));
    assert!(inked > 10_000, "{inked}");
    let differ = tmp.path().join("differ.png");
    export(&a, &differ, &["--frame", "10", "--vs", b.to_str().unwrap()]);
    let (red, green, _) = red_and_green(&differ);
    assert!(red > 0 && green > 0, "red {red}, green {green}");
}

#[test]
fn bad_frames_and_file_names_are_refused_in_one_line() {
    let tmp = tempfile::tempdir().unwrap();
    let run = tmp.path().join("run");
    replay(&run, &["--frames", "0..5"]);
    let r = run.to_str().unwrap();
    let out = tmp.path().join("x.png");
    let o = out.to_str().unwrap();
    let cmd = |args: &[&str]| {
        let mut c = Command::new(env!("CARGO_BIN_EXE_airfar"));
        c.args(args);
        c
    };
    assert_refused(
        cmd(&["export", "image", r, "--frame", "99", "-o", o]),
        &run.join("run.json"),
        "no frame 99 in this run (it has frames 0 to 4)",
    );
    let txt = tmp.path().join("x.txt");
    assert_refused(
        cmd(&["export", "image", r, "-o", txt.to_str().unwrap()]),
        &txt,
        "expected a .svg or .png",
    );
    assert!(!out.exists());
}

#[test]
fn plots_of_a_run_are_four_pngs_with_their_lines_drawn() {
    let tmp = tempfile::tempdir().unwrap();
    let (a, b) = (tmp.path().join("a"), tmp.path().join("b"));
    replay(&a, &[]);
    replay(&b, &["--frames", "0..30"]);
    let dir = tmp.path().join("plots");
    airfar_ok(&[
        "export",
        "plots",
        a.to_str().unwrap(),
        "--vs",
        b.to_str().unwrap(),
        "-o",
        dir.to_str().unwrap(),
    ]);
    for name in ["times.png", "vertices.png", "edges.png", "path_length.png"] {
        let pixmap = tiny_skia::Pixmap::load_png(dir.join(name)).expect(name);
        let (red, green, inked) = red_and_green_in(&pixmap, pixmap.width());
        // Run A is drawn in red, run B in green, over the axes and labels.
        assert!(red > 300 && green > 300, "{name}: red {red}, green {green}");
        assert!(inked > 3_000, "{name}: {inked} pixels drawn on");
    }
}
