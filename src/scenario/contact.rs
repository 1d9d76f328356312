//! The `[contact]` table: the friction law and its coefficients (a named
//! friction pair or the coefficients themselves) and the contact's loss:
//! `damping` \[N s/m\], `restitution`, or the named pair's own
//! `restitution_aluminium_aluminium`, `restitution_rubber_aluminium`,
//! `restitution_rubber_rubber` (at most one applies; by default none, the
//! rig's own loss). A sweep over `contact.pair` gives each pair the
//! restitution of its key. The stiffness K_p is the rig's (`[rig] k_p`, or
//! the URDF's shell).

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
    pub(super) restitution: Option<f64>,
    pub(super) restitution_aluminium_aluminium: Option<f64>,
    pub(super) restitution_rubber_aluminium: Option<f64>,
    pub(super) restitution_rubber_rubber: Option<f64>,
}

impl RawContact {
    /// The per-pair restitution keys (`contact.restitution_<pair>`, the
    /// pair's name with `_` for `-`), each with its pair and value if given.
    fn pair_restitutions(&self) -> [(&'static str, &'static str, Option<f64>); 3] {
        [
            (
                "aluminium-aluminium",
                "contact.restitution_aluminium_aluminium",
                self.restitution_aluminium_aluminium,
            ),
            (
                "rubber-aluminium",
                "contact.restitution_rubber_aluminium",
                self.restitution_rubber_aluminium,
            ),
            (
                "rubber-rubber",
                "contact.restitution_rubber_rubber",
                self.restitution_rubber_rubber,
            ),
        ]
    }
}

/// How the contact loses energy, if the table says: a damper \[N s/m\] or
/// a coefficient of restitution.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ContactLoss {
    /// `[contact] damping`.
    Damping(f64),
    /// `[contact] restitution`.
    Restitution(f64),
}

/// A coefficient of restitution given at `key`, checked.
fn restitution(c: &Checker<'_>, key: &str, e: f64) -> Result<ContactLoss, ScenarioError> {
    let min = crate::model::contact::MIN_RESTITUTION;
    if !(e.is_finite() && (min..=1.0).contains(&e)) {
        return Err(c.err(
            key,
            e,
            format!("must be in [{min}, 1]: a spring-dashpot contact that cannot pull rebounds at least that much"),
        ));
    }
    Ok(ContactLoss::Restitution(e))
}

/// The contact's loss: `damping`, `restitution`, or the named pair's
/// `restitution_<pair>` (at most one of them; none: the rig's own). The
/// keys of the other pairs are ignored (a sweep over `contact.pair` gives
/// each its own); a pair's key without a named pair is refused.
fn loss(c: &Checker<'_>, k: &RawContact) -> Result<Option<ContactLoss>, ScenarioError> {
    let per_pair = k.pair_restitutions();
    for (_, key, e) in &per_pair {
        if let Some(e) = e {
            restitution(c, key, *e)?;
        }
    }
    let mine = per_pair
        .iter()
        .find(|(pair, _, e)| e.is_some() && k.pair.as_deref() == Some(*pair));
    if k.pair.is_none() {
        if let Some((pair, key, Some(e))) = per_pair.iter().find(|(_, _, e)| e.is_some()) {
            return Err(c.err(
                key,
                e,
                format!("the restitution of the friction pair `{pair}`, and the table names no `pair` (give `restitution` for its coefficients)"),
            ));
        }
    }
    match (k.damping, k.restitution, mine) {
        (Some(_), Some(e), _) => Err(c.err(
            "contact.restitution",
            e,
            "give either `damping` or `restitution`, not both",
        )),
        (Some(_), None, Some((_, key, Some(e)))) | (None, Some(_), Some((_, key, Some(e)))) => {
            Err(c.err(
                key,
                e,
                "give either `damping` / `restitution` or the pair's restitution, not both",
            ))
        }
        (Some(x), None, _) => Ok(Some(ContactLoss::Damping(
            c.non_negative("contact.damping", x)?,
        ))),
        (None, Some(e), _) => restitution(c, "contact.restitution", e).map(Some),
        (None, None, Some((_, key, Some(e)))) => restitution(c, key, *e).map(Some),
        (None, None, _) => Ok(None),
    }
}

/// Checks the `[contact]` table: the friction law, and the contact damping
/// \[N s/m\] or restitution if given (else the rig's).
pub(super) fn parse(
    c: &Checker<'_>,
    k: &RawContact,
) -> Result<(FrictionLaw, Option<ContactLoss>), ScenarioError> {
    let law_name = k.law.as_deref().unwrap_or("switch");
    let damping = loss(c, k)?;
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

#[cfg(test)]
mod tests {
    use super::super::tests::{on_table_3_3, refused, rom};
    use crate::model::contact::FrictionLaw;

    fn with_contact(body: &str) -> String {
        rom("").replace(
            "[contact]\npair = \"rubber-aluminium\"",
            &format!("[contact]\n{body}"),
        )
    }

    #[test]
    fn the_switch_law_takes_a_pair_or_both_coefficients() {
        let sc = on_table_3_3(&rom("")).unwrap();
        assert_eq!(
            sc.law.friction,
            FrictionLaw::Switch {
                mu_s: 0.36,
                mu_k: 0.3
            }
        );
        assert_eq!(sc.law.c_p, 0.0);
        let sc = on_table_3_3(&with_contact("mu_s = 0.5\nmu_k = 0.4\ndamping = 3.0")).unwrap();
        assert_eq!(
            (sc.law.friction, sc.law.c_p),
            (
                FrictionLaw::Switch {
                    mu_s: 0.5,
                    mu_k: 0.4
                },
                3.0
            )
        );
        let e = refused(&with_contact("mu_s = 0.3\nmu_k = 0.4"));
        assert!(e.rule.contains("at least the kinetic"), "{e}");
        let e = refused(&with_contact(
            "pair = \"rubber-rubber\"\nmu_s = 0.5\nmu_k = 0.4",
        ));
        assert_eq!(e.key, "contact.pair");
        let e = refused(&with_contact("mu_s = 0.5"));
        assert_eq!(e.key, "contact.mu_s");
        let e = refused(&with_contact("mu = 0.3"));
        assert!(
            e.rule.contains("not a parameter of the `switch` law"),
            "{e}"
        );
    }

    #[test]
    fn other_laws_names_and_damping() {
        let sc = on_table_3_3(&with_contact("law = \"regularized\"\nmu = 0.3")).unwrap();
        assert_eq!(
            sc.law.friction,
            FrictionLaw::Regularized {
                mu: 0.3,
                v_eps: 1e-3
            }
        );
        let sc = on_table_3_3(&with_contact("law = \"paper\"\npair = \"rubber-rubber\"")).unwrap();
        assert_eq!(
            sc.law.friction,
            FrictionLaw::Paper {
                mu: 0.9,
                v_zero: 0.0
            }
        );
        let e = refused(&with_contact(
            "law = \"paper\"\nmu = 0.3\npair = \"rubber-rubber\"",
        ));
        assert_eq!(e.key, "contact.mu");
        let e = refused(&with_contact("law = \"glue\""));
        assert_eq!(e.key, "contact.law");
        let e = refused(&with_contact("pair = \"steel-steel\""));
        assert!(e.rule.contains("rubber-rubber"), "{e}");
        let e = refused(&with_contact("pair = \"rubber-rubber\"\ndamping = -1.0"));
        assert_eq!(e.key, "contact.damping");
    }

    #[test]
    fn a_pairs_restitution_applies_to_that_pair_only() {
        use crate::model::contact::damping_for_restitution;
        let keys = "restitution_rubber_aluminium = 0.6\nrestitution_rubber_rubber = 0.5\n";
        let c_p = |pair: &str, keys: &str| {
            let sc = on_table_3_3(&with_contact(&format!("pair = \"{pair}\"\n{keys}"))).unwrap();
            let p = sc.params;
            (sc.law.c_p, p.k_p, p.lateral_mass())
        };
        // The pair's key is its `restitution`: the one-mode damper of it.
        for (pair, e) in [("rubber-aluminium", 0.6), ("rubber-rubber", 0.5)] {
            let (c, k_p, m) = c_p(pair, keys);
            let (same, _, _) = c_p(pair, &format!("restitution = {e}"));
            assert_eq!(c, damping_for_restitution(e, k_p, m));
            assert_eq!(c, same);
        }
        // No key for the pair: the rig's own loss, as without the keys.
        assert_eq!(c_p("aluminium-aluminium", keys).0, 0.0);
        let e = refused(&with_contact(&format!("mu_s = 0.3\nmu_k = 0.3\n{keys}")));
        assert_eq!(e.key, "contact.restitution_rubber_aluminium");
        assert!(e.rule.contains("names no `pair`"), "{e}");
        let e = refused(&with_contact(&format!(
            "pair = \"rubber-rubber\"\nrestitution = 0.7\n{keys}"
        )));
        assert_eq!(e.key, "contact.restitution_rubber_rubber");
        let e = refused(&with_contact(
            "pair = \"rubber-rubber\"\nrestitution_aluminium_aluminium = 1.5",
        ));
        assert_eq!(e.key, "contact.restitution_aluminium_aluminium");
        assert!(e.rule.contains("must be in"), "{e}");
    }
}
