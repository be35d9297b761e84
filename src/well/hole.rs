//! The hole's diameter along its measured depth: intervals from the top
//! down (casing, then open hole), the last one reaching on below.

/// Hole diameter per depth interval.
#[derive(Debug, Clone, PartialEq)]
pub struct Hole {
    /// Bottom measured depth (m) of each interval but the last, increasing.
    pub bottoms: Vec<f64>,
    /// Diameter (m) of each interval: one more than `bottoms`.
    pub diameters: Vec<f64>,
}

impl Hole {
    /// A hole of one diameter.
    pub fn uniform(diameter: f64) -> Hole {
        Hole {
            bottoms: Vec::new(),
            diameters: vec![diameter],
        }
    }

    /// The diameter at measured depth `md` (a depth on an interval's bottom
    /// belongs to that interval).
    pub fn diameter(&self, md: f64) -> f64 {
        let i = self.bottoms.partition_point(|b| *b < md);
        self.diameters[i.min(self.diameters.len() - 1)]
    }

    /// The smallest diameter over [top, bottom].
    pub fn smallest(&self, top: f64, bottom: f64) -> f64 {
        let first = self.bottoms.partition_point(|b| *b < top);
        let last = self.bottoms.partition_point(|b| *b < bottom);
        self.diameters[first..=last.min(self.diameters.len() - 1)]
            .iter()
            .copied()
            .fold(f64::INFINITY, f64::min)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn intervals_hold_their_bottom_and_the_last_goes_on() {
        let h = Hole {
            bottoms: vec![800.0],
            diameters: vec![0.2244, 0.2159],
        };
        assert_eq!(h.diameter(0.0), 0.2244);
        assert_eq!(h.diameter(800.0), 0.2244);
        assert_eq!(h.diameter(800.1), 0.2159);
        assert_eq!(h.diameter(5000.0), 0.2159);
        assert_eq!(h.smallest(0.0, 700.0), 0.2244);
        assert_eq!(h.smallest(700.0, 900.0), 0.2159);
    }
}
