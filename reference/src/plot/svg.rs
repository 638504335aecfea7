//! SVG back end: writes a [`Scene`] as SVG 1.1 text. Rasters (scalar fields, colour bars) are
//! embedded as base64 PNG `<image>` elements.

use super::{Anchor, Color, PlotError, Prim, Scene, font};
use std::fmt::Write;

fn esc(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            c => out.push(c),
        }
    }
    out
}

fn rgb(c: Color) -> String {
    if c.a == 255 {
        c.hex()
    } else {
        format!("{}\" fill-opacity=\"{:.3}", c.hex(), c.a as f32 / 255.0)
    }
}

/// Standard base64 (RFC 4648, with padding).
pub(crate) fn base64(bytes: &[u8]) -> String {
    const A: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut out = String::with_capacity(bytes.len().div_ceil(3) * 4);
    for chunk in bytes.chunks(3) {
        let b = [
            chunk[0],
            chunk.get(1).copied().unwrap_or(0),
            chunk.get(2).copied().unwrap_or(0),
        ];
        let n = (b[0] as u32) << 16 | (b[1] as u32) << 8 | b[2] as u32;
        out.push(A[(n >> 18) as usize & 63] as char);
        out.push(A[(n >> 12) as usize & 63] as char);
        out.push(if chunk.len() > 1 {
            A[(n >> 6) as usize & 63] as char
        } else {
            '='
        });
        out.push(if chunk.len() > 2 {
            A[n as usize & 63] as char
        } else {
            '='
        });
    }
    out
}

/// Renders the scene to SVG text (starts with `<svg`).
pub(crate) fn render(scene: &Scene) -> Result<String, PlotError> {
    let mut o = String::new();
    let (w, h) = (scene.width, scene.height);
    // `write!` into a String cannot fail; results are ignored with `let _`.
    let _ = writeln!(
        o,
        "<svg xmlns=\"http://www.w3.org/2000/svg\" xmlns:xlink=\"http://www.w3.org/1999/xlink\" \
         version=\"1.1\" width=\"{w}\" height=\"{h}\" viewBox=\"0 0 {w} {h}\">"
    );
    let (cx, cy, cw, ch) = scene.clip;
    let _ = writeln!(
        o,
        "<defs><clipPath id=\"plot-area\"><rect x=\"{cx:.1}\" y=\"{cy:.1}\" width=\"{cw:.1}\" \
         height=\"{ch:.1}\"/></clipPath></defs>"
    );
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
                let fill = fill.map_or("none".to_string(), rgb);
                let stroke = stroke.map_or(String::new(), |(c, sw)| {
                    format!(" stroke=\"{}\" stroke-width=\"{sw:.2}\"", c.hex())
                });
                let _ = writeln!(
                    o,
                    "<rect x=\"{x:.2}\" y=\"{y:.2}\" width=\"{w:.2}\" height=\"{h:.2}\" \
                     fill=\"{fill}\"{stroke}/>"
                );
            }
            Prim::Polyline {
                pts,
                color,
                width,
                dash,
                clip,
            } => {
                if pts.len() < 2 {
                    continue;
                }
                let mut points = String::with_capacity(pts.len() * 14);
                for (i, p) in pts.iter().enumerate() {
                    if i > 0 {
                        points.push(' ');
                    }
                    let _ = write!(points, "{:.2},{:.2}", p.0, p.1);
                }
                let dash = dash.as_ref().map_or(String::new(), |d| {
                    let v: Vec<String> = d.iter().map(|x| format!("{x:.1}")).collect();
                    format!(" stroke-dasharray=\"{}\"", v.join(","))
                });
                let clip = if *clip {
                    " clip-path=\"url(#plot-area)\""
                } else {
                    ""
                };
                let _ = writeln!(
                    o,
                    "<polyline points=\"{points}\" fill=\"none\" stroke=\"{}\" \
                     stroke-width=\"{width:.2}\" stroke-linejoin=\"round\"{dash}{clip}/>",
                    color.hex()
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
            } => {
                let anchor = match anchor {
                    Anchor::Start => "start",
                    Anchor::Middle => "middle",
                    Anchor::End => "end",
                };
                // Monospace at 10·scale px: advance ≈ 0.6 em = 6·scale px and cap height
                // ≈ 7·scale px, the metrics of the bitmap font.
                let size = 10 * scale;
                let rot = if *vertical {
                    format!(" transform=\"rotate(-90 {x:.2} {y:.2})\"")
                } else {
                    String::new()
                };
                let _ = writeln!(
                    o,
                    "<text x=\"{x:.2}\" y=\"{y:.2}\" font-family=\"DejaVu Sans Mono, Menlo, \
                     Consolas, monospace\" font-size=\"{size}\" text-anchor=\"{anchor}\" \
                     dominant-baseline=\"central\" fill=\"{}\" textLength=\"{}\" \
                     lengthAdjust=\"spacingAndGlyphs\"{rot}>{}</text>",
                    color.hex(),
                    font::text_width(text, *scale),
                    esc(text)
                );
            }
            Prim::Image { x, y, w, h, rgba } => {
                let size = tiny_skia::IntSize::from_wh(*w, *h);
                let Some(pm) = size.and_then(|s| tiny_skia::Pixmap::from_vec(rgba.clone(), s))
                else {
                    continue;
                };
                let png = pm.encode_png().map_err(|e| PlotError::Png(e.to_string()))?;
                let data = base64(&png);
                let _ = writeln!(
                    o,
                    "<image x=\"{x}\" y=\"{y}\" width=\"{w}\" height=\"{h}\" \
                     preserveAspectRatio=\"none\" style=\"image-rendering:pixelated\" \
                     xlink:href=\"data:image/png;base64,{data}\"/>"
                );
            }
        }
    }
    o.push_str("</svg>\n");
    Ok(o)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn base64_rfc4648_vectors() {
        assert_eq!(base64(b""), "");
        assert_eq!(base64(b"f"), "Zg==");
        assert_eq!(base64(b"fo"), "Zm8=");
        assert_eq!(base64(b"foo"), "Zm9v");
        assert_eq!(base64(b"foobar"), "Zm9vYmFy");
    }

    #[test]
    fn escapes_markup() {
        assert_eq!(esc("a<b & \"c\""), "a&lt;b &amp; &quot;c&quot;");
    }
}
