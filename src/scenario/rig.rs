//! The `[rig]` and `[rapier]` tables: which rig a scenario runs (a shipped
//! parameter table, a URDF, the built-in lab rig) with its overrides, and
//! the multibody's fixed-step settings.
//!
//! Parsing only reads and checks the keys ([`parse`]: a [`RigRequest`]); the
//! URDF is read, and a reduced-order model identified from it, by the prepare
//! step ([`crate::run::prepare`]), after which [`finish`] applies the
//! overrides and checks what depends on the rig (d < D, e <= d/2, ...).

use super::check::{Checker, ScenarioError};
use super::ModelKind;
use super::RigSetup;
use crate::model::params::{table, RomParams, TABLES};
use crate::multibody::RapierSettings;
use crate::rig::chain::Chain;
use crate::rig::Rig;
use serde::Deserialize;

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawRig {
    pub(super) urdf: Option<String>,
    pub(super) segments: Option<usize>,
    pub(super) table: Option<String>,
    pub(super) m: Option<f64>,
    pub(super) m_b: Option<f64>,
    pub(super) e: Option<f64>,
    pub(super) imbalance_angle: Option<f64>,
    pub(super) i1: Option<f64>,
    pub(super) i2: Option<f64>,
    pub(super) i3: Option<f64>,
    pub(super) k_r: Option<f64>,
    pub(super) k_t: Option<f64>,
    pub(super) k_tor: Option<f64>,
    pub(super) k_p: Option<f64>,
    pub(super) shell_diameter: Option<f64>,
    pub(super) rotor_diameter: Option<f64>,
    pub(super) rho0: Option<f64>,
    pub(super) c_r: Option<f64>,
    pub(super) c_t: Option<f64>,
    pub(super) c_tor: Option<f64>,
    pub(super) rod_length: Option<f64>,
    pub(super) clamp_compliance: Option<f64>,
    pub(super) disc_thickness: Option<f64>,
    pub(super) imbalance_height: Option<f64>,
    pub(super) rod_mass: Option<f64>,
    pub(super) gravity: Option<f64>,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawRapier {
    pub(super) dt: Option<f64>,
    pub(super) substeps: Option<usize>,
    pub(super) pgs_iterations: Option<usize>,
    pub(super) stick_speed: Option<f64>,
    pub(super) gravity: Option<bool>,
    pub(super) contact_numerical_damping: Option<f64>,
    pub(super) spring_implicitness: Option<f64>,
    pub(super) coriolis_implicitness: Option<f64>,
}

/// What a scenario's `[rig]` table asks for, checked but not yet read.
#[derive(Debug, Clone, PartialEq)]
pub enum RigRequest {
    /// A reduced-order model: lumped parameters from `base`, then the
    /// overrides (dotted key and value, in the order of the schema).
    Rom {
        /// Where the lumped parameters come from.
        base: RomBase,
        /// The `[rig]` parameters given, checked.
        overrides: Vec<(&'static str, f64)>,
    },
    /// The multibody rig (`model = "rapier"`).
    Multibody {
        /// Where its chain comes from.
        chain: ChainSource,
        /// The unbalanced mass \[kg\], if moved.
        m_b: Option<f64>,
        /// Its eccentricity \[m\], if moved.
        e: Option<f64>,
        /// Its angle from the pre-bend's direction \[rad\], if moved.
        imbalance_angle: Option<f64>,
        /// The contact stiffness K_p \[N/m\], if given.
        k_p: Option<f64>,
        /// The fixed-step settings.
        settings: RapierSettings,
    },
}

/// Where a reduced-order model's lumped parameters come from.
#[derive(Debug, Clone, PartialEq)]
pub enum RomBase {
    /// A shipped table's (Table 3.3 when none is named).
    Table(RomParams),
    /// Identified from the multibody rig of a URDF (the path as written).
    Urdf(String),
}

/// Where the multibody rig's chain comes from.
#[derive(Debug, Clone, PartialEq)]
pub enum ChainSource {
    /// A URDF file (the path as written).
    Urdf(String),
    /// The built-in lab rig with the table's `segments` and `rho0`.
    Lab(Box<Rig>),
}

/// The rig once read: the lumped parameters of a reduced-order model, or
/// the multibody's chain and where it came from.
#[derive(Debug, Clone, PartialEq)]
pub enum ResolvedRig {
    /// Lumped parameters (before the overrides).
    Params(RomParams),
    /// A chain (before the overrides).
    Chain {
        /// Where it came from (a URDF path, or `built-in lab rig`).
        source: String,
        /// The chain.
        chain: Chain,
    },
}

impl RigRequest {
    /// The multibody's settings, for a rig scenario.
    pub fn settings(&self) -> Option<&RapierSettings> {
        match self {
            RigRequest::Multibody { settings, .. } => Some(settings),
            RigRequest::Rom { .. } => None,
        }
    }
}

/// A ROM parameter's `[rig]` key, whether it must be > 0 (else >= 0), and
/// its slot in [`RomParams`].
type RomKey = (&'static str, bool, fn(&mut RomParams) -> &mut f64);

/// The ROM parameters a `[rig]` key may set: key, strictly positive (else
/// non-negative), and the slot in [`RomParams`].
const ROM_KEYS: [RomKey; 22] = [
    ("rig.m", true, |p| &mut p.m),
    ("rig.m_b", false, |p| &mut p.m_b),
    ("rig.e", false, |p| &mut p.e),
    ("rig.i1", true, |p| &mut p.i1),
    ("rig.i2", true, |p| &mut p.i2),
    ("rig.i3", true, |p| &mut p.i3),
    ("rig.k_r", true, |p| &mut p.k_r),
    ("rig.k_t", true, |p| &mut p.k_t),
    ("rig.k_tor", true, |p| &mut p.k_tor),
    ("rig.k_p", true, |p| &mut p.k_p),
    ("rig.shell_diameter", true, |p| &mut p.shell_diameter),
    ("rig.rotor_diameter", true, |p| &mut p.rotor_diameter),
    ("rig.rho0", false, |p| &mut p.rho0),
    ("rig.c_r", false, |p| &mut p.c_r),
    ("rig.c_t", false, |p| &mut p.c_t),
    ("rig.c_tor", false, |p| &mut p.c_tor),
    // The tilting-disc models' (rom.tilt6, rom.tilt5; the others ignore them).
    ("rig.rod_length", true, |p| &mut p.tilt.rod_length),
    ("rig.clamp_compliance", false, |p| {
        &mut p.tilt.clamp_compliance
    }),
    ("rig.disc_thickness", false, |p| &mut p.tilt.disc_thickness),
    ("rig.imbalance_height", false, |p| {
        &mut p.tilt.imbalance_height
    }),
    ("rig.rod_mass", false, |p| &mut p.tilt.rod_mass),
    ("rig.gravity", false, |p| &mut p.tilt.gravity),
];

impl RawRig {
    /// The values of [`ROM_KEYS`], in that order.
    fn rom_values(&self) -> [Option<f64>; 22] {
        [
            self.m,
            self.m_b,
            self.e,
            self.i1,
            self.i2,
            self.i3,
            self.k_r,
            self.k_t,
            self.k_tor,
            self.k_p,
            self.shell_diameter,
            self.rotor_diameter,
            self.rho0,
            self.c_r,
            self.c_t,
            self.c_tor,
            self.rod_length,
            self.clamp_compliance,
            self.disc_thickness,
            self.imbalance_height,
            self.rod_mass,
            self.gravity,
        ]
    }
}

/// Checks the `[rig]` (and `[rapier]`) tables of a scenario of `model`.
pub(super) fn parse(
    c: &Checker<'_>,
    r: &RawRig,
    rapier: Option<&RawRapier>,
    model: ModelKind,
) -> Result<RigRequest, ScenarioError> {
    if model == ModelKind::Rapier {
        return multibody(c, r, rapier);
    }
    if r.urdf.is_some() && r.table.is_some() {
        return Err(c.err(
            "rig.table",
            "",
            "give either `urdf` (parameters identified from the rig) or `table`, not both",
        ));
    }
    if let Some(n) = r.segments {
        return Err(c.err(
            "rig.segments",
            n,
            "rod segments are a setting of model = \"rapier\"",
        ));
    }
    if rapier.is_some() {
        return Err(c.err("rapier", "", "the [rapier] table is for model = \"rapier\""));
    }
    if let Some(a) = r.imbalance_angle {
        return Err(c.err(
            "rig.imbalance_angle",
            a,
            "the reduced-order models put the unbalanced mass in the pre-bend's direction; the angle is a setting of model = \"rapier\"",
        ));
    }
    let base = match (&r.table, &r.urdf) {
        (_, Some(u)) => RomBase::Urdf(u.clone()),
        (Some(name), None) => RomBase::Table(table(name).map(|t| t.params).ok_or_else(|| {
            let names: Vec<_> = TABLES.iter().map(|t| t.name).collect();
            c.err(
                "rig.table",
                format!("\"{name}\""),
                format!("unknown table; shipped: {}", names.join(", ")),
            )
        })?),
        (None, None) => RomBase::Table(crate::model::params::TABLE_3_3.params),
    };
    let mut overrides = Vec::new();
    for ((key, strict, _), v) in ROM_KEYS.iter().zip(r.rom_values()) {
        if let Some(x) = v {
            let x = if *strict {
                c.positive(key, x)?
            } else {
                c.non_negative(key, x)?
            };
            overrides.push((*key, x));
        }
    }
    Ok(RigRequest::Rom { base, overrides })
}

/// The `[rig]` and `[rapier]` tables of a `rapier` scenario.
fn multibody(
    c: &Checker<'_>,
    r: &RawRig,
    rapier: Option<&RawRapier>,
) -> Result<RigRequest, ScenarioError> {
    for (key, given) in [
        ("table", r.table.is_some()),
        ("m", r.m.is_some()),
        ("i1", r.i1.is_some()),
        ("i2", r.i2.is_some()),
        ("i3", r.i3.is_some()),
        ("k_r", r.k_r.is_some()),
        ("k_t", r.k_t.is_some()),
        ("k_tor", r.k_tor.is_some()),
        ("shell_diameter", r.shell_diameter.is_some()),
        ("rotor_diameter", r.rotor_diameter.is_some()),
        ("c_r", r.c_r.is_some()),
        ("c_t", r.c_t.is_some()),
        ("c_tor", r.c_tor.is_some()),
        ("rod_length", r.rod_length.is_some()),
        ("clamp_compliance", r.clamp_compliance.is_some()),
        ("disc_thickness", r.disc_thickness.is_some()),
        ("imbalance_height", r.imbalance_height.is_some()),
        ("rod_mass", r.rod_mass.is_some()),
        ("gravity", r.gravity.is_some()),
    ] {
        if given {
            return Err(c.err(
                &format!("rig.{key}"),
                "",
                "not a parameter of the multibody rig: it comes from the URDF (write one with `drillsim model RIG.toml`); the rig takes urdf, segments, m_b, e, imbalance_angle, rho0, k_p",
            ));
        }
    }
    let chain = match &r.urdf {
        Some(u) => {
            if r.segments.is_some() || r.rho0.is_some() {
                return Err(c.err(
                    if r.segments.is_some() { "rig.segments" } else { "rig.rho0" },
                    "",
                    "the URDF fixes the rod's discretization and shape; write a new one with `drillsim model`",
                ));
            }
            ChainSource::Urdf(u.clone())
        }
        None => {
            let mut rig = Rig::lab();
            if let Some(n) = r.segments {
                rig.rod.segments = n;
            }
            if let Some(x) = r.rho0 {
                rig.rod.rho0 = c.non_negative("rig.rho0", x)?;
            }
            if let Err((key, value, rule)) = rig.validate() {
                let key = match key.as_str() {
                    "rod.segments" => "rig.segments".to_string(),
                    "rod.rho0" => "rig.rho0".to_string(),
                    k => format!("rig.{k}"),
                };
                return Err(c.err(&key, value, rule));
            }
            ChainSource::Lab(Box::new(rig))
        }
    };
    let m_b = r.m_b.map(|x| c.non_negative("rig.m_b", x)).transpose()?;
    let e = r.e.map(|x| c.non_negative("rig.e", x)).transpose()?;
    let imbalance_angle = r
        .imbalance_angle
        .map(|x| c.finite("rig.imbalance_angle", x))
        .transpose()?;
    let k_p = r.k_p.map(|k| c.positive("rig.k_p", k)).transpose()?;
    Ok(RigRequest::Multibody {
        chain,
        m_b,
        e,
        imbalance_angle,
        k_p,
        settings: settings(c, rapier)?,
    })
}

/// The `[rapier]` table.
fn settings(c: &Checker<'_>, rr: Option<&RawRapier>) -> Result<RapierSettings, ScenarioError> {
    let d = RapierSettings::default();
    let get = |f: fn(&RawRapier) -> Option<f64>| rr.and_then(f);
    let settings = RapierSettings {
        dt: c.positive("rapier.dt", get(|x| x.dt).unwrap_or(d.dt))?,
        substeps: rr.and_then(|x| x.substeps).unwrap_or(d.substeps),
        pgs_iterations: rr
            .and_then(|x| x.pgs_iterations)
            .unwrap_or(d.pgs_iterations),
        stick_speed: c.positive(
            "rapier.stick_speed",
            get(|x| x.stick_speed).unwrap_or(d.stick_speed),
        )?,
        gravity: rr.and_then(|x| x.gravity).unwrap_or(d.gravity),
        frame_rate: d.frame_rate,
        contact_numerical_damping: get(|x| x.contact_numerical_damping)
            .unwrap_or(d.contact_numerical_damping),
        spring_implicitness: get(|x| x.spring_implicitness).unwrap_or(d.spring_implicitness),
        coriolis_tolerance: d.coriolis_tolerance,
        coriolis_implicitness: get(|x| x.coriolis_implicitness).unwrap_or(d.coriolis_implicitness),
    };
    let theta = settings.coriolis_implicitness;
    if !(0.5..=1.0).contains(&theta) {
        return Err(c.err(
            "rapier.coriolis_implicitness",
            theta,
            "must be in [0.5, 1]: the gyroscopic and Coriolis forces are taken at v + theta dt a (0.5: the midpoint rule, second order and workless for gyroscopic forces; 1: Rapier's backward Euler)",
        ));
    }
    let b = settings.spring_implicitness;
    if !(0.5..=1.0).contains(&b) {
        return Err(c.err(
            "rapier.spring_implicitness",
            b,
            "must be in [0.5, 1]: the joint springs' force is taken at q + beta dt v (1: backward Euler, Rapier's; 0.5 halves its numerical damping)",
        ));
    }
    let x = settings.contact_numerical_damping;
    if !(x > 0.0 && x <= 1.0) {
        return Err(c.err(
            "rapier.contact_numerical_damping",
            x,
            "must be in (0, 1]: the fraction of backward Euler's contact damping kept",
        ));
    }
    for (key, n) in [
        ("rapier.substeps", settings.substeps),
        ("rapier.pgs_iterations", settings.pgs_iterations),
    ] {
        if n == 0 || n > 64 {
            return Err(c.err(key, n, "must be an integer from 1 to 64"));
        }
    }
    if settings.dt > 1e-3 {
        return Err(c.err(
            "rapier.dt",
            settings.dt,
            "too long for the contact: an impact lasts about 5 ms; use dt <= 1e-3 s (2e-4 s, the default, or less)",
        ));
    }
    Ok(settings)
}

/// Applies the overrides of `request` to the rig as read and checks what
/// depends on it: the lumped parameters, and the multibody's setup.
pub(super) fn finish(
    c: &Checker<'_>,
    request: RigRequest,
    resolved: ResolvedRig,
) -> Result<(RomParams, Option<RigSetup>), ScenarioError> {
    match (request, resolved) {
        (RigRequest::Rom { overrides, .. }, ResolvedRig::Params(base)) => {
            rom_params(c, base, &overrides).map(|p| (p, None))
        }
        (
            RigRequest::Multibody {
                m_b,
                e,
                imbalance_angle,
                k_p,
                settings,
                ..
            },
            ResolvedRig::Chain { source, mut chain },
        ) => {
            if m_b.is_some() || e.is_some() || imbalance_angle.is_some() {
                let p = chain.rom_params();
                let (m_b, e) = (m_b.unwrap_or(p.m_b), e.unwrap_or(p.e));
                let angle = imbalance_angle.or(chain.imbalance_angle()).unwrap_or(0.0);
                if e > chain.rotor.radius {
                    return Err(c.err(
                        "rig.e",
                        e,
                        format!(
                            "the unbalanced mass must sit on the rotor: e <= d/2 = {} m",
                            chain.rotor.radius
                        ),
                    ));
                }
                chain.set_imbalance_at(m_b, e, angle).ok_or_else(|| {
                    c.err("rig.m_b", m_b, "the URDF has no `imbalance` link to change")
                })?;
            }
            if let Some(k) = k_p {
                chain.shell.k_p = k;
            }
            let p = chain.rom_params();
            let setup = RigSetup {
                source,
                chain,
                settings,
                start: None,
            };
            Ok((p, Some(setup)))
        }
        _ => Err(c.err(
            "rig",
            "",
            "the rig read does not match the model (a reduced-order model takes parameters, the multibody a chain)",
        )),
    }
}

/// A reduced-order model's lumped parameters: `base` with the overrides.
fn rom_params(
    c: &Checker<'_>,
    base: RomParams,
    overrides: &[(&'static str, f64)],
) -> Result<RomParams, ScenarioError> {
    let mut p = base;
    for &(key, x) in overrides {
        if let Some((_, _, slot)) = ROM_KEYS.iter().find(|(k, _, _)| *k == key) {
            *slot(&mut p) = x;
        }
    }
    if p.rotor_diameter >= p.shell_diameter {
        let rotor_given = overrides.iter().any(|(k, _)| *k == "rig.rotor_diameter");
        let (key, value) = if rotor_given {
            ("rig.rotor_diameter", p.rotor_diameter)
        } else {
            ("rig.shell_diameter", p.shell_diameter)
        };
        return Err(c.err(
            key,
            value,
            format!(
                "the rotor (d = {} m) must be smaller than the shell's inner diameter (D = {} m)",
                p.rotor_diameter, p.shell_diameter
            ),
        ));
    }
    if p.e > p.rotor_radius() {
        return Err(c.err(
            "rig.e",
            p.e,
            format!(
                "the unbalanced mass must sit on the rotor: e <= d/2 = {} m",
                p.rotor_radius()
            ),
        ));
    }
    if p.rho0 >= 0.5 * p.shell_diameter {
        return Err(c.err(
            "rig.rho0",
            p.rho0,
            format!(
                "the rest position must be inside the shell: rho0 < D/2 = {} m",
                0.5 * p.shell_diameter
            ),
        ));
    }
    Ok(p)
}

#[cfg(test)]
mod tests {
    use super::super::tests::{on_table_3_3, refused, rom};
    use super::*;

    fn rapier(extra: &str) -> String {
        format!("schema = 1\nmodel = \"rapier\"\nduration = 1.0\n{extra}\n[contact]\npair = \"rubber-aluminium\"\n[drive]\nspeed_rpm = 50.0\n")
    }

    #[test]
    fn rom_rig_keys() {
        let e = refused(&rom("[rig]\ntable = \"table-3.2\"\nurdf = \"x.urdf\""));
        assert_eq!(e.key, "rig.table");
        let e = refused(&rom("[rig]\nsegments = 4"));
        assert_eq!(e.key, "rig.segments");
        let e = refused(&rom("[rig]\ntable = \"table-9\""));
        assert!(e.rule.contains("table-3.3"), "{e}");
        let e = refused(&rom("[rig]\nm = 0.0"));
        assert_eq!((e.key.as_str(), e.line), ("rig.m", Some(5)));
        let e = refused(&rom("[rig]\nm_b = -0.1"));
        assert_eq!(e.key, "rig.m_b");
        let e = refused(&rom("[rapier]\ndt = 1e-4"));
        assert_eq!(e.key, "rapier");
        let sc = on_table_3_3(&rom("[rig]\nm_b = 0.05\nk_p = 1e5")).unwrap();
        assert_eq!((sc.params.m_b, sc.params.k_p, sc.law.k_p), (0.05, 1e5, 1e5));
    }

    #[test]
    fn rom_rig_checks_that_need_the_parameters() {
        let e = on_table_3_3(&rom("[rig]\nrotor_diameter = 0.5")).unwrap_err();
        assert_eq!(e.key, "rig.rotor_diameter");
        let e = on_table_3_3(&rom("[rig]\nshell_diameter = 0.1")).unwrap_err();
        assert_eq!(e.key, "rig.shell_diameter");
        let e = on_table_3_3(&rom("[rig]\ne = 0.5")).unwrap_err();
        assert!(e.rule.contains("e <= d/2"), "{e}");
        let e = on_table_3_3(&rom("[rig]\nrho0 = 0.2")).unwrap_err();
        assert_eq!(e.key, "rig.rho0");
    }

    #[test]
    fn multibody_rig_keys_and_settings() {
        let e = refused(&rapier("[rig]\nk_r = 30.0"));
        assert_eq!(e.key, "rig.k_r");
        assert!(e.rule.contains("the rig takes urdf, segments"), "{e}");
        let e = refused(&rapier("[rig]\nurdf = \"x.urdf\"\nsegments = 4"));
        assert_eq!(e.key, "rig.segments");
        let e = refused(&rapier("[rig]\nsegments = 0"));
        assert_eq!(e.key, "rig.segments");
        let e = refused(&rapier("[rapier]\ndt = 2e-3"));
        assert_eq!(e.key, "rapier.dt");
        let e = refused(&rapier("[rapier]\ncontact_numerical_damping = 0.0"));
        assert_eq!(e.key, "rapier.contact_numerical_damping");
        let e = refused(&rapier("[rapier]\nspring_implicitness = 0.3"));
        assert_eq!(e.key, "rapier.spring_implicitness");
        assert!(e.rule.contains("[0.5, 1]"), "{e}");
        let e = refused(&rapier("[rapier]\ncoriolis_implicitness = 0.2"));
        assert_eq!(e.key, "rapier.coriolis_implicitness");
        assert!(e.rule.contains("[0.5, 1]"), "{e}");
        let e = refused(&rapier("[rapier]\nsubsteps = 65"));
        assert_eq!(e.key, "rapier.substeps");
        let p = super::super::parse(
            &rapier("[rig]\nsegments = 4\nm_b = 0.03\n[rapier]\ngravity = false"),
            "t.toml",
            "t",
        )
        .unwrap();
        match p.rig() {
            RigRequest::Multibody {
                chain: ChainSource::Lab(rig),
                m_b,
                settings,
                ..
            } => {
                assert_eq!(
                    (rig.rod.segments, *m_b, settings.gravity),
                    (4, Some(0.03), false)
                );
            }
            other => panic!("{other:?}"),
        }
    }
}
