//! The NAO arm as a planar 2R arm: forward and inverse kinematics, Jacobian, joint limits.
use std::f64::consts::TAU;
use std::fmt;
use std::str::FromStr;

use nalgebra::{Matrix2, Vector2};

use crate::error::{check_finite, ArmError};
use crate::nao::{self, JointLimit};
use crate::tablet::PenTablet;

/// Where the centre of the tablet's active area lies in the torso frame (x forward, y left),
/// metres: on the midline, 160 mm in front of the shoulders. This maximises the fraction of the
/// default tablet that each arm reaches (about 50 %, see the crate docs).
pub const DEFAULT_TABLET_CENTRE: [f64; 2] = [0.160, 0.0];

/// The most grid samples per side [`NaoArm::reach_fraction`] takes (10^8 points in all).
pub const MAX_REACH_SAMPLES: usize = 10_000;

/// Shoulder–elbow and forearm–hand lengths as one planar link each.
const HAND_LENGTH: f64 = nao::LOWER_ARM_LENGTH + nao::HAND_OFFSET_X;

/// Slack allowed when inverse kinematics lands a hair outside a limit through rounding, rad.
const LIMIT_SLACK: f64 = 1e-9;

/// Which arm.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Side {
    /// The right arm (RShoulderRoll, RElbowRoll), shoulder at y = −98 mm.
    Right,
    /// The left arm (LShoulderRoll, LElbowRoll), shoulder at y = +98 mm.
    Left,
}

impl Side {
    /// "right" or "left".
    pub fn name(self) -> &'static str {
        match self {
            Side::Right => "right",
            Side::Left => "left",
        }
    }

    /// The sign of the arm's side along the torso's y axis: −1 right, +1 left. Moving
    /// ShoulderRoll in this direction (times the angle) swings the arm away from the body.
    pub fn lateral(self) -> f64 {
        match self {
            Side::Right => -1.0,
            Side::Left => 1.0,
        }
    }

    /// The other arm.
    pub fn mirrored(self) -> Side {
        match self {
            Side::Right => Side::Left,
            Side::Left => Side::Right,
        }
    }
}

impl fmt::Display for Side {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Side {
    type Err = ArmError;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "right" => Ok(Side::Right),
            "left" => Ok(Side::Left),
            other => Err(ArmError::Config(format!(
                "side must be \"right\" or \"left\", got {other:?}"
            ))),
        }
    }
}

/// One NAO arm with a pen, reduced to a planar 2R arm in the drawing-plane (tablet) frame.
/// Joint vectors are (ShoulderRoll, ElbowRoll) in radians; positions are metres in the tablet
/// frame. See the crate docs for the geometry.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NaoArm {
    side: Side,
    pen_offset: Vector2<f64>,
    tablet_centre: Vector2<f64>,
    /// Shoulder joint centre in the tablet frame.
    shoulder: Vector2<f64>,
    /// Shoulder → elbow at ShoulderRoll = 0.
    upper: Vector2<f64>,
    /// Elbow → pen tip at ShoulderRoll + ElbowRoll = 0.
    hand: Vector2<f64>,
    limits: [JointLimit; 2],
}

fn rot(angle: f64) -> Matrix2<f64> {
    let (s, c) = angle.sin_cos();
    Matrix2::new(c, -s, s, c)
}

/// Rotation by +90°: d/dθ R(θ) v = PERP · R(θ) v.
fn perp(v: Vector2<f64>) -> Vector2<f64> {
    Vector2::new(-v.y, v.x)
}

/// `angle + 2πk` inside [min − slack, max + slack] for some integer k, clamped to [min, max].
fn wrap_into(angle: f64, limit: &JointLimit) -> Option<f64> {
    let k = ((limit.min - LIMIT_SLACK - angle) / TAU).ceil();
    let a = angle + k * TAU;
    (a <= limit.max + LIMIT_SLACK).then(|| a.clamp(limit.min, limit.max))
}

impl NaoArm {
    /// The arm on `side` with the default pen (at the hand frame) and tablet placement.
    pub fn new(side: Side) -> Self {
        Self::build(side, Vector2::zeros(), Vector2::from(DEFAULT_TABLET_CENTRE))
    }

    /// The arm on `side` holding its pen tip at `pen_offset` from the hand frame, metres:
    /// (along the forearm, sideways towards the body's midline when the arm points forward;
    /// the same numbers on both arms give mirror images). The tablet's active-area centre lies
    /// at `tablet_centre` in the torso frame (x forward, y left), metres.
    /// Errors with `NonFinite`, or `Config` if the pen tip would sit on the elbow axis.
    pub fn with_pen(
        side: Side,
        pen_offset: [f64; 2],
        tablet_centre: [f64; 2],
    ) -> Result<Self, ArmError> {
        check_finite(|| "pen_offset".into(), &pen_offset)?;
        check_finite(|| "tablet_centre".into(), &tablet_centre)?;
        let arm = Self::build(side, pen_offset.into(), tablet_centre.into());
        if arm.hand.norm() < 1e-3 {
            return Err(ArmError::Config(format!(
                "pen_offset {pen_offset:?} puts the pen tip within 1 mm of the elbow axis"
            )));
        }
        Ok(arm)
    }

    fn build(side: Side, pen_offset: Vector2<f64>, centre: Vector2<f64>) -> Self {
        let lat = side.lateral();
        Self {
            side,
            pen_offset,
            tablet_centre: centre,
            shoulder: Vector2::new(0.0, lat * nao::SHOULDER_OFFSET_Y) - centre,
            upper: Vector2::new(nao::UPPER_ARM_LENGTH, lat * nao::ELBOW_OFFSET_Y),
            hand: Vector2::new(HAND_LENGTH + pen_offset.x, -lat * pen_offset.y),
            limits: match side {
                Side::Right => nao::RIGHT_ROLL_LIMITS,
                Side::Left => nao::LEFT_ROLL_LIMITS,
            },
        }
    }

    /// Which arm.
    pub fn side(&self) -> Side {
        self.side
    }
    /// Pen tip offset from the hand frame (along the forearm, towards the midline), metres.
    pub fn pen_offset(&self) -> [f64; 2] {
        self.pen_offset.into()
    }
    /// Tablet active-area centre in the torso frame, metres.
    pub fn tablet_centre(&self) -> [f64; 2] {
        self.tablet_centre.into()
    }
    /// (ShoulderRoll, ElbowRoll) limits, radians.
    pub fn limits(&self) -> [JointLimit; 2] {
        self.limits
    }
    /// Aldebaran's names of the two joints, e.g. ("RShoulderRoll", "RElbowRoll").
    pub fn joint_names(&self) -> [&'static str; 2] {
        [self.limits[0].name, self.limits[1].name]
    }
    /// The shoulder joint centre in the tablet frame, metres.
    pub fn shoulder(&self) -> Vector2<f64> {
        self.shoulder
    }
    /// Smallest and largest shoulder–pen distance the links allow, ignoring joint limits.
    pub fn reach(&self) -> (f64, f64) {
        let (a, b) = (self.upper.norm(), self.hand.norm());
        ((a - b).abs(), a + b)
    }

    /// The elbow joint centre at joints `q`, tablet frame, metres.
    pub fn elbow(&self, q: Vector2<f64>) -> Vector2<f64> {
        self.shoulder + rot(q.x) * self.upper
    }

    /// Forward kinematics: the pen tip at joints `q` (radians), tablet frame, metres.
    pub fn forward(&self, q: Vector2<f64>) -> Vector2<f64> {
        self.elbow(q) + rot(q.x + q.y) * self.hand
    }

    /// ∂pen/∂q at `q`: column j is the pen velocity per unit speed of joint j (m/rad).
    pub fn jacobian(&self, q: Vector2<f64>) -> Matrix2<f64> {
        let forearm = perp(rot(q.x + q.y) * self.hand);
        let d_shoulder = perp(rot(q.x) * self.upper) + forearm;
        Matrix2::from_columns(&[d_shoulder, forearm])
    }

    /// Whether both joints of `q` are inside their limits (edges included).
    pub fn within_limits(&self, q: Vector2<f64>) -> bool {
        (0..2).all(|j| q[j] >= self.limits[j].min && q[j] <= self.limits[j].max)
    }

    /// `q` with each joint clamped into its limits.
    pub fn clamp(&self, q: Vector2<f64>) -> Vector2<f64> {
        Vector2::new(
            q.x.clamp(self.limits[0].min, self.limits[0].max),
            q.y.clamp(self.limits[1].min, self.limits[1].max),
        )
    }

    /// Inverse kinematics: joints (radians) that put the pen tip at `p` (tablet frame, metres).
    ///
    /// Of the two elbow branches, those inside the joint limits are kept; if both are (only
    /// possible with an unusual pen offset), the one nearer the middle of the ranges wins.
    /// Errors with `Unreachable` when `p` is out of the links' reach or no branch is within
    /// limits, and `NonFinite` for NaN or infinite input.
    pub fn inverse(&self, p: Vector2<f64>) -> Result<Vector2<f64>, ArmError> {
        check_finite(|| "pen target".into(), &[p.x, p.y])?;
        let v = p - self.shoulder;
        let (a, b) = (self.upper.norm(), self.hand.norm());
        let d = v.norm();
        let (near, far) = self.reach();
        let c = (d * d - a * a - b * b) / (2.0 * a * b);
        if !(-1.0 - 1e-12..=1.0 + 1e-12).contains(&c) {
            return Err(ArmError::Unreachable(format!(
                "pen target ({:.4}, {:.4}) m (tablet frame) is out of the {} arm's reach: it is \
                 {d:.4} m from the shoulder at ({:.4}, {:.4}), its links span {near:.4}…{far:.4} m",
                p.x, p.y, self.side, self.shoulder.x, self.shoulder.y
            )));
        }
        let bend = c.clamp(-1.0, 1.0).acos();
        let base = self.upper.y.atan2(self.upper.x) - self.hand.y.atan2(self.hand.x);
        let mut best: Option<(f64, Vector2<f64>)> = None;
        let mut tried = Vec::with_capacity(2);
        for sign in [1.0, -1.0] {
            let q2 = base + sign * bend;
            let w = self.upper + rot(q2) * self.hand;
            let q1 = v.y.atan2(v.x) - w.y.atan2(w.x);
            tried.push((q1, q2));
            if let (Some(q1), Some(q2)) = (
                wrap_into(q1, &self.limits[0]),
                wrap_into(q2, &self.limits[1]),
            ) {
                let q = Vector2::new(q1, q2);
                let cost = self.off_centre(q);
                if best.is_none_or(|(c, _)| cost < c) {
                    best = Some((cost, q));
                }
            }
        }
        best.map(|(_, q)| q)
            .ok_or_else(|| self.limits_error(p, &tried))
    }

    /// Squared distance of `q` from the middle of the joint ranges, in half-ranges.
    fn off_centre(&self, q: Vector2<f64>) -> f64 {
        (0..2)
            .map(|j| {
                let l = &self.limits[j];
                ((q[j] - 0.5 * (l.min + l.max)) / (0.5 * (l.max - l.min))).powi(2)
            })
            .sum()
    }

    fn limits_error(&self, p: Vector2<f64>, tried: &[(f64, f64)]) -> ArmError {
        let wrap = |x: f64| (x + std::f64::consts::PI).rem_euclid(TAU) - std::f64::consts::PI;
        let [n1, n2] = self.joint_names();
        let branches: Vec<String> = tried
            .iter()
            .map(|&(a, b)| {
                format!(
                    "{n1} = {:.1}°, {n2} = {:.1}°",
                    wrap(a).to_degrees(),
                    wrap(b).to_degrees()
                )
            })
            .collect();
        let [l1, l2] = self.limits;
        ArmError::Unreachable(format!(
            "pen target ({:.4}, {:.4}) m (tablet frame) is within the {} arm's reach but outside \
             its joint limits: the elbow branches need {}; limits are {n1} {:.1}…{:.1}°, \
             {n2} {:.1}…{:.1}°",
            p.x,
            p.y,
            self.side,
            branches.join(" or "),
            l1.min.to_degrees(),
            l1.max.to_degrees(),
            l2.min.to_degrees(),
            l2.max.to_degrees(),
        ))
    }

    /// Whether some joints within limits put the pen tip at `p` (tablet frame, metres).
    pub fn reachable(&self, p: Vector2<f64>) -> bool {
        self.inverse(p).is_ok()
    }

    /// Fraction of the tablet's active area that the pen reaches within joint limits, estimated
    /// on a `samples` × `samples` grid of cell centres. Errors with `Config` if `samples` is 0.
    pub fn reach_fraction(&self, tablet: &PenTablet, samples: usize) -> Result<f64, ArmError> {
        let r = self.reach_fraction_with(tablet, samples, || false)?;
        r.ok_or_else(|| ArmError::Config("stopped".into()))
    }

    /// [`reach_fraction`](Self::reach_fraction) that asks `stop` before each row of the grid
    /// whether to end early (`Ok(None)`). At most [`MAX_REACH_SAMPLES`] samples per side.
    pub fn reach_fraction_with(
        &self,
        tablet: &PenTablet,
        samples: usize,
        mut stop: impl FnMut() -> bool,
    ) -> Result<Option<f64>, ArmError> {
        if samples == 0 || samples > MAX_REACH_SAMPLES {
            return Err(ArmError::Config(format!(
                "samples must be from 1 to {MAX_REACH_SAMPLES} per side, got {samples}"
            )));
        }
        let (x0, y0) = (tablet.x_range().0, tablet.y_range().0);
        let n = samples as f64;
        let mut hits = 0usize;
        for i in 0..samples {
            if stop() {
                return Ok(None);
            }
            for j in 0..samples {
                let p = Vector2::new(
                    x0 + (i as f64 + 0.5) / n * tablet.height(),
                    y0 + (j as f64 + 0.5) / n * tablet.width(),
                );
                hits += usize::from(self.reachable(p));
            }
        }
        Ok(Some(hits as f64 / (n * n)))
    }

    /// [`NaoArm::forward`] of each row of `q`. Errors with `NonFinite` naming the row.
    pub fn forward_batch(&self, q: &[[f64; 2]]) -> Result<Vec<[f64; 2]>, ArmError> {
        self.map_rows("q", q, |q| Ok(self.forward(q).into()))
    }

    /// [`NaoArm::elbow`] of each row of `q`.
    pub fn elbow_batch(&self, q: &[[f64; 2]]) -> Result<Vec<[f64; 2]>, ArmError> {
        self.map_rows("q", q, |q| Ok(self.elbow(q).into()))
    }

    /// [`NaoArm::inverse`] of each row of `p`; the error names the first failing row.
    pub fn inverse_batch(&self, p: &[[f64; 2]]) -> Result<Vec<[f64; 2]>, ArmError> {
        self.map_rows("p", p, |p| self.inverse(p).map(Into::into))
    }

    /// [`NaoArm::jacobian`] of each row of `q`, row-major: [∂x/∂q1, ∂x/∂q2, ∂y/∂q1, ∂y/∂q2].
    pub fn jacobian_batch(&self, q: &[[f64; 2]]) -> Result<Vec<[f64; 4]>, ArmError> {
        self.map_rows("q", q, |q| {
            let j = self.jacobian(q);
            Ok([j[(0, 0)], j[(0, 1)], j[(1, 0)], j[(1, 1)]])
        })
    }

    /// [`NaoArm::within_limits`] of each row of `q`.
    pub fn within_limits_batch(&self, q: &[[f64; 2]]) -> Result<Vec<bool>, ArmError> {
        self.map_rows("q", q, |q| Ok(self.within_limits(q)))
    }

    /// [`NaoArm::clamp`] of each row of `q`.
    pub fn clamp_batch(&self, q: &[[f64; 2]]) -> Result<Vec<[f64; 2]>, ArmError> {
        self.map_rows("q", q, |q| Ok(self.clamp(q).into()))
    }

    /// [`NaoArm::reachable`] of each row of `p`.
    pub fn reachable_batch(&self, p: &[[f64; 2]]) -> Result<Vec<bool>, ArmError> {
        self.map_rows("p", p, |p| Ok(self.reachable(p)))
    }

    fn map_rows<T>(
        &self,
        what: &str,
        rows: &[[f64; 2]],
        f: impl Fn(Vector2<f64>) -> Result<T, ArmError>,
    ) -> Result<Vec<T>, ArmError> {
        rows.iter()
            .enumerate()
            .map(|(i, r)| {
                check_finite(|| format!("{what}[{i}]"), r)?;
                f(Vector2::from(*r)).map_err(|e| match e {
                    ArmError::Unreachable(m) => ArmError::Unreachable(format!("{what}[{i}]: {m}")),
                    other => other,
                })
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_abs_diff_eq;

    fn grid(arm: &NaoArm, n: usize) -> Vec<Vector2<f64>> {
        let [l1, l2] = arm.limits();
        let mut out = Vec::new();
        for i in 0..n {
            for j in 0..n {
                let f =
                    |l: JointLimit, k: usize| l.min + (l.max - l.min) * k as f64 / (n - 1) as f64;
                out.push(Vector2::new(f(l1, i), f(l2, j)));
            }
        }
        out
    }

    fn both() -> [NaoArm; 2] {
        [NaoArm::new(Side::Right), NaoArm::new(Side::Left)]
    }

    #[test]
    fn geometry_matches_the_nao_documentation() {
        let arm = NaoArm::new(Side::Right);
        assert_abs_diff_eq!(arm.upper.norm(), 0.106_066, epsilon = 1e-6);
        assert_abs_diff_eq!(
            (-arm.upper.y).atan2(arm.upper.x).to_degrees(),
            8.13,
            epsilon = 0.01
        );
        assert_abs_diff_eq!(arm.hand.norm(), 0.1137, epsilon = 1e-12);
        assert_eq!(arm.joint_names(), ["RShoulderRoll", "RElbowRoll"]);
        assert_eq!(
            NaoArm::new(Side::Left).joint_names(),
            ["LShoulderRoll", "LElbowRoll"]
        );
        assert_abs_diff_eq!(arm.limits()[0].min.to_degrees(), -76.0, epsilon = 1e-12);
        assert_abs_diff_eq!(arm.limits()[1].max.to_degrees(), 88.5, epsilon = 1e-12);
        // Zero joints: upper arm forward with the elbow 15 mm outward, forearm straight ahead.
        let p = arm.forward(Vector2::zeros());
        assert_abs_diff_eq!(p.x, 0.105 + 0.1137 - 0.160, epsilon = 1e-12);
        assert_abs_diff_eq!(p.y, -0.098 - 0.015, epsilon = 1e-12);
        // A right angle at the elbow (ElbowRoll +90°) turns the forearm towards the midline.
        let p = arm.forward(Vector2::new(0.0, std::f64::consts::FRAC_PI_2));
        assert_abs_diff_eq!(p.x, 0.105 - 0.160, epsilon = 1e-12);
        assert_abs_diff_eq!(p.y, -0.113 + 0.1137, epsilon = 1e-12);
    }

    #[test]
    fn inverse_undoes_forward_over_the_joint_space() {
        for arm in both() {
            for q in grid(&arm, 41) {
                let p = arm.forward(q);
                let back = arm.inverse(p).expect("a forward image is reachable");
                assert!(arm.within_limits(back));
                assert!((back - q).abs().max() < 1e-7, "{q:?} -> {back:?}");
                assert!((arm.forward(back) - p).norm() < 1e-12);
            }
        }
    }

    #[test]
    fn inverse_with_a_pen_offset() {
        for side in [Side::Right, Side::Left] {
            let arm = NaoArm::with_pen(side, [0.02, 0.01], [0.15, 0.0]).expect("valid");
            for q in grid(&arm, 21) {
                let back = arm.inverse(arm.forward(q)).expect("reachable");
                assert!((back - q).abs().max() < 1e-7);
            }
        }
    }

    #[test]
    fn jacobian_matches_central_differences() {
        let h = 1e-6;
        for arm in both() {
            for q in grid(&arm, 9) {
                let j = arm.jacobian(q);
                for k in 0..2 {
                    let mut dq = Vector2::zeros();
                    dq[k] = h;
                    let fd = (arm.forward(q + dq) - arm.forward(q - dq)) / (2.0 * h);
                    assert!((fd - j.column(k)).norm() < 1e-8, "{q:?} col {k}");
                }
            }
        }
    }

    #[test]
    fn left_arm_is_the_mirror_image_of_the_right() {
        let right =
            NaoArm::with_pen(Side::Right, [0.03, 0.012], DEFAULT_TABLET_CENTRE).expect("ok");
        let left = NaoArm::with_pen(Side::Left, [0.03, 0.012], DEFAULT_TABLET_CENTRE).expect("ok");
        for q in grid(&right, 15) {
            let (pr, pl) = (right.forward(q), left.forward(-q));
            assert_abs_diff_eq!(pl.x, pr.x, epsilon = 1e-15);
            assert_abs_diff_eq!(pl.y, -pr.y, epsilon = 1e-15);
            assert!(left.within_limits(-q));
            let (jr, jl) = (right.jacobian(q), left.jacobian(-q));
            // Mirror M = diag(1, −1) on both sides: J_L = −M J_R.
            assert_abs_diff_eq!(jl[(0, 0)], -jr[(0, 0)], epsilon = 1e-15);
            assert_abs_diff_eq!(jl[(1, 1)], jr[(1, 1)], epsilon = 1e-15);
        }
        for (l, r) in left.limits().iter().zip(right.limits()) {
            assert_abs_diff_eq!(l.min, -r.max, epsilon = 1e-15);
            assert_abs_diff_eq!(l.max, -r.min, epsilon = 1e-15);
        }
    }

    #[test]
    fn limits_and_clamping() {
        let arm = NaoArm::new(Side::Right);
        let [l1, l2] = arm.limits();
        assert!(arm.within_limits(Vector2::new(l1.min, l2.max)));
        assert!(!arm.within_limits(Vector2::new(l1.min - 1e-9, 0.5)));
        assert!(!arm.within_limits(Vector2::new(0.0, 0.0)));
        let c = arm.clamp(Vector2::new(-3.0, 3.0));
        assert_eq!(c, Vector2::new(l1.min, l2.max));
        let inside = Vector2::new(-0.5, 0.7);
        assert_eq!(arm.clamp(inside), inside);
    }

    #[test]
    fn unreachable_targets_are_errors_with_reasons() {
        let arm = NaoArm::new(Side::Right);
        // Far beyond the 220 mm reach.
        match arm.inverse(Vector2::new(0.3, 0.0)) {
            Err(ArmError::Unreachable(m)) => assert!(m.contains("out of the right arm's reach")),
            other => panic!("{other:?}"),
        }
        // Inside the annulus but across the midline, where ShoulderRoll would pass +18°.
        let p = arm.shoulder() + Vector2::new(0.05, 0.17);
        match arm.inverse(p) {
            Err(ArmError::Unreachable(m)) => {
                assert!(m.contains("outside its joint limits"), "{m}")
            }
            other => panic!("{other:?}"),
        }
        // ElbowRoll 0 is outside 2°…88.5°: the straight arm is unreachable.
        let straight = arm.forward(Vector2::new(-0.3, 0.0));
        assert!(arm.inverse(straight).is_err());
        assert!(matches!(
            arm.inverse(Vector2::new(f64::NAN, 0.0)),
            Err(ArmError::NonFinite { .. })
        ));
        match arm.inverse_batch(&[[0.0, -0.06], [0.3, 0.0]]) {
            Err(ArmError::Unreachable(m)) => assert!(m.starts_with("p[1]: ")),
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn side_parses_and_rejects_unknown_names() {
        assert_eq!("left".parse::<Side>(), Ok(Side::Left));
        assert!(matches!("middle".parse::<Side>(), Err(ArmError::Config(_))));
        assert_eq!(Side::Right.mirrored(), Side::Left);
    }

    #[test]
    fn pen_on_the_elbow_axis_is_rejected() {
        assert!(matches!(
            NaoArm::with_pen(Side::Right, [-HAND_LENGTH, 0.0], DEFAULT_TABLET_CENTRE),
            Err(ArmError::Config(_))
        ));
    }

    #[test]
    fn reach_fraction_refuses_absurd_grids_and_stops_when_asked() {
        let t = PenTablet::default();
        let [r, _] = both();
        for bad in [0, MAX_REACH_SAMPLES + 1, usize::MAX] {
            assert!(matches!(
                r.reach_fraction(&t, bad),
                Err(ArmError::Config(_))
            ));
        }
        let mut rows = 0;
        let stopped = r.reach_fraction_with(&t, 100, || {
            rows += 1;
            rows > 3
        });
        assert_eq!((stopped, rows), (Ok(None), 4));
        let whole = r.reach_fraction_with(&t, 50, || false).expect("ok");
        assert_eq!(whole, Some(r.reach_fraction(&t, 50).expect("ok")));
    }

    /// The numbers quoted in the crate docs: per-arm, both-arm and either-arm reach of the
    /// default tablet at the default placement.
    #[test]
    fn default_tablet_reach_fractions() {
        let t = PenTablet::default();
        let [r, l] = both();
        let (fr, fl) = (
            r.reach_fraction(&t, 200).expect("ok"),
            l.reach_fraction(&t, 200).expect("ok"),
        );
        assert_abs_diff_eq!(fr, fl, epsilon = 1e-12);
        assert!((0.50..0.51).contains(&fr), "{fr}");
        let n = 200;
        let (mut both_n, mut either_n) = (0, 0);
        for i in 0..n {
            for j in 0..n {
                let p = Vector2::new(
                    t.x_range().0 + (i as f64 + 0.5) / n as f64 * t.height(),
                    t.y_range().0 + (j as f64 + 0.5) / n as f64 * t.width(),
                );
                let (a, b) = (r.reachable(p), l.reachable(p));
                both_n += usize::from(a && b);
                either_n += usize::from(a || b);
            }
        }
        let total = (n * n) as f64;
        let (fb, fe) = (both_n as f64 / total, either_n as f64 / total);
        assert!((0.19..0.21).contains(&fb), "{fb}");
        assert!((0.80..0.82).contains(&fe), "{fe}");
    }
}
