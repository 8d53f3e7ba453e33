//! What `--verify` checks beyond the learner's decisions: every header field is one this build
//! could have written, and every recorded arm state is one an arm could be in — finite, within
//! the Gen3's joint limits, its tool where its joints put it, and after a step over the cell the
//! cup was pushed to, as the header's calibration places that cell on the table.

use super::{ArmRecord, Header};
use crate::arm::ArmKind;
use crate::arm::calibration::Calibration;
use crate::arm::kinematics::{POSITION_LIMITS, forward};
use crate::task::Cell;

/// The modes a session is recorded in.
const MODES: [&str; 2] = ["teach", "autoplay"];
/// How far the tool may be from where the joints put it: the simulator is exact; a real
/// Gen3's own kinematics differ from this model by well under a centimetre.
const TOOL_FROM_JOINTS: f64 = 0.01;
/// How far past a joint's limit a real arm's reading may be (degrees).
const JOINT_SLACK_DEG: f64 = 0.5;

/// The header's fields, beyond the run's parameters (which `Session::new` checks): the mode,
/// the creation time, the program, and the arm's kind, address and calibration.
pub fn check_header(header: &Header) -> Result<Option<Calibration>, String> {
    if let Ok(value) = serde_json::to_value(header)
        && let Some((field, text)) = control_string(&value, String::new())
    {
        return Err(format!(
            "header field '{field}' is {text:?}, which holds control characters (a terminal \
             would act on them)"
        ));
    }
    if !MODES.contains(&header.mode.as_str()) {
        return Err(format!(
            "header field 'mode' is {:?}: a session is recorded by {}",
            header.mode,
            MODES.join(" or ")
        ));
    }
    if !is_utc_timestamp(&header.created) {
        return Err(format!(
            "header field 'created' is {:?}, not a UTC time like \"2026-12-07T02:34:56Z\"",
            header.created
        ));
    }
    if !header.program.starts_with("amps-lab ") || header.program.chars().any(char::is_control) {
        return Err(format!(
            "header field 'program' is {:?}, not \"amps-lab VERSION\"",
            header.program
        ));
    }
    let arm = &header.arm;
    match (arm.kind, &arm.address) {
        (ArmKind::Kortex, None) => {
            return Err("header field 'arm.address' is missing for a Kortex arm".into());
        }
        (ArmKind::None | ArmKind::Sim, Some(_)) => {
            return Err(format!(
                "header field 'arm.address' is given for an arm of kind {}",
                arm.kind
            ));
        }
        _ => {}
    }
    let calibration = match (&arm.calibration, arm.kind) {
        (None, ArmKind::None) => return Ok(None),
        (Some(_), ArmKind::None) => {
            return Err("header field 'arm.calibration' is given for a session with no arm".into());
        }
        (None, _) => return Err("header field 'arm.calibration' is missing".into()),
        (Some(value), _) => <Calibration as serde::Deserialize>::deserialize(value)
            .map_err(|e| format!("header field 'arm.calibration': {e}"))?,
    };
    calibration
        .validate()
        .map_err(|e| format!("header field 'arm.calibration': {e}"))?;
    if calibration.grid.size != header.config.grid {
        return Err(format!(
            "header field 'arm.calibration' places a {n}×{n} grid on the table for a {g}×{g} run",
            n = calibration.grid.size,
            g = header.config.grid
        ));
    }
    Ok(Some(calibration))
}

/// An `arm` event after a step that left the cup in `cell`.
pub fn check_arm_state(
    record: &ArmRecord,
    calibration: Option<&Calibration>,
    cell: Cell,
) -> Result<(), String> {
    let s = &record.state;
    let t = &s.tool;
    let others = [t.x, t.y, t.z, t.theta_x, t.theta_y, t.theta_z, s.gripper];
    if let Some(bad) = s.joints_deg.iter().chain(&others).find(|v| !v.is_finite()) {
        return Err(format!("the arm state holds {bad}, not a finite number"));
    }
    if !(0.0..=1.0).contains(&s.gripper) {
        return Err(format!(
            "the arm state's gripper is {}, outside 0 (open) … 1 (closed)",
            s.gripper
        ));
    }
    for (j, (&deg, limit)) in s.joints_deg.iter().zip(POSITION_LIMITS).enumerate() {
        let limit = limit.map_or(180.0, f64::to_degrees) + JOINT_SLACK_DEG;
        if deg.abs() > limit {
            return Err(format!(
                "the arm state's joint {} is at {deg}°, beyond its limit of ±{:.1}°",
                j + 1,
                limit - JOINT_SLACK_DEG
            ));
        }
    }
    let joints = s.joints_deg.map(f64::to_radians);
    let from_joints = forward(&joints).tool.translation.vector;
    let off = ((from_joints.x - t.x).powi(2)
        + (from_joints.y - t.y).powi(2)
        + (from_joints.z - t.z).powi(2))
    .sqrt();
    if off > TOOL_FROM_JOINTS {
        return Err(format!(
            "the arm state's tool (x {:.3}, y {:.3}, z {:.3}) is {off:.3} m from where its \
             joints put it",
            t.x, t.y, t.z
        ));
    }
    if let Some(cal) = calibration {
        let [x, y] = cal.table_xy(f64::from(cell.row), f64::from(cell.col));
        let away = (t.x - x).hypot(t.y - y);
        if away > cal.cell_length / 2.0 {
            return Err(format!(
                "the arm state's tool is {away:.3} m from cell {cell}, where the step left the cup"
            ));
        }
    }
    Ok(())
}

/// The first string in `value` (a header as JSON) with a control character (C0, DEL, C1), and
/// its field's path (`config.profile.name`).
fn control_string(value: &serde_json::Value, path: String) -> Option<(String, String)> {
    use serde_json::Value;
    let field = |k: &str| {
        if path.is_empty() {
            k.to_owned()
        } else {
            format!("{path}.{k}")
        }
    };
    match value {
        Value::String(s) if s.chars().any(char::is_control) => Some((path, s.clone())),
        Value::Object(map) => map.iter().find_map(|(k, v)| control_string(v, field(k))),
        Value::Array(items) => items
            .iter()
            .enumerate()
            .find_map(|(i, v)| control_string(v, format!("{path}[{i}]"))),
        _ => None,
    }
}

/// `YYYY-MM-DDTHH:MM:SSZ` with a real month, day, hour, minute and second.
fn is_utc_timestamp(text: &str) -> bool {
    let b = text.as_bytes();
    let digits = |r: std::ops::Range<usize>| {
        b.get(r.clone())
            .filter(|d| d.iter().all(u8::is_ascii_digit))
            .and_then(|d| std::str::from_utf8(d).ok()?.parse::<u32>().ok())
    };
    b.len() == 20
        && [
            (4, b'-'),
            (7, b'-'),
            (10, b'T'),
            (13, b':'),
            (16, b':'),
            (19, b'Z'),
        ]
        .iter()
        .all(|&(i, c)| b[i] == c)
        && digits(0..4).is_some()
        && digits(5..7).is_some_and(|m| (1..=12).contains(&m))
        && digits(8..10).is_some_and(|d| (1..=31).contains(&d))
        && digits(11..13).is_some_and(|h| h < 24)
        && digits(14..16).is_some_and(|m| m < 60)
        && digits(17..19).is_some_and(|s| s < 61)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn timestamps_are_checked_field_by_field() {
        assert!(is_utc_timestamp("2026-12-07T02:34:56Z"));
        for bad in [
            "garbage",
            "2026-13-07T02:34:56Z",
            "2026-12-07 02:34:56Z",
            "2026-12-07T24:00:00Z",
            "2026-12-07T02:34:56",
            "2026-12-07T02:34:56Z ",
        ] {
            assert!(!is_utc_timestamp(bad), "{bad}");
        }
    }
}
