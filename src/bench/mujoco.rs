//! The rig side by side with MuJoCo (`drillsim bench --engine rapier
//! --against mujoco`, `benches/against-mujoco.sh`): the same rig built in
//! MuJoCo by `benches/mujoco_rig.py` in its own pinned venv, both engines'
//! real-time factors free and in sustained contact, and what each gets right.

use super::rapier::{rolling_ratio_error, step_cost_with, stick_creep, CONTACT_SETTLING};
use crate::multibody::RapierSettings;
use rapier3d_f64::prelude::MassMatrixAssembly;

/// The MuJoCo benchmark's virtual environment: `DRILLSIM_MUJOCO_VENV`, or
/// `~/.cache/drillsim-mujoco-venv`.
fn mujoco_venv() -> std::path::PathBuf {
    match std::env::var_os("DRILLSIM_MUJOCO_VENV") {
        Some(p) => p.into(),
        None => std::path::Path::new(&std::env::var_os("HOME").unwrap_or_default())
            .join(".cache/drillsim-mujoco-venv"),
    }
}

/// The pinned MuJoCo of the comparison.
pub const MUJOCO: &str = "mujoco==4.0.1";

/// Runs `benches/mujoco_rig.py` (making its venv with the pinned MuJoCo if
/// needed) on `model` at the given segment counts and time steps, and
/// returns its JSON.
fn run_mujoco(model: &str, sizes: &[usize], dts: &[f64]) -> Result<serde_json::Value, String> {
    use std::process::Command;
    let venv = mujoco_venv();
    let python = venv.join("bin/python");
    let ok = Command::new(&python)
        .args([
            "-c",
            "import mujoco, sys; sys.exit(mujoco.__version__ != '4.0.1')",
        ])
        .status()
        .map(|s| s.success())
        .unwrap_or(false);
    if !ok {
        eprintln!("installing {MUJOCO} into {}", venv.display());
        let made = Command::new("python3")
            .args(["-m", "venv"])
            .arg(&venv)
            .status()
            .map_err(|e| format!("cannot run python3 -m venv {}: {e}", venv.display()))?;
        let pip = Command::new(venv.join("bin/pip"))
            .args(["install", "--disable-pip-version-check", "--quiet", MUJOCO])
            .status()
            .map_err(|e| format!("cannot run {}: {e}", venv.join("bin/pip").display()))?;
        if !(made.success() && pip.success()) {
            return Err(format!(
                "could not install {MUJOCO} into {}",
                venv.display()
            ));
        }
    }
    let list = |v: Vec<String>| v.join(",");
    let out = Command::new(&python)
        .arg(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/benches/mujoco_rig.py"
        ))
        .arg(model)
        .arg(list(sizes.iter().map(|n| n.to_string()).collect()))
        .arg(list(dts.iter().map(|d| format!("{d:e}")).collect()))
        .stderr(std::process::Stdio::inherit())
        .output()
        .map_err(|e| format!("cannot run {} benches/mujoco_rig.py: {e}", python.display()))?;
    if !out.status.success() {
        return Err(format!("benches/mujoco_rig.py failed ({})", out.status));
    }
    serde_json::from_slice(&out.stdout).map_err(|e| format!("benches/mujoco_rig.py output: {e}"))
}

/// The rig in drillsim and in MuJoCo side by side (`drillsim bench --engine
/// rapier --against mujoco`): ms per step and real-time factors free and in
/// contact at N = 8, 16, 32 and dt = 2e-4, 1e-4, their ratio, and at N = 8
/// each engine's stick creep and rolling ratio.
pub fn against_mujoco(reps: usize) -> Result<String, String> {
    let (sizes, dts) = ([8usize, 16, 32], [2e-4, 1e-4]);
    let model = concat!(env!("CARGO_MANIFEST_DIR"), "/models/lab-rig-nominal.toml");
    let mj = run_mujoco(model, &sizes, &dts)?;
    let runs = mj["runs"].as_array().cloned().unwrap_or_default();
    let mut s = format!(
        "the lab rig in drillsim (Rapier, patched) and in MuJoCo {} ({} integrator, shell of {} boxes); \
         contact: pushed on the wall and settled for {CONTACT_SETTLING} s first (share: of the timed steps in contact)\n  \
         N  dt [s]   contact  share ours/mj  drillsim [ms]  drillsim RTF  mujoco [ms]  mujoco RTF  RTF ratio\n",
        mj["mujoco"].as_str().unwrap_or("?"),
        mj["integrator"].as_str().unwrap_or("?"),
        mj["ring_boxes"]
    );
    let mut accuracy = String::new();
    for &n in &sizes {
        for &dt in &dts {
            let row = runs.iter().find(|r| {
                r["segments"].as_u64() == Some(n as u64)
                    && (r["dt"].as_f64().unwrap_or(0.0) / dt - 1.0).abs() < 1e-9
            });
            for contact in [false, true] {
                let steps = if n >= 32 { 1000 } else { 2000 };
                let timed =
                    step_cost_with(n, contact, dt, steps, reps, MassMatrixAssembly::Articulated);
                let ours = timed.per_step;
                let key = if contact { "contact" } else { "free" };
                let theirs = row
                    .and_then(|r| r[format!("{key}_per_step")].as_f64())
                    .unwrap_or(f64::NAN);
                let their_share = row
                    .and_then(|r| r[format!("{key}_contact_share")].as_f64())
                    .unwrap_or(f64::NAN);
                s += &format!(
                    "{n:>3}  {dt:<7.1e}  {:<7}  {:>6.2}/{:<6.2}  {:>13.4}  {:>12.2}  {:>11.4}  {:>10.2}  {:>9.2}\n",
                    if contact { "yes" } else { "no" },
                    timed.contact_share,
                    their_share,
                    ours * 1e3,
                    dt / ours,
                    theirs * 1e3,
                    dt / theirs,
                    theirs / ours
                );
            }
            if n == 8 {
                let get = |k: &str| row.and_then(|r| r[k].as_f64()).unwrap_or(f64::NAN);
                let base = RapierSettings {
                    dt,
                    ..Default::default()
                };
                accuracy += &format!(
                    "  {dt:<7.1e}  {:>15.1e}  {:>13.1e}  {:>18.3}  {:>16.3}\n",
                    stick_creep(base),
                    get("stick_creep"),
                    100.0 * rolling_ratio_error(base),
                    100.0 * get("rolling_ratio_error")
                );
            }
        }
    }
    s += "what each gets right at N = 8 (creep: slip speed under 0.9 mu_s N; rolling: whirl/spin vs -d/(D-d))\n  \
          dt [s]   creep drillsim  creep mujoco  rolling drillsim [%]  rolling mujoco [%]\n";
    s += &accuracy;
    Ok(s)
}
