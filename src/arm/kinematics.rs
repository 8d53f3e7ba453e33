//! Kinematics of the 6-DOF Kinova Gen3 with a Robotiq 2F-85 gripper (docs/gen3.md §1).
//!
//! Joint angles are radians here; degrees only at the edges (Kortex, the CLI, [`ArmState`]).
//! Inverse kinematics is numerical (damped least squares on position and orientation) and
//! always seeded, so that a caller walking from one target to the next gets a continuous
//! solution on the same elbow/wrist branch instead of whatever a closed form would pick.
//!
//! [`ArmState`]: crate::arm::ArmState

use crate::arm::{ArmError, Pose};
use nalgebra::{Isometry3, Matrix6, Translation3, UnitQuaternion, Vector3, Vector6};
use std::f64::consts::{FRAC_PI_2, PI};
use std::sync::LazyLock;

/// Six joint angles in radians, joint 1 (base) first.
pub type Joints = [f64; 6];

/// Distance from the flange to the 2F-85's tool centre point, along the flange z axis.
pub const TOOL_OFFSET: f64 = 0.120;

/// Position limits (rad) of the joints that have them; `None` = continuous.
pub const POSITION_LIMITS: [Option<f64>; 6] =
    [None, Some(2.24), Some(2.57), None, Some(2.09), None];

/// Maximum joint velocities from the URDF (rad/s).
pub const MAX_VELOCITIES: [f64; 6] = [1.3963, 1.3963, 1.3963, 1.2218, 1.2218, 1.2218];

/// Home: tool pointing along +x in front of the robot.
#[expect(clippy::approx_constant, reason = "the value Kinova stores, not π/2")]
pub const HOME: Joints = [0.0, 0.261, -2.27, 0.0, 0.96, 1.5708];
/// Retract: folded for transport.
#[expect(clippy::approx_constant, reason = "the value Kinova stores, not π/2")]
pub const RETRACT: Joints = [0.0, -0.35, -2.54, 0.0, -0.87, 1.5708];
/// Vertical: every joint at zero, the arm straight up.
pub const VERTICAL: Joints = [0.0; 6];

/// A seed on the branch the cup routine uses over the table (elbow up, wrist below the
/// forearm, tool pointing down): the solution near the centre of the default grid, docs/gen3.md §1.
pub const TABLE_SEED: Joints = [
    0.2 * PI / 180.0,
    35.4 * PI / 180.0,
    -102.1 * PI / 180.0,
    0.0,
    -42.5 * PI / 180.0,
    90.2 * PI / 180.0,
];

/// The poses stored on a Gen3 under these names.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum NamedPose {
    Home,
    Retract,
    Vertical,
}

impl NamedPose {
    pub const fn joints(self) -> Joints {
        match self {
            NamedPose::Home => HOME,
            NamedPose::Retract => RETRACT,
            NamedPose::Vertical => VERTICAL,
        }
    }

    /// The name Kortex stores the action under.
    pub const fn name(self) -> &'static str {
        match self {
            NamedPose::Home => "Home",
            NamedPose::Retract => "Retract",
            NamedPose::Vertical => "Vertical",
        }
    }
}

/// A solution the kinematics cannot give.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum KinematicsError {
    #[error("{what} is not a finite number: {value}")]
    NonFinite { what: &'static str, value: f64 },
    #[error("joint {joint} at {value_deg:.2}° is outside its limit ±{limit_deg:.2}°")]
    OutsideLimit {
        joint: usize,
        value_deg: f64,
        limit_deg: f64,
    },
    #[error(
        "no joint solution within the limits reaches ({x:.4}, {y:.4}, {z:.4}) m: \
         best is {residual_mm:.2} mm and {residual_deg:.2}° away"
    )]
    Unreachable {
        x: f64,
        y: f64,
        z: f64,
        residual_mm: f64,
        residual_deg: f64,
    },
    #[error(
        "({x:.4}, {y:.4}, {z:.4}) m is {distance_mm:.0} mm from the first joint, beyond the \
         arm's {reach_mm:.0} mm reach"
    )]
    OutOfReach {
        x: f64,
        y: f64,
        z: f64,
        distance_mm: f64,
        reach_mm: f64,
    },
    #[error("the straight line to ({x:.4}, {y:.4}, {z:.4}) m passes too close to a singularity")]
    Singular { x: f64, y: f64, z: f64 },
}

impl From<KinematicsError> for ArmError {
    fn from(e: KinematicsError) -> Self {
        ArmError::Unreachable(e.to_string())
    }
}

/// The forward kinematics of one configuration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Fk {
    pub flange: Isometry3<f64>,
    pub tool: Isometry3<f64>,
}

/// (origin xyz, origin rpy) of each joint, parent → child, then the fixed flange.
const ORIGINS: [([f64; 3], [f64; 3]); 7] = [
    ([0.0, 0.0, 0.15643], [-PI, 0.0, 0.0]),
    ([0.0, 0.005375, -0.12838], [FRAC_PI_2, 0.0, 0.0]),
    ([0.0, -0.41, 0.0], [PI, 0.0, 0.0]),
    ([0.0, 0.20843, -0.006375], [FRAC_PI_2, 0.0, 0.0]),
    ([0.0, -0.00017505, -0.10593], [-FRAC_PI_2, 0.0, 0.0]),
    ([0.0, 0.10593, -0.00017505], [FRAC_PI_2, 0.0, 0.0]),
    ([0.0, 0.0, -0.061525], [PI, 0.0, PI]),
];

/// The fixed transforms, built once (quaternions from rpy are not `const`).
static FIXED: LazyLock<[Isometry3<f64>; 7]> = LazyLock::new(|| {
    ORIGINS.map(|(xyz, rpy)| {
        // URDF: R = Rz(yaw)·Ry(pitch)·Rx(roll), which is nalgebra's from_euler_angles order.
        Isometry3::from_parts(
            Translation3::new(xyz[0], xyz[1], xyz[2]),
            UnitQuaternion::from_euler_angles(rpy[0], rpy[1], rpy[2]),
        )
    })
});

/// Joint 1's origin and the farthest the tool point can be from it: the chain's rigid pieces
/// (each joint origin to the next, then the flange and the tool point) laid end to end. A
/// target farther than that has no solution, so it is refused without a search (which, for a
/// target metres out, takes hundreds of iterations from each seed to fail).
static REACH: LazyLock<(Vector3<f64>, f64)> = LazyLock::new(|| {
    let pts = chain_points(&HOME);
    let reach = pts[1..].windows(2).map(|w| (w[1] - w[0]).norm()).sum();
    (pts[1], reach)
});

/// An error if `position` is beyond any configuration's reach.
pub fn within_reach(position: &Vector3<f64>) -> Result<(), KinematicsError> {
    let (first_joint, reach) = *REACH;
    let distance = (position - first_joint).norm();
    if distance > reach {
        return Err(KinematicsError::OutOfReach {
            x: position.x,
            y: position.y,
            z: position.z,
            distance_mm: distance * 1000.0,
            reach_mm: reach * 1000.0,
        });
    }
    Ok(())
}

fn tool_from_flange() -> Isometry3<f64> {
    Isometry3::translation(0.0, 0.0, TOOL_OFFSET)
}

/// Flange and tool pose of a configuration.
pub fn forward(q: &Joints) -> Fk {
    let fixed = &*FIXED;
    let mut t = Isometry3::identity();
    for (i, qi) in q.iter().enumerate() {
        t = t * fixed[i] * UnitQuaternion::from_axis_angle(&Vector3::z_axis(), *qi);
    }
    let flange = t * fixed[6];
    Fk {
        flange,
        tool: flange * tool_from_flange(),
    }
}

/// Each link's pose in its parent's frame at `q` (joint origin, then the turn about its z
/// axis), base to bracelet: what a recursive Newton–Euler walks along.
pub fn link_transforms(q: &Joints) -> [Isometry3<f64>; 6] {
    let fixed = &*FIXED;
    std::array::from_fn(|i| fixed[i] * UnitQuaternion::from_axis_angle(&Vector3::z_axis(), q[i]))
}

/// The flange's pose in the bracelet link's frame (fixed).
pub fn flange_in_bracelet() -> Isometry3<f64> {
    FIXED[6]
}

/// The tool point's twist in the base frame at `q` moving at `qd` (rad/s): linear m/s and
/// angular rad/s, from the geometric Jacobian.
pub fn tool_twist(q: &Joints, qd: &Joints) -> (Vector3<f64>, Vector3<f64>) {
    let (_, j) = tool_and_jacobian(q);
    let v = j * Vector6::from_column_slice(qd);
    (
        v.fixed_rows::<3>(0).into_owned(),
        v.fixed_rows::<3>(3).into_owned(),
    )
}

/// The chain's points in the base frame, base to tool: the base, the six joint origins, the
/// flange and the tool point (for drawing the arm).
pub fn chain_points(q: &Joints) -> [Vector3<f64>; 9] {
    let fixed = &*FIXED;
    let mut t = Isometry3::identity();
    let mut pts = [Vector3::zeros(); 9];
    for (i, qi) in q.iter().enumerate() {
        t *= fixed[i];
        pts[i + 1] = t.translation.vector;
        t *= UnitQuaternion::from_axis_angle(&Vector3::z_axis(), *qi);
    }
    let flange = t * fixed[6];
    pts[7] = flange.translation.vector;
    pts[8] = (flange * tool_from_flange()).translation.vector;
    pts
}

/// Tool pose and the geometric Jacobian (linear rows first) at the tool point.
fn tool_and_jacobian(q: &Joints) -> (Isometry3<f64>, Matrix6<f64>) {
    let fixed = &*FIXED;
    let mut t = Isometry3::identity();
    let mut axes = [Vector3::zeros(); 6];
    let mut origins = [Vector3::zeros(); 6];
    for (i, qi) in q.iter().enumerate() {
        t *= fixed[i];
        axes[i] = t.rotation * Vector3::z();
        origins[i] = t.translation.vector;
        t *= UnitQuaternion::from_axis_angle(&Vector3::z_axis(), *qi);
    }
    let tool = t * fixed[6] * tool_from_flange();
    let p = tool.translation.vector;
    let mut j = Matrix6::zeros();
    for i in 0..6 {
        let lin = axes[i].cross(&(p - origins[i]));
        j.fixed_view_mut::<3, 1>(0, i).copy_from(&lin);
        j.fixed_view_mut::<3, 1>(3, i).copy_from(&axes[i]);
    }
    (tool, j)
}

/// The tool orientation the cup routine uses: tool z straight down, tool x along world +y
/// (Kortex θ = (180°, 0°, 90°), what the Gen3 reports with the gripper over the table).
pub fn down_rotation() -> UnitQuaternion<f64> {
    UnitQuaternion::from_euler_angles(PI, 0.0, FRAC_PI_2)
}

/// The tool pose at `position` pointing straight down.
pub fn tool_down(position: Vector3<f64>) -> Isometry3<f64> {
    Isometry3::from_parts(Translation3::from(position), down_rotation())
}

const IK_MAX_ITERATIONS: usize = 200;
/// Converged: well under the 0.5 mm the cup routine needs.
const IK_POSITION_TOLERANCE: f64 = 1e-7;
const IK_ORIENTATION_TOLERANCE: f64 = 1e-6;
/// Damping: keeps steps bounded near singular configurations.
const IK_DAMPING: f64 = 1e-3;
/// The largest step any joint takes per iteration, so a far seed cannot jump branches.
const IK_MAX_STEP: f64 = 0.2;

fn check_finite(what: &'static str, values: &[f64]) -> Result<(), KinematicsError> {
    match values.iter().find(|v| !v.is_finite()) {
        Some(&value) => Err(KinematicsError::NonFinite { what, value }),
        None => Ok(()),
    }
}

/// Joint values within the position limits, or which one is not.
pub fn check_limits(q: &Joints) -> Result<(), KinematicsError> {
    check_finite("a joint angle", q)?;
    for (i, (v, lim)) in q.iter().zip(POSITION_LIMITS).enumerate() {
        if let Some(l) = lim
            && v.abs() > l
        {
            return Err(KinematicsError::OutsideLimit {
                joint: i + 1,
                value_deg: v.to_degrees(),
                limit_deg: l.to_degrees(),
            });
        }
    }
    Ok(())
}

/// Wrap an angle to (−π, π].
pub fn wrap_pi(a: f64) -> f64 {
    let w = a.rem_euclid(2.0 * PI);
    if w > PI { w - 2.0 * PI } else { w }
}

/// Wrap degrees to (−180, 180]: how Kortex's 0…360 readings are shown and fed to IK.
pub fn wrap_deg(a: f64) -> f64 {
    let w = a.rem_euclid(360.0);
    if w > 180.0 { w - 360.0 } else { w }
}

/// Degrees as Kortex reports them, 0…360.
pub fn to_kortex_deg(a_rad: f64) -> f64 {
    let d = a_rad.to_degrees().rem_euclid(360.0);
    // rem_euclid can round up to exactly 360 for tiny negative angles.
    if d >= 360.0 { 0.0 } else { d }
}

/// Kortex joint readings (degrees, any range) as radians in (−π, π].
pub fn joints_from_kortex_deg(deg: &[f64; 6]) -> Joints {
    deg.map(|d| wrap_deg(d).to_radians())
}

/// Joint angles as degrees in (−180, 180].
pub fn joints_to_deg(q: &Joints) -> [f64; 6] {
    q.map(|v| wrap_deg(v.to_degrees()))
}

/// The continuous joints moved by whole turns to lie within half a turn of `reference`, so
/// that interpolating from `reference` takes the short way round.
pub fn unwrap_near(q: &Joints, reference: &Joints) -> Joints {
    let mut out = *q;
    for i in 0..6 {
        if POSITION_LIMITS[i].is_none() {
            out[i] = reference[i] + wrap_pi(q[i] - reference[i]);
        }
    }
    out
}

/// A Kortex `Pose` (m, degrees; θ extrinsic XYZ: R = Rz(θz)·Ry(θy)·Rx(θx)).
pub fn pose_from_isometry(t: &Isometry3<f64>) -> Pose {
    let (rx, ry, rz) = t.rotation.euler_angles();
    let p = t.translation.vector;
    Pose {
        x: p.x,
        y: p.y,
        z: p.z,
        theta_x: rx.to_degrees(),
        theta_y: ry.to_degrees(),
        theta_z: rz.to_degrees(),
    }
}

/// The isometry of a Kortex `Pose`; non-finite fields are an error.
pub fn isometry_from_pose(p: &Pose) -> Result<Isometry3<f64>, KinematicsError> {
    check_finite(
        "a pose coordinate",
        &[p.x, p.y, p.z, p.theta_x, p.theta_y, p.theta_z],
    )?;
    Ok(Isometry3::from_parts(
        Translation3::new(p.x, p.y, p.z),
        UnitQuaternion::from_euler_angles(
            p.theta_x.to_radians(),
            p.theta_y.to_radians(),
            p.theta_z.to_radians(),
        ),
    ))
}

/// Position and orientation error (world frame) from `current` to `target`.
fn pose_error(target: &Isometry3<f64>, current: &Isometry3<f64>) -> Vector6<f64> {
    let dp = target.translation.vector - current.translation.vector;
    let dr = (target.rotation * current.rotation.inverse()).scaled_axis();
    Vector6::new(dp.x, dp.y, dp.z, dr.x, dr.y, dr.z)
}

fn clamp_to_limits(q: &mut Joints) {
    for (v, lim) in q.iter_mut().zip(POSITION_LIMITS) {
        if let Some(l) = lim {
            *v = v.clamp(-l, l);
        }
    }
}

/// Joint angles that put the tool at `target`, found from `seed` by damped least squares
/// within the joint limits. The solution is the one continuously connected to the seed
/// (the continuous joints are not wrapped), so walking targets gives a smooth path.
pub fn inverse(target: &Isometry3<f64>, seed: &Joints) -> Result<Joints, KinematicsError> {
    check_finite(
        "an IK target coordinate",
        target.translation.vector.as_slice(),
    )?;
    check_finite(
        "an IK target orientation",
        target.rotation.coords.as_slice(),
    )?;
    check_finite("an IK seed joint", seed)?;
    within_reach(&target.translation.vector)?;
    let mut q = *seed;
    clamp_to_limits(&mut q);
    let mut err = Vector6::zeros();
    for _ in 0..IK_MAX_ITERATIONS {
        let (tool, j) = tool_and_jacobian(&q);
        err = pose_error(target, &tool);
        if err.fixed_rows::<3>(0).norm() < IK_POSITION_TOLERANCE
            && err.fixed_rows::<3>(3).norm() < IK_ORIENTATION_TOLERANCE
        {
            return Ok(q);
        }
        // Δq = Jᵀ (J Jᵀ + λ² I)⁻¹ e
        let jjt = j * j.transpose() + Matrix6::identity() * (IK_DAMPING * IK_DAMPING);
        let Some(y) = jjt.cholesky().map(|c| c.solve(&err)) else {
            break;
        };
        let mut dq = j.transpose() * y;
        let largest = dq.amax();
        if largest > IK_MAX_STEP {
            dq *= IK_MAX_STEP / largest;
        }
        for i in 0..6 {
            q[i] += dq[i];
        }
        clamp_to_limits(&mut q);
    }
    let p = target.translation.vector;
    Err(KinematicsError::Unreachable {
        x: p.x,
        y: p.y,
        z: p.z,
        residual_mm: err.fixed_rows::<3>(0).norm() * 1000.0,
        residual_deg: err.fixed_rows::<3>(3).norm().to_degrees(),
    })
}

/// Joint angles putting the tool point at `position` with the tool pointing straight down.
pub fn inverse_down(position: Vector3<f64>, seed: &Joints) -> Result<Joints, KinematicsError> {
    inverse(&tool_down(position), seed)
}

/// The tool rotation's angle from pointing straight down, in radians.
pub fn angle_from_down(tool: &Isometry3<f64>) -> f64 {
    tool.rotation.angle_to(&down_rotation())
}

#[cfg(test)]
mod chain_tests {
    use super::*;

    #[test]
    fn the_chain_ends_at_the_tool_forward_kinematics_gives() {
        for q in [HOME, RETRACT, VERTICAL, [0.3, 0.5, -1.9, 0.2, 0.8, -0.4]] {
            let pts = chain_points(&q);
            let fk = forward(&q);
            assert!((pts[8] - fk.tool.translation.vector).norm() < 1e-12);
            assert!((pts[7] - fk.flange.translation.vector).norm() < 1e-12);
            assert_eq!(pts[0], Vector3::zeros());
        }
        // Straight up: every point on the z axis, the flange at 1.1766 m.
        let up = chain_points(&VERTICAL);
        assert!(up.iter().all(|p| p.x.hypot(p.y) < 0.02));
        assert!((up[7].z - 1.1766).abs() < 1e-3);
    }

    #[test]
    fn no_configuration_reaches_beyond_the_reach_and_straight_up_nearly_reaches_it() {
        let (first_joint, reach) = *REACH;
        let mut q = [0.0; 6];
        for k in 0..2000_u32 {
            // A deterministic walk over the joint space.
            for (i, qi) in q.iter_mut().enumerate() {
                *qi = (f64::from(k) * (0.7 + 0.37 * i as f64)).sin() * 2.6;
            }
            let tool = chain_points(&q)[8];
            assert!((tool - first_joint).norm() <= reach + 1e-12, "{q:?}");
        }
        let up = (chain_points(&VERTICAL)[8] - first_joint).norm();
        assert!(up <= reach && up > reach - 1e-3, "{up} against {reach}");
    }

    #[test]
    fn a_target_beyond_the_reach_is_refused_without_a_search_and_one_within_is_searched() {
        let far = Vector3::new(2.0, 0.0, 0.4);
        let err = inverse(&tool_down(far), &HOME).unwrap_err();
        assert!(
            matches!(err, KinematicsError::OutOfReach { distance_mm, .. } if distance_mm > 1800.0),
            "{err}"
        );
        assert!(err.to_string().contains("beyond the arm's"), "{err}");
        within_reach(&Vector3::new(0.5, 0.0, 0.3)).unwrap();
        let (first_joint, reach) = *REACH;
        within_reach(&(first_joint + Vector3::new(reach * 0.999, 0.0, 0.0))).unwrap();
        within_reach(&(first_joint + Vector3::new(0.0, reach * 1.001, 0.0))).unwrap_err();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wrapping_follows_kortex_conventions() {
        assert_eq!(wrap_deg(359.0), -1.0);
        assert_eq!(wrap_deg(180.0), 180.0);
        assert_eq!(wrap_deg(-180.0), 180.0);
        assert!((to_kortex_deg(-0.5_f64.to_radians()) - 359.5).abs() < 1e-9);
    }

    #[test]
    fn pose_round_trips_through_euler_angles() {
        let p = Pose {
            x: 0.4,
            y: -0.1,
            z: 0.2,
            theta_x: 170.0,
            theta_y: -20.0,
            theta_z: 95.0,
        };
        let back = pose_from_isometry(&isometry_from_pose(&p).unwrap());
        for (a, b) in [
            (p.theta_x, back.theta_x),
            (p.theta_y, back.theta_y),
            (p.theta_z, back.theta_z),
        ] {
            assert!((a - b).abs() < 1e-9, "{a} vs {b}");
        }
    }
}
