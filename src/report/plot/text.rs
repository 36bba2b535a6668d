//! Text for the pictures: a backend wrapper that measures every string with the
//! embedded DejaVu Sans and, for bitmaps, rasterises it with `ab_glyph`.
//!
//! plotters' own ab_glyph path drops each glyph's side bearing (uneven letter
//! spacing) and places the baseline by half the font size; this wrapper lays the
//! glyphs out at their advances and kerning. Sizes and anchors follow plotters'
//! SVG backend, which writes `font-size = size / 1.24` and shifts the baseline by
//! `dy` = 0.76 em (top), 0.5 ex (centre) or −0.5 ex (bottom), so the SVG and the
//! PNG are laid out alike.

use ab_glyph::{point, Font, FontRef, PxScale, ScaleFont};
use plotters_backend::text_anchor::{HPos, VPos};
use plotters_backend::{
    BackendColor, BackendCoord, BackendStyle, BackendTextStyle, DrawingBackend, DrawingErrorKind,
};

/// `inner` with text measured by `font`, and drawn by it when `raster`
/// (else handed to `inner`, e.g. as SVG `<text>`).
pub struct Typeset<B> {
    inner: B,
    font: FontRef<'static>,
    raster: bool,
}

impl<B: DrawingBackend> Typeset<B> {
    /// Wrap `inner`; `raster` for pixel backends.
    pub fn new(inner: B, font: FontRef<'static>, raster: bool) -> Self {
        Typeset {
            inner,
            font,
            raster,
        }
    }

    /// The scale whose em is `size / 1.24` pixels (plotters' SVG convention).
    fn scale(&self, size: f64) -> PxScale {
        let em = (size / 1.24) as f32;
        let per_em = self.font.units_per_em().unwrap_or(2048.0);
        PxScale::from(em * self.font.height_unscaled() / per_em)
    }

    /// Advance width of `text` in pixels (with kerning) at `scale`.
    fn width(&self, text: &str, scale: PxScale) -> f32 {
        let f = self.font.as_scaled(scale);
        let mut prev = None;
        let mut w = 0.0;
        for c in text.chars() {
            let id = f.glyph_id(c);
            w += prev.map_or(0.0, |p| f.kern(p, id)) + f.h_advance(id);
            prev = Some(id);
        }
        w
    }

    /// The x-height in pixels at `scale` (the top of `x`; half an em if it has none).
    fn x_height(&self, scale: PxScale) -> f32 {
        let f = self.font.as_scaled(scale);
        let x = f
            .glyph_id('x')
            .with_scale_and_position(scale, point(0.0, 0.0));
        f.outline_glyph(x)
            .map_or(0.5 * scale.y, |o| -o.px_bounds().min.y)
    }
}

impl<B: DrawingBackend> DrawingBackend for Typeset<B> {
    type ErrorType = B::ErrorType;

    fn get_size(&self) -> (u32, u32) {
        self.inner.get_size()
    }
    fn ensure_prepared(&mut self) -> Result<(), DrawingErrorKind<B::ErrorType>> {
        self.inner.ensure_prepared()
    }
    fn present(&mut self) -> Result<(), DrawingErrorKind<B::ErrorType>> {
        self.inner.present()
    }
    fn draw_pixel(
        &mut self,
        p: BackendCoord,
        c: BackendColor,
    ) -> Result<(), DrawingErrorKind<B::ErrorType>> {
        self.inner.draw_pixel(p, c)
    }
    fn draw_line<S: BackendStyle>(
        &mut self,
        from: BackendCoord,
        to: BackendCoord,
        style: &S,
    ) -> Result<(), DrawingErrorKind<B::ErrorType>> {
        self.inner.draw_line(from, to, style)
    }
    fn draw_rect<S: BackendStyle>(
        &mut self,
        a: BackendCoord,
        b: BackendCoord,
        style: &S,
        fill: bool,
    ) -> Result<(), DrawingErrorKind<B::ErrorType>> {
        self.inner.draw_rect(a, b, style, fill)
    }
    fn draw_path<S: BackendStyle, I: IntoIterator<Item = BackendCoord>>(
        &mut self,
        path: I,
        style: &S,
    ) -> Result<(), DrawingErrorKind<B::ErrorType>> {
        self.inner.draw_path(path, style)
    }
    fn draw_circle<S: BackendStyle>(
        &mut self,
        centre: BackendCoord,
        radius: u32,
        style: &S,
        fill: bool,
    ) -> Result<(), DrawingErrorKind<B::ErrorType>> {
        self.inner.draw_circle(centre, radius, style, fill)
    }
    fn fill_polygon<S: BackendStyle, I: IntoIterator<Item = BackendCoord>>(
        &mut self,
        vert: I,
        style: &S,
    ) -> Result<(), DrawingErrorKind<B::ErrorType>> {
        self.inner.fill_polygon(vert, style)
    }
    fn blit_bitmap(
        &mut self,
        pos: BackendCoord,
        size: (u32, u32),
        src: &[u8],
    ) -> Result<(), DrawingErrorKind<B::ErrorType>> {
        self.inner.blit_bitmap(pos, size, src)
    }

    /// Width = advances with kerning; height = the font's ascent − descent.
    fn estimate_text_size<S: BackendTextStyle>(
        &self,
        text: &str,
        style: &S,
    ) -> Result<(u32, u32), DrawingErrorKind<B::ErrorType>> {
        let scale = self.scale(style.size());
        let f = self.font.as_scaled(scale);
        let h = f.ascent() - f.descent();
        Ok((self.width(text, scale).ceil() as u32, h.ceil() as u32))
    }

    fn draw_text<S: BackendTextStyle>(
        &mut self,
        text: &str,
        style: &S,
        pos: BackendCoord,
    ) -> Result<(), DrawingErrorKind<B::ErrorType>> {
        if !self.raster {
            return self.inner.draw_text(text, style, pos);
        }
        let colour = style.color();
        if colour.alpha == 0.0 {
            return Ok(());
        }
        let scale = self.scale(style.size());
        let em = style.size() as f32 / 1.24;
        let anchor = style.anchor();
        let u0 = match anchor.h_pos {
            HPos::Left => 0.0,
            HPos::Center => -0.5 * self.width(text, scale),
            HPos::Right => -self.width(text, scale),
        };
        let baseline = match anchor.v_pos {
            VPos::Top => 0.76 * em,
            VPos::Center => 0.5 * self.x_height(scale),
            VPos::Bottom => -0.5 * self.x_height(scale),
        };
        let turn = style.transform();
        let f = self.font.as_scaled(scale);
        let (mut caret, mut prev) = (u0, None);
        let mut pixels = Vec::new();
        for c in text.chars() {
            let id = f.glyph_id(c);
            caret += prev.map_or(0.0, |p| f.kern(p, id));
            let glyph = id.with_scale_and_position(scale, point(caret, baseline));
            if let Some(outline) = f.outline_glyph(glyph) {
                let b = outline.px_bounds();
                outline.draw(|x, y, cover| {
                    let (u, v) = (b.min.x as i32 + x as i32, b.min.y as i32 + y as i32);
                    pixels.push((turn.transform(u, v), cover));
                });
            }
            caret += f.h_advance(id);
            prev = Some(id);
        }
        for ((dx, dy), cover) in pixels {
            let alpha = colour.alpha * f64::from(cover.clamp(0.0, 1.0));
            let c = BackendColor {
                alpha,
                rgb: colour.rgb,
            };
            self.inner.draw_pixel((pos.0 + dx, pos.1 + dy), c)?;
        }
        Ok(())
    }
}
