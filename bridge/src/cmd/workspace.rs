//! `bridge workspace`: the workspace of the X-2 (Table 1) at a spread angle
//! (maximum pitch and roll both ways, the home slider position) and the
//! inverse kinematics of one cockpit pose.
//!
//! Degrees at this edge only; everything inside is SI (rad, m).

use super::design::check_phi;
use anyhow::{bail, Context};
use clap::Args;
use cueing::frames::EulerPose;
use cueing::kinematics::{Geometry, X360};
use serde::Serialize;

/// Arguments of `bridge workspace`.
#[derive(Debug, Args)]
pub struct WorkspaceArgs {
    /// Spread angle φ, degrees, in (0, 90).
    #[arg(long, default_value_t = 45.0)]
    pub phi: f64,
    /// A cockpit pose `yaw,pitch,roll` in degrees to run through the inverse
    /// kinematics.
    #[arg(long, allow_hyphen_values = true)]
    pub pose: Option<String>,
    /// Print the result as JSON.
    #[arg(long)]
    pub json: bool,
}

#[derive(Serialize)]
struct PoseReport {
    yaw_deg: f64,
    pitch_deg: f64,
    roll_deg: f64,
    p1_m: Option<f64>,
    p2_m: Option<f64>,
    turntable_deg: Option<f64>,
    base_pitch_deg: Option<f64>,
    base_roll_deg: Option<f64>,
    error: Option<String>,
}

#[derive(Serialize)]
struct WorkspaceReport {
    phi_deg: f64,
    pitch_up_max_deg: f64,
    pitch_down_max_deg: f64,
    roll_left_max_deg: f64,
    roll_right_max_deg: f64,
    home_slider_m: f64,
    p_min_m: f64,
    p_max_m: f64,
    tilt_limit_deg: f64,
    pose: Option<PoseReport>,
}

fn parse_pose(text: &str) -> anyhow::Result<EulerPose> {
    let v: Vec<f64> = text
        .split(',')
        .map(|s| s.trim().parse::<f64>())
        .collect::<Result<_, _>>()
        .with_context(|| format!("--pose {text:?}: expected yaw,pitch,roll in degrees"))?;
    if v.len() != 3 || v.iter().any(|x| !x.is_finite()) {
        bail!("--pose {text:?}: expected three finite numbers yaw,pitch,roll in degrees");
    }
    Ok(EulerPose::from_degrees(v[0], v[1], v[2]))
}

/// Runs `bridge workspace`.
pub fn run_workspace(args: WorkspaceArgs) -> anyhow::Result<()> {
    let phi = check_phi(args.phi, "--phi")?;
    let geometry = Geometry::table1_at(phi)?;
    let seat = X360::new(geometry, cueing::kinematics::x360::DEFAULT_SLIDER_SPEED)?;
    let x2 = seat.x2();
    let pitch = x2.pitch_interval_at_roll(0.0);
    let roll = x2.roll_interval_at_pitch(0.0);
    let pose = match &args.pose {
        Some(text) => {
            let pose = parse_pose(text)?;
            let mut r = PoseReport {
                yaw_deg: pose.yaw.to_degrees(),
                pitch_deg: pose.pitch.to_degrees(),
                roll_deg: pose.roll.to_degrees(),
                p1_m: None,
                p2_m: None,
                turntable_deg: None,
                base_pitch_deg: None,
                base_roll_deg: None,
                error: None,
            };
            if let Ok((base, _)) = X360::split(&pose) {
                r.base_pitch_deg = Some(base.pitch.to_degrees());
                r.base_roll_deg = Some(base.roll.to_degrees());
            }
            match seat.inverse(&pose) {
                Ok(m) => {
                    r.p1_m = Some(m.p1);
                    r.p2_m = Some(m.p2);
                    r.turntable_deg = Some(m.turntable.to_degrees());
                }
                Err(e) => r.error = Some(e.to_string()),
            }
            Some(r)
        }
        None => None,
    };
    let report = WorkspaceReport {
        phi_deg: args.phi,
        pitch_up_max_deg: (-pitch.lo).to_degrees(),
        pitch_down_max_deg: pitch.hi.to_degrees(),
        roll_left_max_deg: roll.hi.to_degrees(),
        roll_right_max_deg: (-roll.lo).to_degrees(),
        home_slider_m: geometry.home_slider(),
        p_min_m: geometry.p_min(),
        p_max_m: geometry.p_max(),
        tilt_limit_deg: x2.tilt_limit().to_degrees(),
        pose,
    };
    if args.json {
        println!("{}", serde_json::to_string_pretty(&report)?);
        return Ok(());
    }
    println!("X-2 (Table 1) at φ = {:.3}°", report.phi_deg);
    println!(
        "  β_max {:.3}° nose up (both sliders at p_min), {:.3}° nose down (at p_max)",
        report.pitch_up_max_deg, report.pitch_down_max_deg
    );
    println!(
        "  γ_max {:.3}° left side up, {:.3}° right side up",
        report.roll_left_max_deg, report.roll_right_max_deg
    );
    println!(
        "  home slider {:.5} m (stroke {:.4}–{:.4} m); reachable tilt up to {:.2}°",
        report.home_slider_m, report.p_min_m, report.p_max_m, report.tilt_limit_deg
    );
    if let Some(p) = &report.pose {
        println!(
            "  pose yaw {:.3}°, pitch {:.3}°, roll {:.3}°:",
            p.yaw_deg, p.pitch_deg, p.roll_deg
        );
        if let (Some(b), Some(r)) = (p.base_pitch_deg, p.base_roll_deg) {
            println!("    base pitch {b:.4}°, base roll {r:.4}°");
        }
        match (&p.error, p.p1_m, p.p2_m, p.turntable_deg) {
            (None, Some(p1), Some(p2), Some(t)) => {
                println!("    p1 = {p1:.6} m, p2 = {p2:.6} m, turntable = {t:.4}°")
            }
            (Some(e), ..) => println!("    unreachable: {e}"),
            _ => {}
        }
    }
    if let Some(p) = &report.pose {
        if let Some(e) = &p.error {
            bail!("pose is outside the workspace: {e}");
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn poses_parse_and_reject() {
        let p = parse_pose("10,-5,3").unwrap();
        assert!((p.pitch.to_degrees() + 5.0).abs() < 1e-12);
        for bad in ["10,5", "a,b,c", "1,2,inf"] {
            let e = format!("{:#}", parse_pose(bad).unwrap_err());
            assert!(e.contains("--pose"), "{bad} -> {e}");
        }
    }
}
