//! The SVG canvas: the picture as plain SVG text, one element per line.

use super::draw::{draw, size, Canvas, Rgba};
use super::scene::Scene;
use std::fmt::Write as _;

struct Svg {
    body: String,
}

fn colour(c: Rgba) -> String {
    format!("rgb({},{},{})", c[0], c[1], c[2])
}

fn opacity(attr: &str, c: Rgba) -> String {
    if c[3] == 255 {
        String::new()
    } else {
        format!(" {attr}=\"{:.2}\"", c[3] as f32 / 255.0)
    }
}

fn escape(text: &str) -> String {
    text.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

fn dash(dashed: bool, width: f32) -> String {
    if dashed {
        format!(
            " stroke-dasharray=\"{:.1} {:.1}\"",
            4.0 * width,
            3.0 * width
        )
    } else {
        String::new()
    }
}

impl Canvas for Svg {
    fn line(&mut self, a: [f32; 2], b: [f32; 2], c: Rgba, width: f32, dashed: bool) {
        let _ = writeln!(
            self.body,
            "<line x1=\"{:.1}\" y1=\"{:.1}\" x2=\"{:.1}\" y2=\"{:.1}\" stroke=\"{}\"{} stroke-width=\"{width:.2}\"{}/>",
            a[0],
            a[1],
            b[0],
            b[1],
            colour(c),
            opacity("stroke-opacity", c),
            dash(dashed, width)
        );
    }

    fn polyline(&mut self, points: &[[f32; 2]], c: Rgba, width: f32, dashed: bool) {
        if points.len() < 2 {
            return;
        }
        let pts: Vec<String> = points
            .iter()
            .map(|p| format!("{:.1},{:.1}", p[0], p[1]))
            .collect();
        let _ = writeln!(
            self.body,
            "<polyline points=\"{}\" fill=\"none\" stroke=\"{}\"{} stroke-width=\"{width:.2}\" stroke-linejoin=\"round\"{}/>",
            pts.join(" "),
            colour(c),
            opacity("stroke-opacity", c),
            dash(dashed, width)
        );
    }

    fn circle(&mut self, centre: [f32; 2], radius: f32, fill: Rgba, stroke: Option<Rgba>) {
        let stroke = stroke.map_or(String::new(), |s| {
            format!(" stroke=\"{}\" stroke-width=\"1.5\"", colour(s))
        });
        let _ = writeln!(
            self.body,
            "<circle cx=\"{:.1}\" cy=\"{:.1}\" r=\"{radius:.1}\" fill=\"{}\"{}{stroke}/>",
            centre[0],
            centre[1],
            colour(fill),
            opacity("fill-opacity", fill)
        );
    }

    fn rect(&mut self, min: [f32; 2], size: [f32; 2], fill: Rgba, stroke: Option<Rgba>) {
        let stroke = stroke.map_or(String::new(), |s| format!(" stroke=\"{}\"", colour(s)));
        let _ = writeln!(
            self.body,
            "<rect x=\"{:.1}\" y=\"{:.1}\" width=\"{:.1}\" height=\"{:.1}\" fill=\"{}\"{}{stroke}/>",
            min[0],
            min[1],
            size[0],
            size[1],
            colour(fill),
            opacity("fill-opacity", fill)
        );
    }

    fn text(&mut self, at: [f32; 2], text: &str, size: f32, c: Rgba) {
        let _ = writeln!(
            self.body,
            "<text x=\"{:.1}\" y=\"{:.1}\" font-size=\"{size:.1}\" fill=\"{}\" dominant-baseline=\"hanging\">{}</text>",
            at[0],
            at[1],
            colour(c),
            escape(text)
        );
    }

    fn text_width(&self, text: &str, size: f32) -> f32 {
        text.chars().count() as f32 * size * 0.58
    }
}

pub fn render(scene: &Scene, width_px: u32) -> String {
    let (w, h) = size(scene, width_px);
    let mut svg = Svg {
        body: String::new(),
    };
    draw(scene, &mut svg, width_px);
    format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w}\" height=\"{h}\" viewBox=\"0 0 {w} {h}\" \
         font-family=\"DejaVu Sans, Helvetica, Arial, sans-serif\">\n{}</svg>\n",
        svg.body
    )
}
