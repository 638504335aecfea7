//! Raster back end: draws a [`Scene`] with tiny-skia (anti-aliased lines; bitmap-font text).

use super::{Anchor, Color, PlotError, Prim, Scene, font};
use tiny_skia::{
    FillRule, IntSize, LineCap, LineJoin, Mask, Paint, PathBuilder, Pixmap, PixmapPaint, Rect,
    Stroke, StrokeDash, Transform,
};

fn paint(c: Color, anti_alias: bool) -> Paint<'static> {
    let mut p = Paint::default();
    p.set_color_rgba8(c.r, c.g, c.b, c.a);
    p.anti_alias = anti_alias;
    p
}

/// Renders the scene to a pixmap.
pub(crate) fn render(scene: &Scene) -> Result<Pixmap, PlotError> {
    let too_small = || PlotError::TooSmall {
        width: scene.width,
        height: scene.height,
        plot_w: 0,
        plot_h: 0,
    };
    let mut pm = Pixmap::new(scene.width, scene.height).ok_or_else(too_small)?;
    let (cx, cy, cw, ch) = scene.clip;
    let mut clip = Mask::new(scene.width, scene.height).ok_or_else(too_small)?;
    if let Some(r) = Rect::from_xywh(cx, cy, cw, ch) {
        clip.fill_path(
            &PathBuilder::from_rect(r),
            FillRule::Winding,
            false,
            Transform::identity(),
        );
    }
    for prim in &scene.prims {
        match prim {
            Prim::Rect {
                x,
                y,
                w,
                h,
                fill,
                stroke,
            } => {
                let Some(r) = Rect::from_xywh(*x, *y, *w, *h) else {
                    continue;
                };
                if let Some(c) = fill {
                    pm.fill_rect(r, &paint(*c, false), Transform::identity(), None);
                }
                if let Some((c, width)) = stroke {
                    let path = PathBuilder::from_rect(r);
                    let st = Stroke {
                        width: *width,
                        ..Stroke::default()
                    };
                    pm.stroke_path(&path, &paint(*c, true), &st, Transform::identity(), None);
                }
            }
            Prim::Polyline {
                pts,
                color,
                width,
                dash,
                clip: clipped,
            } => {
                if pts.len() < 2 {
                    continue;
                }
                let mut pb = PathBuilder::new();
                pb.move_to(pts[0].0, pts[0].1);
                for p in &pts[1..] {
                    pb.line_to(p.0, p.1);
                }
                let Some(path) = pb.finish() else {
                    continue;
                };
                let st = Stroke {
                    width: *width,
                    line_cap: LineCap::Butt,
                    line_join: LineJoin::Round,
                    dash: dash.as_ref().and_then(|d| StrokeDash::new(d.clone(), 0.0)),
                    ..Stroke::default()
                };
                let mask = clipped.then_some(&clip);
                pm.stroke_path(
                    &path,
                    &paint(*color, true),
                    &st,
                    Transform::identity(),
                    mask,
                );
            }
            Prim::Text {
                x,
                y,
                text,
                anchor,
                vertical,
                color,
                scale,
            } => draw_text(&mut pm, *x, *y, text, *anchor, *vertical, *color, *scale),
            Prim::Image { x, y, w, h, rgba } => {
                let Some(size) = IntSize::from_wh(*w, *h) else {
                    continue;
                };
                let Some(img) = Pixmap::from_vec(rgba.clone(), size) else {
                    continue;
                };
                pm.draw_pixmap(
                    *x,
                    *y,
                    img.as_ref(),
                    &PixmapPaint::default(),
                    Transform::identity(),
                    None,
                );
            }
        }
    }
    Ok(pm)
}

/// Draws `text` with the bitmap font: one `scale`×`scale` square per ink cell.
#[allow(clippy::too_many_arguments)]
pub(crate) fn draw_text(
    pm: &mut Pixmap,
    x: f32,
    y: f32,
    text: &str,
    anchor: Anchor,
    vertical: bool,
    color: Color,
    scale: u32,
) {
    let s = scale as f32;
    let w = font::text_width(text, scale) as f32;
    let h = font::text_height(scale) as f32;
    let along = match anchor {
        Anchor::Start => 0.0,
        Anchor::Middle => 0.5 * w,
        Anchor::End => w,
    };
    let p = paint(color, false);
    font::for_each_ink(text, |col, row| {
        let (u, v) = (col as f32 * s, row as f32 * s);
        let (rx, ry) = if vertical {
            // Rotated 90° counter-clockwise: the run goes up, the glyph tops face left.
            ((x - 0.5 * h + v).round(), (y + along - u - s).round())
        } else {
            ((x - along + u).round(), (y - 0.5 * h + v).round())
        };
        if let Some(r) = Rect::from_xywh(rx, ry, s, s) {
            pm.fill_rect(r, &p, Transform::identity(), None);
        }
    });
}
