//! Checks of a URDF text and of its numbers, before the rig is built from it.
//!
//! - **Size and depth** ([`check_xml`]): at most [`MAX_BYTES`] bytes and
//!   [`MAX_DEPTH`] nested elements, checked by a streaming scan before the
//!   URDF parser (which recurses per level) sees the text: a deeply nested
//!   file is refused with a message instead of overflowing the stack.
//! - **Names** ([`check_robot`]): link names unique, joint names unique.
//! - **Numbers** ([`check_robot`]): every origin (`xyz`, `rpy`), axis, mass,
//!   inertia, geometry size, damping and limit is finite; a mass is `>= 0`;
//!   a link's inertia is positive semi-definite with principal moments that
//!   satisfy the triangle inequality (`I1 + I2 >= I3` for every order), and
//!   a massless link has none; an axis is not zero; a cylinder's radius and
//!   length are `> 0`; damping is `>= 0`.
//! - **Bodies** ([`check_body`]): a moving body (the links fused between two
//!   movable joints) has mass `> 0` and a positive definite inertia.
//!
//! Each refusal names the element (`link "rod_3"`, `joint "drive"`), the
//! attribute (`inertial/inertia ixx`) and the rule.

/// Largest URDF file read, in bytes (16 MiB; the lab rig is 30 kB): the
/// limit of every input ([`crate::fsio::MAX_BYTES`]).
pub use crate::fsio::MAX_BYTES;
/// Deepest nesting of XML elements (the lab rig's is 5).
pub const MAX_DEPTH: usize = 64;

/// Relative tolerance of the triangle inequality (a thin disc meets it with
/// equality, up to rounding).
const TRIANGLE_TOL: f64 = 1e-9;

/// Reads a URDF file, at most [`MAX_BYTES`] bytes of it (see
/// [`crate::fsio::read_bounded`]).
pub fn read_file(path: &std::path::Path) -> Result<String, String> {
    crate::fsio::read_bounded(path, "a URDF")
}

/// Refuses a text above [`MAX_BYTES`] or nested deeper than [`MAX_DEPTH`],
/// without building a tree.
pub fn check_xml(text: &str) -> Result<(), String> {
    use quick_xml::events::Event;
    if text.len() > MAX_BYTES {
        return Err(format!(
            "{} bytes: larger than the limit of {MAX_BYTES} bytes (16 MiB) for a URDF file",
            text.len()
        ));
    }
    let mut reader = quick_xml::Reader::from_str(text);
    let mut depth = 0usize;
    loop {
        match reader.read_event() {
            Ok(Event::Start(_)) => {
                depth += 1;
                if depth > MAX_DEPTH {
                    return Err(format!(
                        "elements nested deeper than {MAX_DEPTH} levels (at byte {}): refused before parsing",
                        reader.buffer_position()
                    ));
                }
            }
            Ok(Event::End(_)) => depth = depth.saturating_sub(1),
            Ok(Event::Eof) => return Ok(()),
            Ok(_) => {}
            Err(e) => return Err(format!("does not parse as URDF: not well-formed XML: {e}")),
        }
    }
}

/// A refusal: the element and what is wrong (attribute and rule).
pub type Refusal = (String, String);

fn finite3(elem: &str, what: &str, v: &[f64; 3]) -> Result<(), Refusal> {
    if v.iter().all(|x| x.is_finite()) {
        Ok(())
    } else {
        Err((
            elem.to_string(),
            format!(
                "`{what}` = \"{} {} {}\": must be three finite numbers",
                v[0], v[1], v[2]
            ),
        ))
    }
}

fn pose(elem: &str, at: &str, p: &urdf_rs::Pose) -> Result<(), Refusal> {
    finite3(elem, &format!("{at}origin xyz"), &p.xyz.0)?;
    finite3(elem, &format!("{at}origin rpy"), &p.rpy.0)
}

fn number(elem: &str, what: &str, x: f64, rule: &str, ok: bool) -> Result<(), Refusal> {
    if x.is_finite() && ok {
        Ok(())
    } else {
        Err((elem.to_string(), format!("`{what}` = {x}: {rule}")))
    }
}

fn geometry(elem: &str, at: &str, g: &urdf_rs::Geometry) -> Result<(), Refusal> {
    match g {
        urdf_rs::Geometry::Cylinder { radius, length }
        | urdf_rs::Geometry::Capsule { radius, length } => {
            for (k, v) in [("radius", *radius), ("length", *length)] {
                number(
                    elem,
                    &format!("{at}geometry {k}"),
                    v,
                    "must be a finite number > 0",
                    v > 0.0,
                )?;
            }
            Ok(())
        }
        urdf_rs::Geometry::Sphere { radius } => number(
            elem,
            &format!("{at}geometry sphere radius"),
            *radius,
            "must be a finite number > 0",
            *radius > 0.0,
        ),
        urdf_rs::Geometry::Box { size } => {
            finite3(elem, &format!("{at}geometry box size"), &size.0)
        }
        urdf_rs::Geometry::Mesh { scale, .. } => match scale {
            Some(s) => finite3(elem, &format!("{at}geometry mesh scale"), &s.0),
            None => Ok(()),
        },
    }
}

/// Principal moments of a symmetric 3x3 matrix, ascending.
fn principal(i: &[[f64; 3]; 3]) -> [f64; 3] {
    let m = nalgebra::Matrix3::from_fn(|r, c| i[r][c]);
    let mut e: Vec<f64> = m.symmetric_eigen().eigenvalues.iter().copied().collect();
    e.sort_by(|a, b| a.total_cmp(b));
    [e[0], e[1], e[2]]
}

/// Checks an inertia tensor: symmetric entries finite, principal moments
/// `>= 0` (`> 0` if `definite`) and meeting the triangle inequality.
fn inertia(elem: &str, what: &str, i: &[[f64; 3]; 3], definite: bool) -> Result<(), Refusal> {
    if let Some(x) = i.iter().flatten().find(|x| !x.is_finite()) {
        return Err((
            elem.to_string(),
            format!("`{what}` has {x}: every entry must be a finite number"),
        ));
    }
    let scale = i.iter().flatten().fold(0.0f64, |a, x| a.max(x.abs()));
    let [a, b, c] = principal(i);
    let tol = TRIANGLE_TOL * scale;
    let moments = format!("principal moments {a:e}, {b:e}, {c:e}");
    if a < -tol || (definite && a <= tol) {
        return Err((
            elem.to_string(),
            format!(
                "`{what}` is not positive {}definite ({moments}): every principal moment must be {}",
                if definite { "" } else { "semi-" },
                if definite { "> 0" } else { ">= 0" }
            ),
        ));
    }
    if a + b < c - tol {
        return Err((
            elem.to_string(),
            format!(
                "`{what}` breaks the triangle inequality ({moments}): no body has I1 + I2 < I3"
            ),
        ));
    }
    Ok(())
}

/// Checks names and numbers of a parsed URDF (see the module docs).
pub fn check_robot(robot: &urdf_rs::Robot) -> Result<(), Refusal> {
    let mut seen = std::collections::HashSet::new();
    for l in &robot.links {
        if !seen.insert(l.name.as_str()) {
            return Err((
                format!("link \"{}\"", l.name),
                "defined twice: link names must be unique".into(),
            ));
        }
    }
    let mut seen = std::collections::HashSet::new();
    for j in &robot.joints {
        if !seen.insert(j.name.as_str()) {
            return Err((
                format!("joint \"{}\"", j.name),
                "defined twice: joint names must be unique".into(),
            ));
        }
    }
    for l in &robot.links {
        let elem = format!("link \"{}\"", l.name);
        let inert = &l.inertial;
        pose(&elem, "inertial/", &inert.origin)?;
        let m = inert.mass.value;
        number(
            &elem,
            "inertial/mass value",
            m,
            "must be a finite number >= 0",
            m >= 0.0,
        )?;
        let ii = &inert.inertia;
        let t = [
            [ii.ixx, ii.ixy, ii.ixz],
            [ii.ixy, ii.iyy, ii.iyz],
            [ii.ixz, ii.iyz, ii.izz],
        ];
        inertia(&elem, "inertial/inertia", &t, false)?;
        if m == 0.0 && t.iter().flatten().any(|x| *x != 0.0) {
            return Err((
                elem,
                "`inertial/inertia` without mass: a massless link (mass 0) has no inertia".into(),
            ));
        }
        for v in &l.visual {
            pose(&elem, "visual/", &v.origin)?;
            geometry(&elem, "visual/", &v.geometry)?;
        }
        for c in &l.collision {
            pose(&elem, "collision/", &c.origin)?;
            geometry(&elem, "collision/", &c.geometry)?;
        }
    }
    for j in &robot.joints {
        let elem = format!("joint \"{}\"", j.name);
        pose(&elem, "", &j.origin)?;
        finite3(&elem, "axis xyz", &j.axis.xyz.0)?;
        if j.axis.xyz.0.iter().all(|x| *x == 0.0) {
            return Err((
                elem,
                "`axis xyz` = \"0 0 0\": an axis must not be zero".into(),
            ));
        }
        if let Some(d) = &j.dynamics {
            for (k, v) in [("damping", d.damping), ("friction", d.friction)] {
                number(
                    &elem,
                    &format!("dynamics {k}"),
                    v,
                    "must be a finite number >= 0",
                    v >= 0.0,
                )?;
            }
        }
        let lim = &j.limit;
        for (k, v) in [
            ("lower", lim.lower),
            ("upper", lim.upper),
            ("effort", lim.effort),
            ("velocity", lim.velocity),
        ] {
            number(
                &elem,
                &format!("limit {k}"),
                v,
                "must be a finite number",
                true,
            )?;
        }
    }
    Ok(())
}

/// Checks a spring extension element's joint against the joints defined,
/// and that no joint has two springs.
pub fn check_springs<'a>(
    robot: &urdf_rs::Robot,
    joints: impl IntoIterator<Item = &'a str>,
) -> Result<(), Refusal> {
    let mut seen = std::collections::HashSet::new();
    for j in joints {
        let elem = format!("drillsim:spring for joint \"{j}\"");
        if !robot.joints.iter().any(|x| x.name == j) {
            return Err((elem, "attribute `joint`: names no joint of the file".into()));
        }
        if !seen.insert(j) {
            return Err((elem, "a second spring on one joint: give one".into()));
        }
    }
    Ok(())
}

/// Checks a moving body after its links are fused: mass `> 0`, inertia
/// (about its centre of mass) positive definite and physical.
pub fn check_body(name: &str, mass: f64, i: &[[f64; 3]; 3]) -> Result<(), Refusal> {
    let elem = format!("link \"{name}\"");
    number(
        &elem,
        "inertial/mass value (of the moving body it carries)",
        mass,
        "a moving body must have a finite mass > 0",
        mass > 0.0,
    )?;
    inertia(
        &elem,
        "inertial/inertia (of the moving body it carries, about its centre of mass)",
        i,
        true,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn depth_and_size_are_bounded() {
        assert!(check_xml(include_str!("../../../models/lab-rig-nominal.urdf")).is_ok());
        let deep = format!(
            "<robot>{}{}</robot>",
            "<a>".repeat(50_000),
            "</a>".repeat(50_000)
        );
        let e = check_xml(&deep).unwrap_err();
        assert!(e.contains("deeper than 64"), "{e}");
        let shallow = format!("<robot>{}{}</robot>", "<a>".repeat(63), "</a>".repeat(63));
        assert!(check_xml(&shallow).is_ok());
        let big = format!("<robot>{}</robot>", " ".repeat(MAX_BYTES));
        assert!(check_xml(&big).unwrap_err().contains("16 MiB"));
    }

    #[test]
    fn inertia_rules() {
        let diag = |a: f64, b: f64, c: f64| [[a, 0.0, 0.0], [0.0, b, 0.0], [0.0, 0.0, c]];
        assert!(
            inertia("l", "i", &diag(1.0, 1.0, 2.0), true).is_ok(),
            "a thin disc"
        );
        assert!(
            inertia("l", "i", &diag(0.0, 0.0, 0.0), false).is_ok(),
            "a point mass"
        );
        assert!(inertia("l", "i", &diag(0.0, 0.0, 0.0), true).is_err());
        assert!(inertia("l", "i", &diag(-1.0, 1.0, 1.0), false)
            .unwrap_err()
            .1
            .contains("semi-definite"));
        assert!(inertia("l", "i", &diag(1.0, 1.0, 3.0), false)
            .unwrap_err()
            .1
            .contains("triangle"));
        assert!(inertia("l", "i", &diag(f64::NAN, 1.0, 1.0), false)
            .unwrap_err()
            .1
            .contains("NaN"));
        // Off-diagonal terms that make it indefinite.
        let mut t = diag(1.0, 1.0, 1.0);
        t[0][1] = 2.0;
        t[1][0] = 2.0;
        assert!(inertia("l", "i", &t, false).is_err());
    }
}
