//! The physical rig: top disc, flexible rod, bottom disc with its unbalanced
//! mass, and the shell (borehole), by their physical parameters.
//!
//! A [`Rig`] is what a user describes (`drillsim model RIG.toml` reads one);
//! [`urdf::write`] turns it into the URDF file the multibody engine loads, and
//! [`urdf::read`] turns a URDF file into the discretized [`chain::Chain`]
//! that the engine builds. Derived quantities (beam stiffnesses, the
//! gravity-stiffened lateral stiffness, the lumped ROM parameters) are methods
//! here, computed in one place.
//!
//! Frames: z up along the shell axis, the origin on the axis at the clamp
//! (the top disc's lower face), the rod hanging along -z.

pub mod chain;
pub mod provenance;
pub mod urdf;
pub mod view;

use crate::model::params::{RomParams, TiltParams};
use serde::{Deserialize, Serialize};

/// Standard gravity \[m/s^2\].
pub const GRAVITY: f64 = 9.81;

/// The driven top disc.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TopDisc {
    /// Diameter \[m\].
    pub diameter: f64,
    /// Thickness \[m\].
    pub thickness: f64,
    /// Mass \[kg\].
    pub mass: f64,
    /// Moment of inertia about its axis, I1 \[kg m^2\].
    pub inertia: f64,
}

/// The slender rod, clamped to both discs.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Rod {
    /// Length from the clamp to the bottom disc's centre \[m\].
    pub length: f64,
    /// Diameter \[m\].
    pub diameter: f64,
    /// Young's modulus \[Pa\].
    pub youngs_modulus: f64,
    /// Shear modulus \[Pa\].
    pub shear_modulus: f64,
    /// Density \[kg/m^3\].
    pub density: f64,
    /// Number of rigid segments (joints), 1 to 64.
    pub segments: usize,
    /// Damping of each bending hinge \[N m s/rad\].
    #[serde(default)]
    pub bending_damping: f64,
    /// Damping of each torsion hinge \[N m s/rad\].
    #[serde(default)]
    pub torsion_damping: f64,
    /// Pre-curvature: the unloaded rod's free end sits `rho0` off the axis
    /// (along +x), by a uniform rest curvature 2 rho0 / L^2 \[m\].
    #[serde(default)]
    pub rho0: f64,
}

/// The bottom disc (the rotor) that meets the shell.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BottomDisc {
    /// Diameter d \[m\].
    pub diameter: f64,
    /// Thickness \[m\].
    pub thickness: f64,
    /// Mass, without the unbalanced mass \[kg\].
    pub mass: f64,
    /// Moment of inertia about its axis, I2 \[kg m^2\].
    pub inertia: f64,
    /// Non-rotating (external) damping of the disc's lateral motion: a
    /// force `-c v` on the disc's centre from its horizontal velocity in the
    /// world frame (air, the mounting, the shell's support) \[N s/m\].
    /// Unlike the rod's hinge damping, which turns with the rotor and
    /// destabilises whirl above the critical speed, this damping stabilises it.
    #[serde(default)]
    pub stationary_damping: f64,
}

/// The top support's finite bending compliance: a spring-loaded ball joint
/// at the clamp (between the top disc and the rod), bending stiffness about x
/// and y and a torsion stiffness about the axis. Absent: a rigid clamp.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Support {
    /// Rotational stiffness of the clamp in bending, about x and y \[N m/rad\].
    pub bending_stiffness: f64,
    /// Rotational stiffness of the clamp about the axis \[N m/rad\]; when
    /// not given, [`Support::STIFF_TORSION`] times the rod's GJ/L (a clamp
    /// that is rigid in torsion compared with the rod).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub torsion_stiffness: Option<f64>,
}

impl Support {
    /// The default torsion stiffness of the clamp, in units of the rod's GJ/L.
    pub const STIFF_TORSION: f64 = 100.0;
}

/// The unbalanced point mass on the bottom disc.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Imbalance {
    /// Mass m_b \[kg\].
    pub mass: f64,
    /// Distance from the disc axis e \[m\] (at angle 0, along the disc's x).
    pub radius: f64,
}

/// The fixed hollow cylinder around the bottom disc.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Shell {
    /// Inner diameter D \[m\].
    pub inner_diameter: f64,
    /// Wall thickness \[m\].
    pub wall: f64,
    /// Length along the axis (drawing only) \[m\].
    pub length: f64,
    /// Radial contact stiffness K_p \[N/m\] (`contact_stiffness` in the file).
    #[serde(rename = "contact_stiffness")]
    pub k_p: f64,
    /// Radial contact damping \[N s/m\].
    #[serde(default)]
    pub contact_damping: f64,
}

/// The whole rig by its physical parameters.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Rig {
    /// Name (the URDF robot name).
    pub name: String,
    /// The driven top disc.
    pub top_disc: TopDisc,
    /// The rod.
    pub rod: Rod,
    /// The bottom disc.
    pub bottom_disc: BottomDisc,
    /// The unbalanced mass.
    pub imbalance: Imbalance,
    /// The shell.
    pub shell: Shell,
    /// The top support's bending compliance (absent: a rigid clamp).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub support: Option<Support>,
    /// Where each parameter's value comes from (the `[provenance]` table).
    #[serde(default, skip_serializing_if = "std::collections::BTreeMap::is_empty")]
    pub provenance: provenance::Table,
}

/// Aluminium density \[kg/m^3\].
const ALUMINIUM: f64 = 2700.0;

impl Rig {
    /// The dissertation's lab rig (Sec. 2.1, Table 3.3): a 0.2032 m top disc,
    /// a 6.35 mm aluminium rod 0.885 m long in 8 segments, a 0.152 m bottom
    /// disc of 0.708 kg with 28 g at 0.0635 m, a shell of 0.191 m inner diameter.
    /// Disc thicknesses follow from their masses (and I1) in aluminium.
    pub fn lab() -> Self {
        let r_top: f64 = 0.5 * 0.2032;
        let i1 = 5.9e-3;
        let m_top = 2.0 * i1 / (r_top * r_top);
        let r_bot: f64 = 0.5 * 0.152;
        let m_bot = 0.708;
        Rig {
            name: "lab-rig-nominal".into(),
            top_disc: TopDisc {
                diameter: 2.0 * r_top,
                thickness: m_top / (ALUMINIUM * std::f64::consts::PI * r_top * r_top),
                mass: m_top,
                inertia: i1,
            },
            rod: Rod {
                length: 0.885,
                diameter: 6.35e-3,
                youngs_modulus: 69e9,
                shear_modulus: 26e9,
                density: ALUMINIUM,
                segments: 8,
                bending_damping: 0.0,
                torsion_damping: 0.0,
                rho0: 0.0,
            },
            bottom_disc: BottomDisc {
                diameter: 2.0 * r_bot,
                thickness: m_bot / (ALUMINIUM * std::f64::consts::PI * r_bot * r_bot),
                mass: m_bot,
                inertia: 1.9e-3,
                stationary_damping: 0.0,
            },
            imbalance: Imbalance {
                mass: 0.028,
                radius: 0.0635,
            },
            shell: Shell {
                inner_diameter: 0.191,
                wall: 5.08e-3,
                length: 0.06,
                k_p: 2.7e5,
                contact_damping: 0.0,
            },
            support: None,
            provenance: Default::default(),
        }
    }

    /// Bending stiffness EI \[N m^2\].
    pub fn ei(&self) -> f64 {
        self.rod.youngs_modulus * std::f64::consts::PI * self.rod.diameter.powi(4) / 64.0
    }

    /// Torsional stiffness GJ \[N m^2\].
    pub fn gj(&self) -> f64 {
        self.rod.shear_modulus * std::f64::consts::PI * self.rod.diameter.powi(4) / 32.0
    }

    /// Mass of the rod \[kg\].
    pub fn rod_mass(&self) -> f64 {
        self.rod.density * std::f64::consts::PI * 0.25 * self.rod.diameter.powi(2) * self.rod.length
    }

    /// Cantilever tip stiffness \[N/m\] (no gravity, tip free to tilt): 3EI/L^3
    /// on a rigid clamp; on a compliant one the clamp's rotation adds its
    /// compliance in series, 1/K = L^3/(3EI) + L^2/k_s.
    pub fn lateral_stiffness(&self) -> f64 {
        let l = self.rod.length;
        let beam = 3.0 * self.ei() / l.powi(3);
        match self.support {
            None => beam,
            Some(s) => 1.0 / (1.0 / beam + l * l / s.bending_stiffness),
        }
    }

    /// The clamp's torsion stiffness, if the rig has a compliant support
    /// (the default of [`Support::torsion_stiffness`] applied) \[N m/rad\].
    pub fn support_torsion_stiffness(&self) -> Option<f64> {
        self.support.map(|s| {
            s.torsion_stiffness
                .unwrap_or(Support::STIFF_TORSION * self.gj() / self.rod.length)
        })
    }

    /// Torsional stiffness GJ/L \[N m/rad\], in series with the clamp's.
    pub fn torsional_stiffness(&self) -> f64 {
        let rod = self.gj() / self.rod.length;
        match self.support_torsion_stiffness() {
            None => rod,
            Some(k) => 1.0 / (1.0 / rod + 1.0 / k),
        }
    }

    /// Mass hanging from the rod's lower end: the disc and the unbalanced mass \[kg\].
    pub fn hanging_mass(&self) -> f64 {
        self.bottom_disc.mass + self.imbalance.mass
    }

    /// Lateral tip stiffness of the cantilever tensioned by the hanging
    /// weight T (rod weight neglected): K = T k / (k L - tanh(k L)), k^2 = T/EI
    /// \[N/m\], on a rigid clamp (the support's compliance is not included).
    pub fn gravity_stiffened_lateral_stiffness(&self) -> f64 {
        let t = self.hanging_mass() * GRAVITY;
        let k = (t / self.ei()).sqrt();
        let l = self.rod.length;
        t * k / (k * l - (k * l).tanh())
    }

    /// Clearance (D - d)/2 \[m\].
    pub fn clearance(&self) -> f64 {
        0.5 * (self.shell.inner_diameter - self.bottom_disc.diameter)
    }

    /// The lumped parameters of a reduced-order model of this rig from beam
    /// theory (K_r = K_t = 3EI/L^3, K_tor = GJ/L), for comparison and
    /// reconstruction; `drillsim reduce` identifies them from the multibody
    /// model instead.
    pub fn rom_params(&self) -> RomParams {
        let k = self.lateral_stiffness();
        RomParams {
            m: self.bottom_disc.mass,
            m_b: self.imbalance.mass,
            e: self.imbalance.radius,
            i1: self.top_disc.inertia,
            i2: self.bottom_disc.inertia,
            i3: 0.5 * self.bottom_disc.inertia,
            k_r: k,
            k_t: k,
            k_tor: self.torsional_stiffness(),
            k_p: self.shell.k_p,
            shell_diameter: self.shell.inner_diameter,
            rotor_diameter: self.bottom_disc.diameter,
            rho0: self.rod.rho0,
            c_r: 0.0,
            c_t: 0.0,
            c_tor: 0.0,
            tilt: self.tilt_params(),
        }
    }

    /// What the tilting-disc models read beyond the lumped parameters: the
    /// rod's length, the clamp's compliance (`1 / support.bending_stiffness`,
    /// 0 on a rigid clamp), the disc's thickness, the imbalance's height (the
    /// URDF puts it on the disc's upper face, `h/2`), the rod's mass, gravity.
    pub fn tilt_params(&self) -> TiltParams {
        TiltParams {
            rod_length: self.rod.length,
            clamp_compliance: self.support.map_or(0.0, |s| 1.0 / s.bending_stiffness),
            disc_thickness: self.bottom_disc.thickness,
            imbalance_height: 0.5 * self.bottom_disc.thickness,
            rod_mass: self.rod_mass(),
            gravity: GRAVITY,
        }
    }

    /// Checks the physical rules; the error names the field and the rule.
    pub fn validate(&self) -> Result<(), (String, f64, String)> {
        let pos = [
            ("top_disc.diameter", self.top_disc.diameter),
            ("top_disc.thickness", self.top_disc.thickness),
            ("top_disc.mass", self.top_disc.mass),
            ("top_disc.inertia", self.top_disc.inertia),
            ("rod.length", self.rod.length),
            ("rod.diameter", self.rod.diameter),
            ("rod.youngs_modulus", self.rod.youngs_modulus),
            ("rod.shear_modulus", self.rod.shear_modulus),
            ("rod.density", self.rod.density),
            ("bottom_disc.diameter", self.bottom_disc.diameter),
            ("bottom_disc.thickness", self.bottom_disc.thickness),
            ("bottom_disc.mass", self.bottom_disc.mass),
            ("bottom_disc.inertia", self.bottom_disc.inertia),
            ("shell.inner_diameter", self.shell.inner_diameter),
            ("shell.wall", self.shell.wall),
            ("shell.length", self.shell.length),
            ("shell.contact_stiffness", self.shell.k_p),
        ];
        for (k, v) in pos {
            if !(v.is_finite() && v > 0.0) {
                return Err((k.into(), v, "must be a finite number > 0".into()));
            }
        }
        let nonneg = [
            ("rod.bending_damping", self.rod.bending_damping),
            ("rod.torsion_damping", self.rod.torsion_damping),
            ("rod.rho0", self.rod.rho0),
            ("imbalance.mass", self.imbalance.mass),
            ("imbalance.radius", self.imbalance.radius),
            ("shell.contact_damping", self.shell.contact_damping),
            (
                "bottom_disc.stationary_damping",
                self.bottom_disc.stationary_damping,
            ),
        ];
        for (k, v) in nonneg {
            if !(v.is_finite() && v >= 0.0) {
                return Err((k.into(), v, "must be a finite number >= 0".into()));
            }
        }
        if let Some(s) = self.support {
            let ks = [
                ("support.bending_stiffness", Some(s.bending_stiffness)),
                ("support.torsion_stiffness", s.torsion_stiffness),
            ];
            for (k, v) in ks {
                if let Some(v) = v.filter(|v| !(v.is_finite() && *v > 0.0)) {
                    return Err((k.into(), v, "must be a finite number > 0".into()));
                }
            }
        }
        if !(1..=64).contains(&self.rod.segments) {
            return Err((
                "rod.segments".into(),
                self.rod.segments as f64,
                "must be an integer from 1 to 64".into(),
            ));
        }
        if self.bottom_disc.diameter >= self.shell.inner_diameter {
            return Err((
                "bottom_disc.diameter".into(),
                self.bottom_disc.diameter,
                format!(
                    "must be smaller than the shell's inner diameter ({} m)",
                    self.shell.inner_diameter
                ),
            ));
        }
        if self.imbalance.radius > 0.5 * self.bottom_disc.diameter {
            return Err((
                "imbalance.radius".into(),
                self.imbalance.radius,
                format!(
                    "the unbalanced mass must sit on the disc: radius <= d/2 = {} m",
                    0.5 * self.bottom_disc.diameter
                ),
            ));
        }
        if self.rod.rho0 >= self.clearance() {
            return Err((
                "rod.rho0".into(),
                self.rod.rho0,
                format!(
                    "the unloaded disc must be clear of the shell: rho0 < (D - d)/2 = {} m",
                    self.clearance()
                ),
            ));
        }
        Ok(())
    }
}

/// Reads and validates a rig file (TOML, the fields of [`Rig`]).
pub fn load(path: &std::path::Path) -> Result<Rig, String> {
    let file = path.display();
    let text = crate::fsio::read_bounded(path, "a rig").map_err(|e| format!("{file}: {e}"))?;
    let rig: Rig = toml::from_str(&text).map_err(|e| {
        let line = e
            .span()
            .map(|s| text[..s.start.min(text.len())].matches('\n').count() + 1);
        match line {
            Some(l) => format!("{file}:{l}: {}", e.message().trim()),
            None => format!("{file}: {}", e.message().trim()),
        }
    })?;
    rig.validate()
        .map_err(|(key, value, rule)| format!("{file}: key `{key}` = {value}: {rule}"))?;
    provenance::check(&rig).map_err(|e| format!("{file}: {e}"))?;
    Ok(rig)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lab_rig_matches_table_3_3_stiffnesses() {
        let r = Rig::lab();
        // The stated values: GJ/L = 4.69 N m/rad, 3EI/L^3 = 23.8 N/m.
        assert!((r.torsional_stiffness() - 4.69).abs() < 0.01);
        assert!((r.lateral_stiffness() - 23.8).abs() < 0.1);
        // About 33 N/m with gravity.
        let kg = r.gravity_stiffened_lateral_stiffness();
        assert!((30.0..36.0).contains(&kg), "{kg}");
        assert!(r.validate().is_ok());
    }

    #[test]
    fn tensioned_cantilever_tends_to_3ei_over_l3_without_tension() {
        let mut r = Rig::lab();
        r.bottom_disc.mass = 1e-4;
        r.imbalance.mass = 0.0;
        let k = r.gravity_stiffened_lateral_stiffness();
        assert!((k / r.lateral_stiffness() - 1.0).abs() < 1e-3, "{k}");
    }
}
