//! NAO V4/V5 constants, defined once for the whole project.
//!
//! Sources: Aldebaran's NAO H25 V4/V5 documentation (links, joints, cameras) and the ros-naoqi
//! URDF (except [`HAND_CONTACT_RADIUS`], devdraw's). Lengths in metres, angles in radians, speeds in
//! rad/s. Python reads these through `devdraw.nao`: the binding exports [`constants`] as a dict
//! and `python/devdraw/nao.py` gives each a type; nothing else in the project may restate them.

/// Degrees to radians, for the tables below that Aldebaran publishes in degrees.
const fn deg(d: f64) -> f64 {
    d * std::f64::consts::PI / 180.0
}

/// Defines the constants and [`constants`], the list of all of them by name, from one text:
/// each constant is written once, and the binding exports that list (no name or value restated).
macro_rules! nao_constants {
    ($($(#[$meta:meta])* pub const $name:ident: $ty:ty = $value:expr;)*) => {
        $($(#[$meta])* pub const $name: $ty = $value;)*

        /// Every constant above, by its Rust name: what `devdraw.nao` exports.
        pub fn constants() -> Vec<(&'static str, Constant)> {
            vec![$((stringify!($name), Constant::from(&$name))),*]
        }
    };
}

/// A constant's value, by kind, for the binding.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Constant {
    /// A length, angle or speed.
    Number(f64),
    /// A position or other vector.
    Vector(&'static [f64]),
    /// Integer sizes (pixels).
    Size(&'static [usize]),
    /// Joint limits by joint name.
    Limits(&'static [JointLimit]),
    /// Rows of a table.
    Table(&'static [[f64; 3]]),
}

impl From<&'static f64> for Constant {
    fn from(v: &'static f64) -> Self {
        Constant::Number(*v)
    }
}

impl<const N: usize> From<&'static [f64; N]> for Constant {
    fn from(v: &'static [f64; N]) -> Self {
        Constant::Vector(v)
    }
}

impl<const N: usize> From<&'static [usize; N]> for Constant {
    fn from(v: &'static [usize; N]) -> Self {
        Constant::Size(v)
    }
}

impl<const N: usize> From<&'static [JointLimit; N]> for Constant {
    fn from(v: &'static [JointLimit; N]) -> Self {
        Constant::Limits(v)
    }
}

impl<const N: usize> From<&'static [[f64; 3]; N]> for Constant {
    fn from(v: &'static [[f64; 3]; N]) -> Self {
        Constant::Table(v)
    }
}

nao_constants! {
    /// Shoulder joint centres are this far to each side of the torso frame's origin (y axis).
    pub const SHOULDER_OFFSET_Y: f64 = 0.098;
    /// Shoulder joint centres are this far above the torso frame's origin (z axis).
    pub const SHOULDER_OFFSET_Z: f64 = 0.100;
    /// Upper arm length, shoulder to elbow, along the arm.
    pub const UPPER_ARM_LENGTH: f64 = 0.105;
    /// Sideways offset of the elbow from the upper arm's axis.
    pub const ELBOW_OFFSET_Y: f64 = 0.015;
    /// Lower arm length, elbow to wrist.
    pub const LOWER_ARM_LENGTH: f64 = 0.05595;
    /// Wrist to the hand frame.
    pub const HAND_OFFSET_X: f64 = 0.05775;
    /// Neck (HeadYaw axis) above the torso frame's origin.
    pub const NECK_OFFSET_Z: f64 = 0.1265;

    /// Top camera, in the head frame (forehead): position (x, y, z).
    pub const TOP_CAMERA_POSITION: [f64; 3] = [0.05871, 0.0, 0.06364];
    /// Top camera pitch relative to the head frame (positive looks down).
    pub const TOP_CAMERA_PITCH: f64 = deg(1.2);
    /// Bottom camera (the "mouth"), in the head frame: position (x, y, z).
    pub const BOTTOM_CAMERA_POSITION: [f64; 3] = [0.05071, 0.0, 0.01774];
    /// Bottom camera pitch relative to the head frame.
    pub const BOTTOM_CAMERA_PITCH: f64 = deg(39.7);
    /// Horizontal field of view of either camera.
    pub const CAMERA_HFOV: f64 = deg(60.9);
    /// Vertical field of view of either camera.
    pub const CAMERA_VFOV: f64 = deg(47.6);
    /// The image size paper 2 uses (QQVGA): width, height in pixels.
    pub const CAMERA_RESOLUTION: [usize; 2] = [160, 120];

    /// No-load speed of the ShoulderRoll and ElbowRoll motors.
    pub const ROLL_JOINT_MAX_SPEED: f64 = 7.19;
    /// Sustained speeds are about this fraction of the no-load speed.
    pub const SUSTAINED_SPEED_FRACTION: f64 = 0.75;

    /// Radius of the NAO hand's contact circle in paper 2's world (half the hand's thickness).
    /// devdraw's value: Aldebaran's documentation gives no such number.
    pub const HAND_CONTACT_RADIUS: f64 = 0.018;

    /// Joint limits of the joints devdraw drives. Left roll limits mirror the right ones.
    pub const JOINT_LIMITS: [JointLimit; 10] = [
        limit("HeadYaw", -119.5, 119.5),
        limit("HeadPitch", -38.5, 29.5),
        limit("LShoulderPitch", -119.5, 119.5),
        limit("LShoulderRoll", -18.0, 76.0),
        limit("LElbowYaw", -119.5, 119.5),
        limit("LElbowRoll", -88.5, -2.0),
        limit("RShoulderPitch", -119.5, 119.5),
        limit("RShoulderRoll", -76.0, 18.0),
        limit("RElbowYaw", -119.5, 119.5),
        limit("RElbowRoll", 2.0, 88.5),
    ];

    /// HeadPitch limits depend on HeadYaw (the head would hit the shoulders): rows of
    /// (HeadYaw, HeadPitch min, HeadPitch max) in degrees, from Aldebaran's joint documentation;
    /// limits between rows are linear interpolations.
    pub const HEAD_PITCH_LIMITS_DEG: [[f64; 3]; 13] = [
        [-119.52, -25.73, 18.91],
        [-87.49, -18.91, 11.46],
        [-62.45, -24.64, 17.19],
        [-51.74, -27.50, 18.91],
        [-43.32, -31.40, 21.20],
        [-27.85, -38.50, 24.18],
        [0.0, -38.50, 29.51],
        [27.85, -38.50, 24.18],
        [43.32, -31.40, 21.20],
        [51.74, -27.50, 18.91],
        [62.45, -24.64, 17.19],
        [87.49, -18.91, 11.46],
        [119.52, -25.73, 18.91],
    ];
}

/// A joint's range (min, max) in radians.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointLimit {
    /// Aldebaran's joint name.
    pub name: &'static str,
    /// Lower limit, radians.
    pub min: f64,
    /// Upper limit, radians.
    pub max: f64,
}

const fn limit(name: &'static str, min_deg: f64, max_deg: f64) -> JointLimit {
    JointLimit {
        name,
        min: deg(min_deg),
        max: deg(max_deg),
    }
}

/// The right arm's planar joints (RShoulderRoll, RElbowRoll), taken from [`JOINT_LIMITS`].
pub const RIGHT_ROLL_LIMITS: [JointLimit; 2] = [JOINT_LIMITS[7], JOINT_LIMITS[9]];
/// The left arm's planar joints (LShoulderRoll, LElbowRoll), taken from [`JOINT_LIMITS`].
pub const LEFT_ROLL_LIMITS: [JointLimit; 2] = [JOINT_LIMITS[3], JOINT_LIMITS[5]];

/// The limit of a joint by Aldebaran's name, if devdraw knows it.
pub fn joint_limit(name: &str) -> Option<JointLimit> {
    JOINT_LIMITS.iter().copied().find(|l| l.name == name)
}

/// HeadPitch (min, max) in radians allowed at a given HeadYaw (radians), interpolated linearly
/// in the table above; yaw is clamped to the table's range.
pub fn head_pitch_limits(head_yaw: f64) -> (f64, f64) {
    let y = head_yaw.to_degrees();
    let rows = &HEAD_PITCH_LIMITS_DEG;
    let last = rows.len() - 1;
    if y <= rows[0][0] {
        return (deg(rows[0][1]), deg(rows[0][2]));
    }
    if y >= rows[last][0] {
        return (deg(rows[last][1]), deg(rows[last][2]));
    }
    for w in rows.windows(2) {
        let (a, b) = (w[0], w[1]);
        if y <= b[0] {
            let f = (y - a[0]) / (b[0] - a[0]);
            return (deg(a[1] + f * (b[1] - a[1])), deg(a[2] + f * (b[2] - a[2])));
        }
    }
    (deg(rows[last][1]), deg(rows[last][2]))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn roll_limits_mirror() {
        for (l, r) in [
            ("LShoulderRoll", "RShoulderRoll"),
            ("LElbowRoll", "RElbowRoll"),
        ] {
            let (l, r) = (
                joint_limit(l).expect("left"),
                joint_limit(r).expect("right"),
            );
            assert!((l.min + r.max).abs() < 1e-12 && (l.max + r.min).abs() < 1e-12);
        }
    }

    #[test]
    fn the_exported_list_holds_every_constant_once() {
        let all = constants();
        let mut names: Vec<_> = all.iter().map(|(n, _)| *n).collect();
        names.sort_unstable();
        names.dedup();
        assert_eq!(names.len(), all.len());
        let get = |name: &str| all.iter().find(|(n, _)| *n == name).map(|(_, c)| *c);
        assert_eq!(
            get("UPPER_ARM_LENGTH"),
            Some(Constant::Number(UPPER_ARM_LENGTH))
        );
        assert_eq!(get("CAMERA_RESOLUTION"), Some(Constant::Size(&[160, 120])));
        assert_eq!(get("JOINT_LIMITS"), Some(Constant::Limits(&JOINT_LIMITS)));
        assert_eq!(
            get("HEAD_PITCH_LIMITS_DEG"),
            Some(Constant::Table(&HEAD_PITCH_LIMITS_DEG))
        );
        assert_eq!(all.len(), 19);
    }

    #[test]
    fn head_pitch_table_is_symmetric_and_interpolates() {
        let (lo0, hi0) = head_pitch_limits(0.0);
        assert!((lo0 - deg(-38.5)).abs() < 1e-12 && (hi0 - deg(29.51)).abs() < 1e-12);
        for yaw in [-1.5, -0.7, -0.2, 0.3, 1.1, 2.0] {
            let (a, b) = head_pitch_limits(yaw);
            let (c, d) = head_pitch_limits(-yaw);
            assert!((a - c).abs() < 1e-12 && (b - d).abs() < 1e-12);
            assert!(a < b);
        }
        let mid = head_pitch_limits(deg(13.925)).1;
        assert!((mid - deg((29.51 + 24.18) / 2.0)).abs() < 1e-9);
    }
}
