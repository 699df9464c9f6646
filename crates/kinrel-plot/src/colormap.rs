//! The viridis colour map (van der Walt & Smith, 2015), as an own 52-node table.
//!
//! Viridis is perceptually uniform (its lightness rises linearly in CAM02-UCS), reads in grey
//! print and by viewers with the common colour-vision deficiencies. The nodes below are the
//! published 256-entry viridis table (released CC0 by its authors) sampled at every fifth
//! entry, i.e. at t = k/51 for k = 0..=51, each channel rounded to 8 bits; between nodes the
//! map is linear in sRGB. The largest difference to the full table is one or two 8-bit steps.

/// An 8-bit sRGB colour.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Rgb {
    /// Red, 0–255.
    pub r: u8,
    /// Green, 0–255.
    pub g: u8,
    /// Blue, 0–255.
    pub b: u8,
}

impl Rgb {
    /// Builds a colour from its three 8-bit channels.
    pub const fn new(r: u8, g: u8, b: u8) -> Self {
        Self { r, g, b }
    }
}

impl From<Rgb> for plotters::style::RGBColor {
    fn from(c: Rgb) -> Self {
        plotters::style::RGBColor(c.r, c.g, c.b)
    }
}

/// Viridis nodes at t = k/51 (dark purple at 0, yellow at 1).
const VIRIDIS: [(u8, u8, u8); 52] = [
    (68, 1, 84),
    (70, 8, 92),
    (71, 16, 99),
    (72, 23, 105),
    (72, 29, 111),
    (72, 36, 117),
    (71, 42, 122),
    (70, 48, 126),
    (69, 55, 129),
    (67, 61, 132),
    (65, 66, 135),
    (63, 72, 137),
    (61, 78, 138),
    (58, 83, 139),
    (56, 89, 140),
    (53, 94, 141),
    (51, 99, 141),
    (49, 104, 142),
    (46, 109, 142),
    (44, 113, 142),
    (42, 118, 142),
    (41, 123, 142),
    (39, 128, 142),
    (37, 132, 142),
    (35, 137, 142),
    (33, 142, 141),
    (32, 146, 140),
    (31, 151, 139),
    (30, 156, 137),
    (31, 161, 136),
    (33, 165, 133),
    (36, 170, 131),
    (40, 174, 128),
    (46, 179, 124),
    (53, 183, 121),
    (61, 188, 116),
    (70, 192, 111),
    (80, 196, 106),
    (90, 200, 100),
    (101, 203, 94),
    (112, 207, 87),
    (124, 210, 80),
    (137, 213, 72),
    (149, 216, 64),
    (162, 218, 55),
    (176, 221, 47),
    (189, 223, 38),
    (202, 225, 31),
    (216, 226, 25),
    (229, 228, 25),
    (241, 229, 29),
    (253, 231, 37),
];

/// The viridis colour at position `t` of the map (0 = low end, 1 = high end).
///
/// Linear interpolation in sRGB between the 52 nodes of the table (van der Walt & Smith, 2015,
/// matplotlib's default colour map); `t` outside [0, 1] is clamped and NaN maps to the low end,
/// so the function is total. Node colours are returned exactly at t = k/51.
pub fn viridis(t: f64) -> Rgb {
    let t = if t.is_nan() { 0.0 } else { t.clamp(0.0, 1.0) };
    let last = VIRIDIS.len() - 1;
    let pos = t * last as f64;
    let k = (pos.floor() as usize).min(last - 1);
    let w = pos - k as f64;
    let (a, b) = (VIRIDIS[k], VIRIDIS[k + 1]);
    let mix = |p: u8, q: u8| -> u8 { (f64::from(p) + w * (f64::from(q) - f64::from(p))).round() as u8 };
    Rgb::new(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Reference: the published viridis end points #440154 and #FDE725 and its entry 128/255
    /// (0.128729, 0.563265, 0.551229) → (33, 144, 141) after 8-bit rounding; the node spacing
    /// puts t = 128/255 between nodes 25 and 26, so allow one 8-bit step.
    #[test]
    fn end_points_and_middle_match_published_viridis() {
        assert_eq!(viridis(0.0), Rgb::new(0x44, 0x01, 0x54));
        assert_eq!(viridis(1.0), Rgb::new(0xFD, 0xE7, 0x25));
        let mid = viridis(128.0 / 255.0);
        for (got, want) in [(mid.r, 33), (mid.g, 144), (mid.b, 141)] {
            assert!(i32::from(got).abs_diff(want) <= 1, "{mid:?}");
        }
    }

    /// Reference: clamping rule of the doc comment (outside [0, 1] → end colours, NaN → low end).
    #[test]
    fn out_of_range_is_clamped() {
        assert_eq!(viridis(-3.0), viridis(0.0));
        assert_eq!(viridis(7.0), viridis(1.0));
        assert_eq!(viridis(f64::NAN), viridis(0.0));
    }

    /// Reference: viridis' defining property, monotone lightness; with sRGB as proxy the sum
    /// 0.299 R + 0.587 G + 0.114 B (Rec. 601 luma) must rise strictly along the table.
    #[test]
    fn luma_rises_monotonically() {
        let luma = |c: Rgb| 0.299 * f64::from(c.r) + 0.587 * f64::from(c.g) + 0.114 * f64::from(c.b);
        for k in 0..VIRIDIS.len() - 1 {
            let (a, b) = (VIRIDIS[k], VIRIDIS[k + 1]);
            assert!(luma(Rgb::new(b.0, b.1, b.2)) > luma(Rgb::new(a.0, a.1, a.2)), "node {k}");
        }
    }
}
