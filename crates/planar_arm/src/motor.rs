//! The motor model: how NAO's roll joints follow a joint-target trajectory, frame by frame.
use nalgebra::Vector2;
use rand::{RngExt, SeedableRng};
use rand_distr::StandardNormal;
use rand_pcg::Pcg64;

use crate::arm::NaoArm;
use crate::error::{check_finite, check_positive, ArmError};
use crate::nao;
use crate::tablet::PenTablet;

/// How the joints follow their targets. One target per frame; per frame (dt = 1/fps):
///
/// 1. the target is clamped into the joint limits (the controller never commands past them);
/// 2. first-order lag: the smooth step is Δ = (target − q)(1 − e^(−dt/lag)), each joint's step
///    limited to ±max_speed·dt;
/// 3. outward roughness: with s = min(1, v_out / roughness_speed), where v_out ≥ 0 is the
///    ShoulderRoll speed of Δ *away from the body* (more negative for the right arm, more
///    positive for the left), each joint gets Gaussian noise of sd
///    √(noise_sd² + (s·outward_roughness_sd)²);
/// 4. the noisy step is limited to ±max_speed·dt again (the motor cannot go faster) and the new
///    joints are clamped into the limits;
/// 5. the pen tip bounces: its height above the tablet is |N(0, √(lift_sd² + (s·outward_lift_sd)²))|,
///    so fast outward strokes lose tablet contact in dots, as paper 1 saw.
///
/// Frame 0 is the start pose (default: the first target, clamped), without joint noise.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MotorModel {
    /// Frames per second of targets and readings (paper 1: 30), Hz.
    pub fps: f64,
    /// Per-joint speed limit, rad/s (default 75 % of the 7.19 rad/s no-load speed: 5.3925).
    pub max_speed: f64,
    /// Time constant of the first-order lag, s (default 0.05; 0 = no lag).
    pub lag: f64,
    /// Joint noise sd per frame at rest or moving inward, rad (default 0.0015 ≈ 0.09°).
    pub noise_sd: f64,
    /// Extra joint noise sd per frame when ShoulderRoll moves outward at or above
    /// `roughness_speed`, rad (default 0.012 ≈ 0.7°).
    pub outward_roughness_sd: f64,
    /// Outward ShoulderRoll speed at which the roughness is fully developed, rad/s (default 0.5).
    pub roughness_speed: f64,
    /// Sd of the pen tip's bounce above the surface at rest or moving inward, m (default 0.0005).
    pub lift_sd: f64,
    /// Extra bounce sd at full outward roughness, m (default 0.005; with the tablet's 5 mm
    /// proximity height about a third of such frames lose their reading).
    pub outward_lift_sd: f64,
}

impl Default for MotorModel {
    fn default() -> Self {
        Self {
            fps: 30.0,
            max_speed: nao::ROLL_JOINT_MAX_SPEED * nao::SUSTAINED_SPEED_FRACTION,
            lag: 0.05,
            noise_sd: 0.0015,
            outward_roughness_sd: 0.012,
            roughness_speed: 0.5,
            lift_sd: 0.0005,
            outward_lift_sd: 0.005,
        }
    }
}

impl MotorModel {
    /// A motor with no noise, roughness or bounce: the deterministic part of the model.
    pub fn noiseless(self) -> Self {
        Self {
            noise_sd: 0.0,
            outward_roughness_sd: 0.0,
            lift_sd: 0.0,
            outward_lift_sd: 0.0,
            ..self
        }
    }

    /// `Err(Config)` naming the first setting out of range: fps, max_speed and roughness_speed
    /// must be positive, the others non-negative, all finite.
    pub fn validate(&self) -> Result<(), ArmError> {
        check_positive("fps", self.fps, false)?;
        check_positive("max_speed", self.max_speed, false)?;
        check_positive("lag", self.lag, true)?;
        check_positive("noise_sd", self.noise_sd, true)?;
        check_positive("outward_roughness_sd", self.outward_roughness_sd, true)?;
        check_positive("roughness_speed", self.roughness_speed, false)?;
        check_positive("lift_sd", self.lift_sd, true)?;
        check_positive("outward_lift_sd", self.outward_lift_sd, true)
    }
}

/// What one execution produced, one entry per frame.
#[derive(Debug, Clone, PartialEq)]
pub struct Execution {
    /// Actual (ShoulderRoll, ElbowRoll), radians.
    pub joints: Vec<[f64; 2]>,
    /// True pen tip position in the tablet frame, metres.
    pub pen: Vec<[f64; 2]>,
    /// Pen tip height above the tablet surface, metres.
    pub pen_height: Vec<f64>,
    /// The tablet's quantised reading, `None` when the pen is not in proximity.
    pub reading: Vec<Option<[f64; 2]>>,
    /// Whether the tablet sensed the pen (near enough and over the active area).
    pub in_proximity: Vec<bool>,
}

/// One frame of a run: what the arm did and what the tablet read.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Frame {
    /// Actual (ShoulderRoll, ElbowRoll), radians.
    pub joints: [f64; 2],
    /// True pen tip position in the tablet frame, metres.
    pub pen: [f64; 2],
    /// Pen tip height above the tablet surface, metres.
    pub pen_height: f64,
    /// The tablet's quantised reading, `None` when the pen is not in proximity.
    pub reading: Option<[f64; 2]>,
}

/// A run of the arm through the motor model, one joint target at a time: the one copy of the
/// motor's physics ([`NaoArm::execute`] is a loop over it). [`ArmRun::start`] gives frame 0 (the
/// start pose, without joint noise); each [`ArmRun::step`] sends one target and gives the next
/// frame. The same seed gives the same frames, stepped or executed whole.
#[derive(Debug, Clone)]
pub struct ArmRun {
    arm: NaoArm,
    motor: MotorModel,
    tablet: PenTablet,
    rng: Pcg64,
    q: Vector2<f64>,
    dt: f64,
    step_max: f64,
    follow: f64,
    frames: u64,
}

impl ArmRun {
    /// A run of `arm` through `motor` read by `tablet`, seeded by `seed`, from the pose `start`
    /// (clamped into the limits); returns the run and its frame 0. Errors with `NonFinite` for
    /// NaN/inf in `start` and `Config` for a bad motor model.
    pub fn start(
        arm: &NaoArm,
        motor: &MotorModel,
        tablet: &PenTablet,
        seed: u64,
        start: [f64; 2],
    ) -> Result<(Self, Frame), ArmError> {
        motor.validate()?;
        check_finite(|| "start".into(), &start)?;
        let dt = 1.0 / motor.fps;
        let follow = if motor.lag > 0.0 {
            1.0 - (-dt / motor.lag).exp()
        } else {
            1.0
        };
        let mut run = ArmRun {
            arm: *arm,
            motor: *motor,
            tablet: *tablet,
            rng: Pcg64::seed_from_u64(seed),
            q: arm.clamp(Vector2::from(start)),
            dt,
            step_max: motor.max_speed * dt,
            follow,
            frames: 0,
        };
        let frame = run.frame(0.0);
        Ok((run, frame))
    }

    /// Sends the joint target `target` (radians; clamped into the limits) for one frame.
    /// Errors with `NonFinite` for NaN/inf in it (the run is then unchanged).
    pub fn step(&mut self, target: [f64; 2]) -> Result<Frame, ArmError> {
        check_finite(|| format!("target of frame {}", self.frames + 1), &target)?;
        let (arm, motor) = (&self.arm, &self.motor);
        let target = arm.clamp(Vector2::from(target));
        let smooth =
            ((target - self.q) * self.follow).map(|d| d.clamp(-self.step_max, self.step_max));
        let outward_speed = (arm.side().lateral() * smooth.x).max(0.0) / self.dt;
        let roughness = (outward_speed / motor.roughness_speed).min(1.0);
        let sd = motor.noise_sd.hypot(roughness * motor.outward_roughness_sd);
        let noise = Vector2::new(gauss(&mut self.rng), gauss(&mut self.rng)) * sd;
        let step = (smooth + noise).map(|d| d.clamp(-self.step_max, self.step_max));
        self.q = arm.clamp(self.q + step);
        self.frames += 1;
        Ok(self.frame(roughness))
    }

    /// Frames given so far after frame 0.
    pub fn n_steps(&self) -> u64 {
        self.frames
    }

    /// The pen's bounce (its sd grows with the roughness of the step) and the reading at the
    /// current pose.
    fn frame(&mut self, roughness: f64) -> Frame {
        let lift_sd = self
            .motor
            .lift_sd
            .hypot(roughness * self.motor.outward_lift_sd);
        let lift = (gauss(&mut self.rng) * lift_sd).abs();
        let pen = self.arm.forward(self.q);
        let reading = self
            .tablet
            .in_proximity(pen, lift)
            .then(|| self.tablet.quantise(pen));
        Frame {
            joints: self.q.into(),
            pen: pen.into(),
            pen_height: lift,
            reading: reading.map(Into::into),
        }
    }
}

impl NaoArm {
    /// Runs the joint-target trajectory `targets` (one (ShoulderRoll, ElbowRoll) per frame,
    /// radians; values outside the limits are clamped) through `motor`, and reads the pen on
    /// `tablet`: an [`ArmRun`] from `start` (default: the first target) sent `targets[1..]`.
    /// The same `seed` gives the same result.
    ///
    /// Errors with `Empty` for no frames, `NonFinite` for NaN/inf in targets or start, `Config`
    /// for a bad motor model.
    pub fn execute(
        &self,
        targets: &[[f64; 2]],
        motor: &MotorModel,
        tablet: &PenTablet,
        seed: u64,
        start: Option<[f64; 2]>,
    ) -> Result<Execution, ArmError> {
        motor.validate()?;
        let first = targets.first().ok_or(ArmError::Empty("targets"))?;
        for (i, t) in targets.iter().enumerate() {
            check_finite(|| format!("targets[{i}]"), t)?;
        }
        let n = targets.len();
        let mut out = Execution {
            joints: Vec::with_capacity(n),
            pen: Vec::with_capacity(n),
            pen_height: Vec::with_capacity(n),
            reading: Vec::with_capacity(n),
            in_proximity: Vec::with_capacity(n),
        };
        let (mut run, frame0) = ArmRun::start(self, motor, tablet, seed, start.unwrap_or(*first))?;
        let mut push = |f: Frame| {
            out.joints.push(f.joints);
            out.pen.push(f.pen);
            out.pen_height.push(f.pen_height);
            out.in_proximity.push(f.reading.is_some());
            out.reading.push(f.reading);
        };
        push(frame0);
        for target in &targets[1..] {
            push(run.step(*target)?);
        }
        Ok(out)
    }
}

fn gauss(rng: &mut Pcg64) -> f64 {
    rng.sample(StandardNormal)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::arm::Side;

    fn sweep(from: f64, to: f64, frames: usize, elbow: f64) -> Vec<[f64; 2]> {
        (0..frames)
            .map(|i| [from + (to - from) * i as f64 / (frames - 1) as f64, elbow])
            .collect()
    }

    #[test]
    fn stepping_gives_the_execution_frame_for_frame() {
        let arm = NaoArm::new(Side::Left);
        let targets = sweep(0.1, 1.2, 120, -0.9);
        let (m, t) = (MotorModel::default(), PenTablet::default());
        let whole = arm
            .execute(&targets, &m, &t, 11, Some([0.3, -0.5]))
            .expect("ok");
        let (mut run, f0) = ArmRun::start(&arm, &m, &t, 11, [0.3, -0.5]).expect("start");
        let mut frames = vec![f0];
        for target in &targets[1..] {
            frames.push(run.step(*target).expect("step"));
        }
        assert_eq!(run.n_steps(), 119);
        for (k, f) in frames.iter().enumerate() {
            assert_eq!(f.joints, whole.joints[k]);
            assert_eq!(f.pen, whole.pen[k]);
            assert_eq!(f.pen_height, whole.pen_height[k]);
            assert_eq!(f.reading, whole.reading[k]);
        }
        assert!(run.step([f64::NAN, 0.0]).is_err());
        assert_eq!(run.n_steps(), 119);
    }

    #[test]
    fn same_seed_same_result_other_seed_other_result() {
        let arm = NaoArm::new(Side::Right);
        let targets = sweep(-1.2, 0.2, 200, 0.8);
        let (m, t) = (MotorModel::default(), PenTablet::default());
        let a = arm.execute(&targets, &m, &t, 7, None).expect("ok");
        let b = arm.execute(&targets, &m, &t, 7, None).expect("ok");
        let c = arm.execute(&targets, &m, &t, 8, None).expect("ok");
        assert_eq!(a, b);
        assert_ne!(a.joints, c.joints);
    }

    #[test]
    fn respects_the_velocity_limit_and_joint_limits() {
        let arm = NaoArm::new(Side::Left);
        // Bang-bang targets far outside the limits: the motor must clip and crawl.
        let targets: Vec<[f64; 2]> = (0..300)
            .map(|i| {
                if (i / 20) % 2 == 0 {
                    [3.0, -3.0]
                } else {
                    [-3.0, 3.0]
                }
            })
            .collect();
        let m = MotorModel {
            noise_sd: 0.05,
            ..MotorModel::default()
        };
        let e = arm
            .execute(&targets, &m, &PenTablet::default(), 1, None)
            .expect("ok");
        let step_max = m.max_speed / m.fps;
        let mut fastest: f64 = 0.0;
        for w in e.joints.windows(2) {
            for (a, b) in w[0].iter().zip(&w[1]) {
                fastest = fastest.max((b - a).abs());
            }
        }
        assert!(fastest <= step_max + 1e-12, "{fastest} > {step_max}");
        assert!(
            fastest > 0.9 * step_max,
            "the limit should be hit: {fastest}"
        );
        assert!(e
            .joints
            .iter()
            .all(|q| arm.within_limits(Vector2::from(*q))));
    }

    #[test]
    fn noiseless_motor_converges_with_the_lag() {
        let arm = NaoArm::new(Side::Right);
        let goal = [-0.4, 0.7];
        let mut targets = vec![[-0.4, 0.5]];
        targets.extend(std::iter::repeat_n(goal, 60));
        let m = MotorModel::default().noiseless();
        let e = arm
            .execute(&targets, &m, &PenTablet::default(), 0, None)
            .expect("ok");
        // First step: the lag takes 1 − e^(−dt/τ) of the 0.2 rad error (under the speed limit).
        let first = e.joints[1][1] - 0.5;
        let follow = 1.0 - (-1.0 / (m.fps * m.lag)).exp();
        assert!((first - 0.2 * follow).abs() < 1e-12);
        let last = e.joints[60];
        assert!((last[0] - goal[0]).abs() < 1e-9 && (last[1] - goal[1]).abs() < 1e-9);
        assert!(e.in_proximity.iter().all(|&b| b) == e.reading.iter().all(Option::is_some));
    }

    /// Jitter (second differences of the joints, minus the noiseless run's) and lost readings
    /// must be larger moving away from the body than moving towards it, on both arms.
    #[test]
    fn roughness_is_larger_outward_than_inward() {
        let m = MotorModel::default();
        for side in [Side::Right, Side::Left] {
            let arm = NaoArm::new(side);
            let s = side.lateral();
            // Right arm: outward = ShoulderRoll decreasing; left: increasing.
            let (inner, outer) = (0.1 * s, 1.1 * s);
            let elbow = -0.6 * s;
            let outward = sweep(inner, outer, 120, elbow);
            let inward = sweep(outer, inner, 120, elbow);
            let jitter = |targets: &[[f64; 2]]| {
                let noisy = arm
                    .execute(targets, &m, &PenTablet::default(), 3, None)
                    .expect("ok");
                let clean = arm
                    .execute(targets, &m.noiseless(), &PenTablet::default(), 3, None)
                    .expect("ok");
                let dev: f64 = noisy
                    .joints
                    .iter()
                    .zip(&clean.joints)
                    .skip(10)
                    .take(100)
                    .map(|(a, b)| (a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2))
                    .sum::<f64>();
                let lifted = noisy.pen_height.iter().skip(10).take(100).sum::<f64>();
                (dev.sqrt(), lifted)
            };
            let (dev_out, lift_out) = jitter(&outward);
            let (dev_in, lift_in) = jitter(&inward);
            assert!(dev_out > 3.0 * dev_in, "{side}: {dev_out} vs {dev_in}");
            assert!(lift_out > 3.0 * lift_in, "{side}: {lift_out} vs {lift_in}");
        }
    }

    #[test]
    fn bad_input_is_rejected() {
        let arm = NaoArm::new(Side::Right);
        let (m, t) = (MotorModel::default(), PenTablet::default());
        assert_eq!(
            arm.execute(&[], &m, &t, 0, None),
            Err(ArmError::Empty("targets"))
        );
        assert!(matches!(
            arm.execute(&[[0.0, 0.5], [f64::NAN, 0.5]], &m, &t, 0, None),
            Err(ArmError::NonFinite { .. })
        ));
        let bad = MotorModel {
            max_speed: 0.0,
            ..m
        };
        assert!(matches!(
            arm.execute(&[[0.0, 0.5]], &bad, &t, 0, None),
            Err(ArmError::Config(_))
        ));
    }

    #[test]
    fn eight_thousand_frames_are_fast() {
        let arm = NaoArm::new(Side::Right);
        let targets: Vec<[f64; 2]> = (0..8000)
            .map(|i| {
                let x = i as f64 * 0.01;
                [-0.6 + 0.5 * x.sin(), 0.8 + 0.5 * (0.7 * x).cos()]
            })
            .collect();
        let (m, t) = (MotorModel::default(), PenTablet::default());
        let start = std::time::Instant::now();
        let e = arm.execute(&targets, &m, &t, 0, None).expect("ok");
        let took = start.elapsed();
        assert_eq!(e.joints.len(), 8000);
        // Generous bound for a loaded test machine; the release build takes well under 1 ms.
        assert!(took.as_millis() < 50, "{took:?}");
    }
}
