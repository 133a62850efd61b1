//! The PNG canvas: the picture rasterized with tiny-skia, text in the 8×8 bitmap font.

use super::draw::{draw, size, Canvas, Rgba};
use super::font;
use super::scene::Scene;
use super::ExportError;
use tiny_skia::{FillRule, Paint, PathBuilder, Pixmap, Rect, Stroke, StrokeDash, Transform};

/// A pixmap to draw on, encoded as PNG when done.
pub struct Png {
    pixmap: Pixmap,
}

fn paint(c: Rgba) -> Paint<'static> {
    let mut p = Paint::default();
    p.set_color_rgba8(c[0], c[1], c[2], c[3]);
    p.anti_alias = true;
    p
}

fn stroke(width: f32, dashed: bool) -> Stroke {
    Stroke {
        width: width.max(0.3),
        dash: if dashed {
            StrokeDash::new(vec![4.0 * width.max(1.0), 3.0 * width.max(1.0)], 0.0)
        } else {
            None
        },
        ..Stroke::default()
    }
}

impl Png {
    pub fn new(width: u32, height: u32) -> Result<Png, ExportError> {
        let pixmap = Pixmap::new(width, height).ok_or_else(|| {
            ExportError::Input(format!(
                "a {width} × {height} px picture is too big to make"
            ))
        })?;
        Ok(Png { pixmap })
    }

    pub fn encode(&self) -> Result<Vec<u8>, ExportError> {
        self.pixmap
            .encode_png()
            .map_err(|e| ExportError::Input(format!("cannot encode the picture as PNG: {e}")))
    }

    fn stroke_points(&mut self, points: &[[f32; 2]], c: Rgba, width: f32, dashed: bool) {
        let mut pb = PathBuilder::new();
        let mut first = true;
        for p in points
            .iter()
            .filter(|p| p[0].is_finite() && p[1].is_finite())
        {
            if first {
                pb.move_to(p[0], p[1]);
                first = false;
            } else {
                pb.line_to(p[0], p[1]);
            }
        }
        if let Some(path) = pb.finish() {
            self.pixmap.stroke_path(
                &path,
                &paint(c),
                &stroke(width, dashed),
                Transform::identity(),
                None,
            );
        }
    }
}

impl Canvas for Png {
    fn line(&mut self, a: [f32; 2], b: [f32; 2], c: Rgba, width: f32, dashed: bool) {
        self.stroke_points(&[a, b], c, width, dashed);
    }

    fn polyline(&mut self, points: &[[f32; 2]], c: Rgba, width: f32, dashed: bool) {
        self.stroke_points(points, c, width, dashed);
    }

    fn circle(&mut self, centre: [f32; 2], radius: f32, fill: Rgba, outline: Option<Rgba>) {
        let Some(path) = PathBuilder::from_circle(centre[0], centre[1], radius.max(0.5)) else {
            return;
        };
        let t = Transform::identity();
        self.pixmap
            .fill_path(&path, &paint(fill), FillRule::Winding, t, None);
        if let Some(s) = outline {
            self.pixmap
                .stroke_path(&path, &paint(s), &stroke(1.5, false), t, None);
        }
    }

    fn rect(&mut self, min: [f32; 2], size: [f32; 2], fill: Rgba, outline: Option<Rgba>) {
        let Some(rect) = Rect::from_xywh(min[0], min[1], size[0], size[1]) else {
            return;
        };
        let t = Transform::identity();
        self.pixmap.fill_rect(rect, &paint(fill), t, None);
        if let Some(s) = outline {
            let path = PathBuilder::from_rect(rect);
            self.pixmap
                .stroke_path(&path, &paint(s), &stroke(1.0, false), t, None);
        }
    }

    fn text(&mut self, at: [f32; 2], text: &str, size: f32, c: Rgba) {
        let k = font::scale(size) as f32;
        let mut ink = paint(c);
        ink.anti_alias = false;
        for (i, ch) in text.chars().enumerate() {
            let x0 = at[0] + i as f32 * 8.0 * k;
            for (row, bits) in font::glyph(ch).iter().enumerate() {
                for col in 0..8 {
                    if bits >> col & 1 == 1 {
                        let x = x0 + col as f32 * k;
                        let y = at[1] + row as f32 * k;
                        if let Some(r) = Rect::from_xywh(x, y, k, k) {
                            self.pixmap.fill_rect(r, &ink, Transform::identity(), None);
                        }
                    }
                }
            }
        }
    }

    fn text_width(&self, text: &str, size: f32) -> f32 {
        font::width(text, size)
    }
}

pub fn render(scene: &Scene, width_px: u32) -> Result<Vec<u8>, ExportError> {
    let (w, h) = size(scene, width_px);
    let mut png = Png::new(w, h)?;
    draw(scene, &mut png, width_px);
    png.encode()
}
