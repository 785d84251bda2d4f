//! NAO planar arm and pen tablet (paper 1's embodiment), and the NAO constants shared by the
//! whole project.
//!
//! # Geometry
//!
//! ShoulderPitch and ElbowYaw are held at 0, so the arm points forward, horizontally, and the
//! ShoulderRoll and ElbowRoll axes are both parallel to the torso's vertical z axis: the arm is
//! an exact planar 2R arm moving in a horizontal plane at shoulder height, where the tablet lies
//! (the pen reaches down to it; heights are not modelled beyond the pen's bounce, see
//! [`MotorModel`]).
//!
//! **The drawing-plane (tablet) frame**: x forward (away from the robot), y to the robot's left
//! (NAO's torso convention), origin at the centre of the tablet's active area. The tablet's
//! centre sits at `tablet_centre` in the torso frame (default [`DEFAULT_TABLET_CENTRE`] =
//! (0.160, 0) m), so a torso point P is at P − tablet_centre in the tablet frame. Both arms
//! report pen positions in this one frame.
//!
//! **The right arm** (joints q = (RShoulderRoll, RElbowRoll), radians; ros-naoqi URDF):
//!
//! ```text
//! shoulder S = (0, −0.098) − tablet_centre
//! elbow    E = S + R(q1) · (0.105, −0.015)          (upper arm 105 mm, elbow 15 mm outward:
//!                                                     106.07 mm at −8.13°)
//! pen      P = E + R(q1 + q2) · (0.1137 + o1, o2)   (lower arm 55.95 + hand 57.75 mm,
//!                                                     pen offset o from the hand frame)
//! ```
//!
//! with R(θ) the rotation by θ about +z (anticlockwise seen from above). Negative
//! RShoulderRoll swings the arm outward (to the right, away from the body); positive RElbowRoll
//! bends the forearm towards the midline. Limits: RShoulderRoll −76°…18°, RElbowRoll 2°…88.5°.
//!
//! **The left arm** is the mirror image through the plane y = 0 of the torso: with M =
//! diag(1, −1), its shoulder, elbow offset and pen offset are M times the right arm's, and
//! FK_left(−q) = M · FK_right(q). So the same `pen_offset` on both arms gives mirror images
//! (o2 > 0 is towards the body's midline for either arm), LShoulderRoll −18°…76°,
//! LElbowRoll −88.5°…−2°, and moving outward means ShoulderRoll increasing. With the default
//! `tablet_centre` (y = 0) the mirror plane is the tablet frame's y = 0.
//!
//! # Reach of the default tablet
//!
//! Each arm's workspace within limits is a ring sector 146–220 mm from its shoulder that crosses
//! the midline by at most 34 mm, so **no placement lets either arm reach the whole 147.2 × 92 mm
//! area, and the two arms share only a narrow strip**. The default placement (long edge facing
//! the robot, centre 160 mm forward on the midline) maximises each arm's share; on a 200 × 200
//! grid of the area:
//!
//! | reached by     | fraction of the active area |
//! |----------------|-----------------------------|
//! | the right arm  | 50.5 %                      |
//! | the left arm   | 50.5 % (mirror image)       |
//! | both arms      | 19.8 %                      |
//! | either arm     | 81.2 %                      |
//!
//! Centred in front of one arm instead (`tablet_centre` ≈ (0.175, ∓0.100) for the right/left
//! arm) that arm reaches about 81 %, and the other almost nothing. Use
//! [`NaoArm::reachable`] / [`NaoArm::reach_fraction`] for other placements.
#![warn(missing_docs)]

pub mod arm;
pub mod error;
pub mod motor;
pub mod nao;
pub mod tablet;

pub use arm::{NaoArm, Side, DEFAULT_TABLET_CENTRE, MAX_REACH_SAMPLES};
pub use error::ArmError;
pub use motor::{ArmRun, Execution, Frame, MotorModel};
pub use tablet::PenTablet;
