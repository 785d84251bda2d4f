//! The pen tablet: a rectangular active area centred on the drawing-plane frame's origin.
use nalgebra::Vector2;

use crate::error::{check_finite, check_positive, ArmError};

/// Default active area along the frame's y axis (the robot's left–right), metres
/// (a small Wacom tablet: 147.2 × 92 mm).
pub const DEFAULT_TABLET_WIDTH: f64 = 0.1472;
/// Default active area along the frame's x axis (away from the robot), metres.
pub const DEFAULT_TABLET_HEIGHT: f64 = 0.092;
/// Default reading resolution: 0.01 mm counts.
pub const DEFAULT_TABLET_RESOLUTION: f64 = 1e-5;
/// Default proximity height: the tablet senses the pen up to this far above its surface
/// (an assumption; small pen tablets sense the pen 5–10 mm up).
pub const DEFAULT_PROXIMITY_HEIGHT: f64 = 0.005;

/// Per-frame tablet output: the quantised readings (`None` out of proximity) and the
/// in-proximity flags.
pub type Readings = (Vec<Option<[f64; 2]>>, Vec<bool>);

/// A pen tablet lying in the drawing plane, its active area centred on the frame's origin with
/// its edges along the axes: x ∈ [−height/2, height/2] (forward), y ∈ [−width/2, width/2]
/// (to the robot's left). The robot faces the tablet's long edge.
///
/// A reading exists only when the pen is *in proximity*: at most `proximity_height` above the
/// surface **and** over the active area (a tablet senses nothing outside it). Readings are
/// quantised to whole counts of `resolution`, counted from the corner (x_min, y_min).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PenTablet {
    width: f64,
    height: f64,
    resolution: f64,
    proximity_height: f64,
}

impl Default for PenTablet {
    fn default() -> Self {
        Self {
            width: DEFAULT_TABLET_WIDTH,
            height: DEFAULT_TABLET_HEIGHT,
            resolution: DEFAULT_TABLET_RESOLUTION,
            proximity_height: DEFAULT_PROXIMITY_HEIGHT,
        }
    }
}

impl PenTablet {
    /// A tablet with an active area `width` (along y) × `height` (along x), counts of
    /// `resolution`, sensing the pen up to `proximity_height` above the surface; all metres.
    /// Errors with `Config` unless all are finite and positive (proximity may be 0) and the
    /// resolution is no larger than the area.
    pub fn new(
        width: f64,
        height: f64,
        resolution: f64,
        proximity_height: f64,
    ) -> Result<Self, ArmError> {
        check_positive("tablet width", width, false)?;
        check_positive("tablet height", height, false)?;
        check_positive("tablet resolution", resolution, false)?;
        check_positive("tablet proximity_height", proximity_height, true)?;
        if resolution > width.min(height) {
            return Err(ArmError::Config(format!(
                "tablet resolution {resolution} m is larger than its active area \
                 ({width} × {height} m)"
            )));
        }
        Ok(Self {
            width,
            height,
            resolution,
            proximity_height,
        })
    }

    /// Extent along y (the robot's left–right), metres.
    pub fn width(&self) -> f64 {
        self.width
    }
    /// Extent along x (away from the robot), metres.
    pub fn height(&self) -> f64 {
        self.height
    }
    /// Size of one count, metres.
    pub fn resolution(&self) -> f64 {
        self.resolution
    }
    /// Highest pen tip above the surface that the tablet still senses, metres.
    pub fn proximity_height(&self) -> f64 {
        self.proximity_height
    }
    /// (x_min, x_max) of the active area, metres.
    pub fn x_range(&self) -> (f64, f64) {
        (-0.5 * self.height, 0.5 * self.height)
    }
    /// (y_min, y_max) of the active area, metres.
    pub fn y_range(&self) -> (f64, f64) {
        (-0.5 * self.width, 0.5 * self.width)
    }
    /// Area of the active area, m².
    pub fn area(&self) -> f64 {
        self.width * self.height
    }

    /// Whether `p` (tablet frame, metres) lies over the active area (edges included).
    pub fn contains(&self, p: Vector2<f64>) -> bool {
        p.x.abs() <= 0.5 * self.height && p.y.abs() <= 0.5 * self.width
    }

    /// Whether the tablet senses a pen tip at `p` that is `lift` metres above the surface.
    pub fn in_proximity(&self, p: Vector2<f64>, lift: f64) -> bool {
        lift <= self.proximity_height && self.contains(p)
    }

    /// `p` rounded to whole counts from the corner (x_min, y_min), kept inside the area.
    pub fn quantise(&self, p: Vector2<f64>) -> Vector2<f64> {
        let axis = |v: f64, extent: f64| {
            let last = (extent / self.resolution).floor();
            let counts = ((v + 0.5 * extent) / self.resolution)
                .round()
                .clamp(0.0, last);
            counts * self.resolution - 0.5 * extent
        };
        Vector2::new(axis(p.x, self.height), axis(p.y, self.width))
    }

    /// The tablet's reading of a pen tip at `p` (tablet frame, metres) `lift` metres above the
    /// surface: the quantised position when in proximity, otherwise `None`.
    /// Errors with `NonFinite` if `p` or `lift` is not finite.
    pub fn read(&self, p: Vector2<f64>, lift: f64) -> Result<Option<Vector2<f64>>, ArmError> {
        check_finite(|| "pen position and height".into(), &[p.x, p.y, lift])?;
        Ok(self.in_proximity(p, lift).then(|| self.quantise(p)))
    }

    /// [`PenTablet::contains`] of every row of `p`. Errors with `NonFinite` naming the row.
    pub fn contains_batch(&self, p: &[[f64; 2]]) -> Result<Vec<bool>, ArmError> {
        p.iter()
            .enumerate()
            .map(|(i, r)| {
                check_finite(|| format!("p[{i}]"), r)?;
                Ok(self.contains(Vector2::from(*r)))
            })
            .collect()
    }

    /// [`PenTablet::read`] of every frame; `lifts` is empty (pen on the surface) or one per
    /// frame. Returns (readings, in-proximity flags).
    pub fn read_batch(&self, pen: &[[f64; 2]], lifts: &[f64]) -> Result<Readings, ArmError> {
        if !lifts.is_empty() && lifts.len() != pen.len() {
            return Err(ArmError::Config(format!(
                "got {} pen heights for {} pen positions",
                lifts.len(),
                pen.len()
            )));
        }
        let mut readings = Vec::with_capacity(pen.len());
        let mut near = Vec::with_capacity(pen.len());
        for (i, p) in pen.iter().enumerate() {
            let lift = lifts.get(i).copied().unwrap_or(0.0);
            check_finite(|| format!("pen[{i}]"), &[p[0], p[1], lift])?;
            let r = self.read(Vector2::new(p[0], p[1]), lift)?;
            near.push(r.is_some());
            readings.push(r.map(|v| [v.x, v.y]));
        }
        Ok((readings, near))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_abs_diff_eq;

    #[test]
    fn readings_are_whole_counts_from_the_corner() {
        let t = PenTablet::default();
        let p = Vector2::new(0.012_345_678, -0.033_333_333);
        let r = t.read(p, 0.0).expect("finite").expect("inside");
        for (v, extent) in [(r.x, t.height()), (r.y, t.width())] {
            let counts = (v + 0.5 * extent) / t.resolution();
            assert_abs_diff_eq!(counts, counts.round(), epsilon = 1e-6);
        }
        assert!((r - p).abs().max() <= 0.5 * t.resolution() + 1e-12);
        assert_abs_diff_eq!(r.x, 0.01235, epsilon = 1e-12);
        assert_abs_diff_eq!(r.y, -0.03333, epsilon = 1e-12);
    }

    #[test]
    fn no_reading_outside_the_area_or_out_of_proximity() {
        let t = PenTablet::default();
        let (xmax, ymax) = (t.x_range().1, t.y_range().1);
        assert!(t.read(Vector2::new(xmax, ymax), 0.0).expect("ok").is_some());
        assert!(t
            .read(Vector2::new(xmax + 1e-6, 0.0), 0.0)
            .expect("ok")
            .is_none());
        assert!(t
            .read(Vector2::new(0.0, -ymax - 1e-6), 0.0)
            .expect("ok")
            .is_none());
        assert!(t
            .read(Vector2::zeros(), t.proximity_height())
            .expect("ok")
            .is_some());
        assert!(t
            .read(Vector2::zeros(), t.proximity_height() + 1e-6)
            .expect("ok")
            .is_none());
        assert!(matches!(
            t.read(Vector2::new(f64::NAN, 0.0), 0.0),
            Err(ArmError::NonFinite { .. })
        ));
    }

    #[test]
    fn quantised_edges_stay_inside() {
        // 0.1 / 0.03 is not a whole number of counts: the far edge rounds down, not out.
        let t = PenTablet::new(0.1, 0.1, 0.03, 0.0).expect("valid");
        let r = t.quantise(Vector2::new(0.05, 0.05));
        assert!(t.contains(r));
        assert_abs_diff_eq!(r.x, 0.09 - 0.05, epsilon = 1e-12);
    }

    #[test]
    fn bad_settings_are_config_errors() {
        assert!(matches!(
            PenTablet::new(-0.1, 0.1, 1e-5, 0.0),
            Err(ArmError::Config(_))
        ));
        assert!(matches!(
            PenTablet::new(0.1, 0.1, 0.2, 0.0),
            Err(ArmError::Config(_))
        ));
        assert!(matches!(
            PenTablet::new(0.1, f64::NAN, 1e-5, 0.0),
            Err(ArmError::Config(_))
        ));
    }
}
