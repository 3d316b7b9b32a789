//! Colour maps as 256-entry tables (sRGB, gamma space, as egui draws): viridis and turbo for
//! magnitudes, a blue-white-red diverging map for signed values, a categorical palette.

/// A colour map.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum ColorMap {
    /// Perceptually uniform, dark blue to yellow.
    Viridis,
    /// Rainbow-like but smooth (Google's turbo).
    Turbo,
    /// Blue - white - red, for signed values centred on zero (Moreland's cool-warm).
    CoolWarm,
    /// Ten distinct colours, repeating (categories such as the material).
    Categorical,
}

/// Entries of a table.
pub const LUT_SIZE: usize = 256;

const TABLEAU10: [[u8; 3]; 10] = [
    [31, 119, 180],
    [255, 127, 14],
    [44, 160, 44],
    [214, 39, 40],
    [148, 103, 189],
    [140, 86, 75],
    [227, 119, 194],
    [127, 127, 127],
    [188, 189, 34],
    [23, 190, 207],
];

const COOLWARM: [[f32; 3]; 5] =
    [[59.0, 76.0, 192.0], [141.0, 176.0, 254.0], [221.0, 221.0, 221.0], [244.0, 154.0, 123.0], [180.0, 4.0, 38.0]];

impl ColorMap {
    /// Every map, in menu order.
    pub const ALL: [ColorMap; 4] = [ColorMap::Viridis, ColorMap::Turbo, ColorMap::CoolWarm, ColorMap::Categorical];

    /// Menu name.
    pub fn name(self) -> &'static str {
        match self {
            ColorMap::Viridis => "viridis",
            ColorMap::Turbo => "turbo",
            ColorMap::CoolWarm => "cool-warm (diverging)",
            ColorMap::Categorical => "categorical",
        }
    }

    /// Colour at t in [0, 1] as sRGB components in [0, 1].
    pub fn at(self, t: f32) -> [f32; 3] {
        let t = t.clamp(0.0, 1.0);
        let poly = |c: &[f32]| c.iter().rev().fold(0.0, |acc, &k| acc * t + k);
        let rgb = match self {
            // Polynomial fits of the published tables (max error ~ 1/255).
            ColorMap::Viridis => [
                poly(&[0.277_727_3, 0.105_093_04, -0.330_861_8, -4.634_230_5, 6.228_27, 4.776_385, -5.435_456]),
                poly(&[0.005_407_344, 1.404_613_5, 0.214_847_56, -5.799_101, 14.179_933, -13.745_145, 4.645_852_7]),
                poly(&[0.334_099_8, 1.384_590_2, 0.095_095_16, -19.332_441, 56.690_55, -65.353_03, 26.312_435]),
            ],
            ColorMap::Turbo => [
                poly(&[0.135_721_38, 4.615_392_6, -42.660_32, 132.131_08, -152.942_4, 59.286_38]),
                poly(&[0.091_402_61, 2.194_188_4, 4.842_966_6, -14.185_033, 4.277_298_5, 2.829_566]),
                poly(&[0.106_673_3, 12.641_946, -60.582_05, 110.362_77, -89.903_11, 27.348_25]),
            ],
            ColorMap::CoolWarm => {
                let x = t * (COOLWARM.len() - 1) as f32;
                let k = (x.floor() as usize).min(COOLWARM.len() - 2);
                let f = x - k as f32;
                let (a, b) = (COOLWARM[k], COOLWARM[k + 1]);
                std::array::from_fn(|c| (a[c] + f * (b[c] - a[c])) / 255.0)
            }
            ColorMap::Categorical => {
                let k = ((t * (LUT_SIZE - 1) as f32).round() as usize) % TABLEAU10.len();
                TABLEAU10[k].map(|c| c as f32 / 255.0)
            }
        };
        rgb.map(|c| c.clamp(0.0, 1.0))
    }

    /// The table: entry k is the colour of t = k / 255.
    pub fn table(self) -> [[f32; 4]; LUT_SIZE] {
        std::array::from_fn(|k| {
            let [r, g, b] = self.at(k as f32 / (LUT_SIZE - 1) as f32);
            [r, g, b, 1.0]
        })
    }

    /// The colour at t as an egui colour (legend).
    pub fn color32(self, t: f32) -> eframe::egui::Color32 {
        let [r, g, b] = self.at(t);
        eframe::egui::Color32::from_rgb((r * 255.0) as u8, (g * 255.0) as u8, (b * 255.0) as u8)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn maps_end_where_the_published_ones_do() {
        let close = |a: [f32; 3], b: [u8; 3]| a.iter().zip(b).all(|(x, y)| (x * 255.0 - y as f32).abs() < 4.0);
        assert!(close(ColorMap::Viridis.at(0.0), [68, 1, 84]), "{:?}", ColorMap::Viridis.at(0.0));
        assert!(close(ColorMap::Viridis.at(1.0), [253, 231, 37]), "{:?}", ColorMap::Viridis.at(1.0));
        assert!(close(ColorMap::Turbo.at(0.0), [35, 23, 27]), "{:?}", ColorMap::Turbo.at(0.0));
        assert!(close(ColorMap::CoolWarm.at(0.5), [221, 221, 221]));
        assert!(close(ColorMap::CoolWarm.at(0.0), [59, 76, 192]));
    }

    #[test]
    fn categorical_entries_are_the_palette_in_order() {
        let t = ColorMap::Categorical.table();
        assert_eq!(t[0][..3], [31.0 / 255.0, 119.0 / 255.0, 180.0 / 255.0]);
        assert_eq!(t[1][..3], [1.0, 127.0 / 255.0, 14.0 / 255.0]);
        assert_eq!(t[10], t[0]);
    }
}
