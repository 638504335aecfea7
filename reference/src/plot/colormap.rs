//! Colour maps for scalar fields: piecewise-linear interpolation between anchor colours.

use super::Color;

/// A colour map from a normalised value s ∈ [0, 1] to a colour.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Colormap {
    /// Sequential, perceptually uniform (matplotlib's viridis, S. van der Walt and N. Smith
    /// 2015, sampled at 11 anchors). For magnitudes (speed, pressure, |σ|).
    Viridis,
    /// Diverging blue–grey–red (K. Moreland, "Diverging color maps for scientific
    /// visualization", ISVC 2009, 5 anchors). For signed fields (vorticity, σ11); its default
    /// range is symmetric about 0.
    CoolWarm,
    /// Diverging purple–white–orange (ColorBrewer "PuOr", C. A. Brewer, M. Harrower,
    /// colorbrewer2.org, 2003; 5 anchors, purple for negative): a second signed field beside
    /// [`Colormap::CoolWarm`] (σ11 of the plate next to the vorticity of the fluid).
    PurpleOrange,
    /// Grey ramp from black to white.
    Grey,
}

const VIRIDIS: [(u8, u8, u8); 11] = [
    (68, 1, 84),
    (72, 36, 117),
    (65, 68, 135),
    (53, 95, 141),
    (42, 120, 142),
    (33, 145, 140),
    (34, 168, 132),
    (68, 191, 112),
    (122, 209, 81),
    (189, 223, 38),
    (253, 231, 37),
];

const PURPLE_ORANGE: [(u8, u8, u8); 5] = [
    (94, 60, 153),
    (178, 171, 210),
    (247, 247, 247),
    (253, 184, 99),
    (230, 97, 1),
];

const COOLWARM: [(u8, u8, u8); 5] = [
    (59, 76, 192),
    (141, 176, 254),
    (221, 221, 221),
    (244, 154, 123),
    (180, 4, 38),
];

impl Colormap {
    /// True for diverging maps (default range symmetric about zero).
    pub fn is_diverging(self) -> bool {
        matches!(self, Colormap::CoolWarm | Colormap::PurpleOrange)
    }

    /// The colour of s ∈ [0, 1] (clamped; NaN maps to 0).
    pub fn color(self, s: f64) -> Color {
        let s = if s.is_nan() { 0.0 } else { s.clamp(0.0, 1.0) };
        let anchors: &[(u8, u8, u8)] = match self {
            Colormap::Viridis => &VIRIDIS,
            Colormap::CoolWarm => &COOLWARM,
            Colormap::PurpleOrange => &PURPLE_ORANGE,
            Colormap::Grey => &[(0, 0, 0), (255, 255, 255)],
        };
        let x = s * (anchors.len() - 1) as f64;
        let i = (x.floor() as usize).min(anchors.len() - 2);
        let f = x - i as f64;
        let (a, b) = (anchors[i], anchors[i + 1]);
        let mix = |p: u8, q: u8| (p as f64 + f * (q as f64 - p as f64)).round() as u8;
        Color::rgb(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ends_and_middle() {
        assert_eq!(Colormap::Viridis.color(0.0), Color::rgb(68, 1, 84));
        assert_eq!(Colormap::Viridis.color(1.0), Color::rgb(253, 231, 37));
        assert_eq!(Colormap::Viridis.color(2.0), Color::rgb(253, 231, 37));
        assert_eq!(Colormap::CoolWarm.color(0.5), Color::rgb(221, 221, 221));
        assert_eq!(Colormap::Grey.color(0.5), Color::rgb(128, 128, 128));
        assert_eq!(Colormap::Grey.color(f64::NAN), Color::rgb(0, 0, 0));
    }
}
