//! The `[contact]` table: the friction law and its coefficients (a named
//! friction pair or the coefficients themselves) and the contact damping.
//! The stiffness K_p is the rig's (`[rig] k_p`, or the URDF's shell).

use super::check::{Checker, ScenarioError};
use crate::model::contact::{friction_pair, FrictionLaw, FRICTION_PAIRS};
use serde::Deserialize;

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawContact {
    pub(super) law: Option<String>,
    pub(super) pair: Option<String>,
    pub(super) mu: Option<f64>,
    pub(super) mu_s: Option<f64>,
    pub(super) mu_k: Option<f64>,
    pub(super) v_eps: Option<f64>,
    pub(super) v_zero: Option<f64>,
    pub(super) damping: Option<f64>,
}

/// Checks the `[contact]` table: the friction law, and the contact damping
/// \[N s/m\] if given (else the rig's).
pub(super) fn parse(
    c: &Checker<'_>,
    k: &RawContact,
) -> Result<(FrictionLaw, Option<f64>), ScenarioError> {
    let law_name = k.law.as_deref().unwrap_or("switch");
    let damping = k
        .damping
        .map(|x| c.non_negative("contact.damping", x))
        .transpose()?;
    let pair = match &k.pair {
        Some(name) => Some(friction_pair(name).ok_or_else(|| {
            let names: Vec<_> = FRICTION_PAIRS.iter().map(|p| p.name).collect();
            c.err(
                "contact.pair",
                format!("\"{name}\""),
                format!("unknown friction pair; known: {}", names.join(", ")),
            )
        })?),
        None => None,
    };
    let only = |allowed: &[&str]| -> Result<(), ScenarioError> {
        for (key, given) in [
            ("mu", k.mu.is_some()),
            ("mu_s", k.mu_s.is_some()),
            ("mu_k", k.mu_k.is_some()),
            ("v_eps", k.v_eps.is_some()),
            ("v_zero", k.v_zero.is_some()),
        ] {
            if given && !allowed.contains(&key) {
                return Err(c.err(
                    &format!("contact.{key}"),
                    "",
                    format!(
                        "not a parameter of the `{law_name}` law (it takes {})",
                        allowed.join(", ")
                    ),
                ));
            }
        }
        Ok(())
    };
    let mu_or_pair = |key: &str| -> Result<f64, ScenarioError> {
        match (k.mu, pair) {
            (Some(_), Some(_)) => Err(c.err(
                "contact.mu",
                k.mu.unwrap(),
                "give either `mu` or `pair`, not both",
            )),
            (Some(mu), None) => c.non_negative(key, mu),
            (None, Some(p)) => Ok(p.mu_k),
            (None, None) => Err(c.err(key, "", "missing: give `mu` or a friction `pair`")),
        }
    };
    let friction = match law_name {
        "switch" => {
            only(&["mu_s", "mu_k"])?;
            let (mu_s, mu_k) = match (k.mu_s, k.mu_k, pair) {
                (Some(s), Some(kk), None) => (
                    c.non_negative("contact.mu_s", s)?,
                    c.non_negative("contact.mu_k", kk)?,
                ),
                (None, None, Some(p)) => (p.mu_s, p.mu_k),
                (_, _, Some(_)) => {
                    return Err(c.err(
                        "contact.pair",
                        "",
                        "give either `pair` or `mu_s` and `mu_k`, not both",
                    ))
                }
                _ => {
                    return Err(c.err(
                        "contact.mu_s",
                        "",
                        "the switch law needs `mu_s` and `mu_k` (or a `pair`)",
                    ))
                }
            };
            if mu_s < mu_k {
                return Err(c.err(
                    "contact.mu_s",
                    mu_s,
                    format!(
                        "the static coefficient must be at least the kinetic one (mu_k = {mu_k})"
                    ),
                ));
            }
            FrictionLaw::Switch { mu_s, mu_k }
        }
        "paper" => {
            only(&["mu", "v_zero"])?;
            let mu = mu_or_pair("contact.mu")?;
            let v_zero = match k.v_zero {
                Some(x) => c.non_negative("contact.v_zero", x)?,
                None => 0.0,
            };
            FrictionLaw::Paper { mu, v_zero }
        }
        "regularized" => {
            only(&["mu", "v_eps"])?;
            let mu = mu_or_pair("contact.mu")?;
            let v_eps = c.positive("contact.v_eps", k.v_eps.unwrap_or(1e-3))?;
            FrictionLaw::Regularized { mu, v_eps }
        }
        other => {
            return Err(c.err(
                "contact.law",
                format!("\"{other}\""),
                "unknown law; known: switch, paper, regularized",
            ))
        }
    };
    Ok((friction, damping))
}
