//! The rig as URDF: a writer ([`write()`], from a [`Rig`]) and a reader
//! ([`read`], to a [`Chain`]).
//!
//! # The file
//! Standard URDF links and joints, with fixed names the reader looks for:
//!
//! - `world`: the root; `shell` is fixed to it at the bottom disc's height.
//! - `drive`: a `continuous` joint from `world` to `top_disc`, about z.
//! - Rod joint `j` (1 to N) is written the standard way, as three `continuous`
//!   joints `rod_j_x`, `rod_j_y`, `rod_j_z` about x, y and z at one point,
//!   joined by the zero-size, massless links `rod_j_x_link`, `rod_j_y_link`;
//!   the reader fuses each triplet into one ball joint. Link `rod_j` is the
//!   segment below joint j. Joints sit at the segments' mid-points, with half
//!   segments `rod_0` (fixed to the top disc) and `rod_N` (carrying the
//!   bottom disc): the discrete rod's static stiffness then converges as 1/N^2.
//! - `bottom_disc` (fixed to `rod_N`) has a collision cylinder: the rotor's
//!   radius and thickness for the contact; `imbalance` (fixed to it) is the
//!   unbalanced point mass.
//! - Joint damping is the standard `<dynamics damping="..."/>`.
//!
//! # The extension
//! What standard URDF cannot say travels in elements of the `drillsim`
//! namespace (`xmlns:drillsim`), which standard URDF tools ignore:
//!
//! ```xml
//! <drillsim:spring joint="rod_1_x" stiffness="49.8" rest="0"/>   <!-- N m/rad, rad -->
//! <drillsim:shell link="shell" inner_diameter="0.191" wall="0.00508" length="0.06"
//!                 contact_stiffness="270000" contact_damping="0"/>  <!-- m, N/m, N s/m -->
//! ```
//!
//! Every rod joint axis needs a spring; the shell needs its element.

use crate::record::Cylinder;
use crate::rig::chain::{Body, Chain, Joint, JointKind, RotorContact, Shape, ShellContact, Vec3};
use crate::rig::Rig;
use std::collections::HashMap;
use std::fmt::Write as _;
use std::path::Path;

/// The extension's namespace.
pub const NAMESPACE: &str = "https://github.com/drillsim/drillsim/blob/main/docs/urdf-extension.md";

/// A refused URDF: the file, the element and what is wrong.
#[derive(Debug, Clone, PartialEq)]
pub struct UrdfError {
    /// The file.
    pub file: String,
    /// The element (`link "rod_3"`, `joint "drive"`, `drillsim:shell`), or empty.
    pub element: String,
    /// What is wrong.
    pub problem: String,
}

impl std::fmt::Display for UrdfError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        if self.element.is_empty() {
            write!(f, "{}: {}", self.file, self.problem)
        } else {
            write!(f, "{}: {}: {}", self.file, self.element, self.problem)
        }
    }
}

impl std::error::Error for UrdfError {}

fn inertia_xml(ixx: f64, iyy: f64, izz: f64) -> String {
    format!("<inertia ixx=\"{ixx}\" ixy=\"0\" ixz=\"0\" iyy=\"{iyy}\" iyz=\"0\" izz=\"{izz}\"/>")
}

/// Writes a rig as URDF text (the layout and extension in the module docs).
pub fn write(rig: &Rig) -> String {
    let n = rig.rod.segments.max(1);
    let l = rig.rod.length;
    let dl = l / n as f64;
    let r_rod = 0.5 * rig.rod.diameter;
    let m_per_len = rig.rod_mass() / l;
    let ei = rig.ei();
    let gj = rig.gj();
    // Uniform rest curvature that puts the free end rho0 along +x.
    let kappa = 2.0 * rig.rod.rho0 / (l * l);
    let mut s = String::new();
    let w = &mut s;
    let _ = writeln!(w, "<?xml version=\"1.0\"?>");
    let _ = writeln!(
        w,
        "<!-- {name}: drill-string rig written by drillsim {v}. Rod: {n} segments, \
         joints at the segment mid-points, EI = {ei} N m^2, GJ = {gj} N m^2. \
         Springs and the shell contact are in the drillsim extension elements. -->",
        name = rig.name,
        v = env!("CARGO_PKG_VERSION"),
    );
    let _ = writeln!(
        w,
        "<robot name=\"{}\" xmlns:drillsim=\"{NAMESPACE}\">",
        rig.name
    );
    let _ = writeln!(w, "  <link name=\"world\"/>");
    // Top disc.
    let td = &rig.top_disc;
    let rt = 0.5 * td.diameter;
    let ixx = 0.5 * td.inertia + td.mass * td.thickness * td.thickness / 12.0;
    let cyl = |r: f64, len: f64, z: f64| {
        format!(
            "<origin xyz=\"0 0 {z}\" rpy=\"0 0 0\"/><geometry><cylinder radius=\"{r}\" length=\"{len}\"/></geometry>"
        )
    };
    let _ = writeln!(
        w,
        "  <link name=\"top_disc\">\n    <inertial><origin xyz=\"0 0 {z}\" rpy=\"0 0 0\"/><mass value=\"{m}\"/>{i}</inertial>\n    <visual>{g}</visual>\n    <collision>{g}</collision>\n  </link>",
        z = 0.5 * td.thickness,
        m = td.mass,
        i = inertia_xml(ixx, ixx, td.inertia),
        g = cyl(rt, td.thickness, 0.5 * td.thickness),
    );
    let _ = writeln!(
        w,
        "  <joint name=\"drive\" type=\"continuous\">\n    <parent link=\"world\"/><child link=\"top_disc\"/>\n    <origin xyz=\"0 0 0\" rpy=\"0 0 0\"/><axis xyz=\"0 0 1\"/>\n  </joint>"
    );
    // Rod segments: rod_0 and rod_N are halves.
    let segment = |w: &mut String, name: &str, len: f64| {
        let m = m_per_len * len;
        let izz = 0.5 * m * r_rod * r_rod;
        let ixx = m * (3.0 * r_rod * r_rod + len * len) / 12.0;
        let _ = writeln!(
            w,
            "  <link name=\"{name}\">\n    <inertial><origin xyz=\"0 0 {z}\" rpy=\"0 0 0\"/><mass value=\"{m}\"/>{i}</inertial>\n    <visual>{g}</visual>\n    <collision>{g}</collision>\n  </link>",
            z = -0.5 * len,
            i = inertia_xml(ixx, ixx, izz),
            g = cyl(r_rod, len, -0.5 * len),
        );
    };
    segment(w, "rod_0", 0.5 * dl);
    let _ = writeln!(
        w,
        "  <joint name=\"rod_0_clamp\" type=\"fixed\">\n    <parent link=\"top_disc\"/><child link=\"rod_0\"/>\n    <origin xyz=\"0 0 0\" rpy=\"0 0 0\"/>\n  </joint>"
    );
    let mut springs = String::new();
    for j in 1..=n {
        let parent = format!("rod_{}", j - 1);
        let dz = if j == 1 { -0.5 * dl } else { -dl };
        let axes = [
            ("x", "1 0 0", ei / dl, 0.0, rig.rod.bending_damping),
            ("y", "0 1 0", ei / dl, -kappa * dl, rig.rod.bending_damping),
            ("z", "0 0 1", gj / dl, 0.0, rig.rod.torsion_damping),
        ];
        for (a, (axis, xyz, k, rest, c)) in axes.iter().enumerate() {
            let from = if a == 0 {
                parent.clone()
            } else {
                format!("rod_{j}_{}_link", axes[a - 1].0)
            };
            let to = if a == 2 {
                format!("rod_{j}")
            } else {
                format!("rod_{j}_{axis}_link")
            };
            if a < 2 {
                let _ = writeln!(w, "  <link name=\"{to}\"/>");
            }
            let z = if a == 0 { dz } else { 0.0 };
            let _ = writeln!(
                w,
                "  <joint name=\"rod_{j}_{axis}\" type=\"continuous\">\n    <parent link=\"{from}\"/><child link=\"{to}\"/>\n    <origin xyz=\"0 0 {z}\" rpy=\"0 0 0\"/><axis xyz=\"{xyz}\"/>\n    <dynamics damping=\"{c}\" friction=\"0\"/>\n  </joint>"
            );
            let _ = writeln!(
                springs,
                "  <drillsim:spring joint=\"rod_{j}_{axis}\" stiffness=\"{k}\" rest=\"{rest}\"/>"
            );
        }
        segment(w, &format!("rod_{j}"), if j == n { 0.5 * dl } else { dl });
    }
    // Bottom disc and imbalance.
    let bd = &rig.bottom_disc;
    let rb = 0.5 * bd.diameter;
    let ixx = 0.5 * bd.inertia + bd.mass * bd.thickness * bd.thickness / 12.0;
    let _ = writeln!(
        w,
        "  <link name=\"bottom_disc\">\n    <inertial><origin xyz=\"0 0 0\" rpy=\"0 0 0\"/><mass value=\"{m}\"/>{i}</inertial>\n    <visual>{g}</visual>\n    <collision>{g}</collision>\n  </link>",
        m = bd.mass,
        i = inertia_xml(ixx, ixx, bd.inertia),
        g = cyl(rb, bd.thickness, 0.0),
    );
    let _ = writeln!(
        w,
        "  <joint name=\"bottom_disc_clamp\" type=\"fixed\">\n    <parent link=\"rod_{n}\"/><child link=\"bottom_disc\"/>\n    <origin xyz=\"0 0 {z}\" rpy=\"0 0 0\"/>\n  </joint>",
        z = -0.5 * dl
    );
    let im = &rig.imbalance;
    let _ = writeln!(
        w,
        "  <link name=\"imbalance\">\n    <inertial><origin xyz=\"0 0 0\" rpy=\"0 0 0\"/><mass value=\"{m}\"/>{i}</inertial>\n    <visual><origin xyz=\"0 0 0\" rpy=\"0 0 0\"/><geometry><sphere radius=\"0.005\"/></geometry></visual>\n  </link>",
        m = im.mass,
        i = inertia_xml(0.0, 0.0, 0.0),
    );
    let _ = writeln!(
        w,
        "  <joint name=\"imbalance_mount\" type=\"fixed\">\n    <parent link=\"bottom_disc\"/><child link=\"imbalance\"/>\n    <origin xyz=\"{e} 0 {z}\" rpy=\"0 0 0\"/>\n  </joint>",
        e = im.radius,
        z = 0.5 * bd.thickness,
    );
    // Shell.
    let sh = &rig.shell;
    let _ = writeln!(w, "  <link name=\"shell\"/>");
    let _ = writeln!(
        w,
        "  <joint name=\"shell_mount\" type=\"fixed\">\n    <parent link=\"world\"/><child link=\"shell\"/>\n    <origin xyz=\"0 0 {z}\" rpy=\"0 0 0\"/>\n  </joint>",
        z = -l
    );
    let _ = writeln!(
        w,
        "  <drillsim:shell link=\"shell\" inner_diameter=\"{}\" wall=\"{}\" length=\"{}\" contact_stiffness=\"{}\" contact_damping=\"{}\"/>",
        sh.inner_diameter, sh.wall, sh.length, sh.contact_stiffness, sh.contact_damping
    );
    s.push_str(&springs);
    s.push_str("</robot>\n");
    s
}

/// A rigid transform: rotation matrix and translation.
#[derive(Debug, Clone, Copy)]
struct Frame {
    r: [[f64; 3]; 3],
    p: Vec3,
}

impl Frame {
    const IDENTITY: Frame = Frame {
        r: [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
        p: [0.0; 3],
    };

    fn from_urdf(o: &urdf_rs::Pose) -> Frame {
        let [roll, pitch, yaw] = o.rpy.0;
        let (sr, cr) = roll.sin_cos();
        let (sp, cp) = pitch.sin_cos();
        let (sy, cy) = yaw.sin_cos();
        // R = Rz(yaw) Ry(pitch) Rx(roll), the URDF convention.
        let r = [
            [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
            [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
            [-sp, cp * sr, cp * cr],
        ];
        Frame { r, p: o.xyz.0 }
    }

    fn apply(&self, v: Vec3) -> Vec3 {
        let mut out = self.p;
        for (i, o) in out.iter_mut().enumerate() {
            *o += (0..3).map(|k| self.r[i][k] * v[k]).sum::<f64>();
        }
        out
    }

    fn then(&self, inner: &Frame) -> Frame {
        let mut r = [[0.0; 3]; 3];
        for (i, row) in r.iter_mut().enumerate() {
            for (j, x) in row.iter_mut().enumerate() {
                *x = (0..3).map(|k| self.r[i][k] * inner.r[k][j]).sum();
            }
        }
        Frame {
            r,
            p: self.apply(inner.p),
        }
    }

    fn is_pure_translation(&self) -> bool {
        let id = Frame::IDENTITY.r;
        (0..3).all(|i| (0..3).all(|j| (self.r[i][j] - id[i][j]).abs() < 1e-12))
    }
}

/// Mass properties accumulated over fused links: mass, first moment, and the
/// inertia about the body frame's origin.
#[derive(Debug, Clone, Copy, Default)]
struct MassAcc {
    m: f64,
    first: Vec3,
    i_origin: [[f64; 3]; 3],
}

impl MassAcc {
    /// Adds a mass `m` at `c` with inertia `i` (about `c`, body axes).
    fn add(&mut self, m: f64, c: Vec3, i: [[f64; 3]; 3]) {
        self.m += m;
        let c2: f64 = c.iter().map(|x| x * x).sum();
        for a in 0..3 {
            self.first[a] += m * c[a];
            for b in 0..3 {
                let delta = if a == b { 1.0 } else { 0.0 };
                self.i_origin[a][b] += i[a][b] + m * (c2 * delta - c[a] * c[b]);
            }
        }
    }

    fn finish(&self) -> (f64, Vec3, [[f64; 3]; 3]) {
        if self.m <= 0.0 {
            return (0.0, [0.0; 3], [[0.0; 3]; 3]);
        }
        let com = self.first.map(|x| x / self.m);
        let c2: f64 = com.iter().map(|x| x * x).sum();
        let mut i = self.i_origin;
        for (a, row) in i.iter_mut().enumerate() {
            for (b, x) in row.iter_mut().enumerate() {
                let delta = if a == b { 1.0 } else { 0.0 };
                *x -= self.m * (c2 * delta - com[a] * com[b]);
            }
        }
        (self.m, com, i)
    }
}

/// Reads a URDF file into a chain (see the module docs for what it needs).
pub fn read(path: &Path) -> Result<Chain, UrdfError> {
    let file = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|e| UrdfError {
        file: file.clone(),
        element: String::new(),
        problem: format!("cannot read the file: {e}"),
    })?;
    read_str(&text, &file)
}

/// An extension element: its local name and attributes.
type Extension = (String, HashMap<String, String>);

/// The `drillsim:` extension elements of a URDF text.
fn extensions(text: &str) -> Result<Vec<Extension>, String> {
    use quick_xml::events::Event;
    let mut reader = quick_xml::Reader::from_str(text);
    let mut out = Vec::new();
    loop {
        match reader.read_event() {
            Ok(Event::Start(e)) | Ok(Event::Empty(e)) => {
                let name = String::from_utf8_lossy(e.name().as_ref()).into_owned();
                if let Some(local) = name.strip_prefix("drillsim:") {
                    let mut attrs = HashMap::new();
                    for a in e.attributes() {
                        let a = a.map_err(|err| format!("{name}: bad attribute: {err}"))?;
                        let k = String::from_utf8_lossy(a.key.as_ref()).into_owned();
                        let v = a
                            .unescape_value()
                            .map_err(|err| format!("{name}: bad attribute {k}: {err}"))?
                            .into_owned();
                        attrs.insert(k, v);
                    }
                    out.push((local.to_string(), attrs));
                }
            }
            Ok(Event::Eof) => break,
            Ok(_) => {}
            Err(e) => return Err(format!("not well-formed XML: {e}")),
        }
    }
    Ok(out)
}

/// Reads URDF text into a chain; `file` names it in errors.
pub fn read_str(text: &str, file: &str) -> Result<Chain, UrdfError> {
    let err = |element: &str, problem: String| UrdfError {
        file: file.to_string(),
        element: element.to_string(),
        problem,
    };
    let robot = urdf_rs::read_from_string(text)
        .map_err(|e| err("", format!("does not parse as URDF: {e}")))?;
    let ext = extensions(text).map_err(|e| err("", e))?;

    // Extension elements.
    let num = |elem: &str, attrs: &HashMap<String, String>, key: &str| -> Result<f64, UrdfError> {
        let v = attrs
            .get(key)
            .ok_or_else(|| err(elem, format!("missing attribute `{key}`")))?;
        v.trim()
            .parse::<f64>()
            .ok()
            .filter(|x| x.is_finite())
            .ok_or_else(|| {
                err(
                    elem,
                    format!("attribute `{key}` = \"{v}\" is not a finite number"),
                )
            })
    };
    let mut springs: HashMap<String, (f64, f64)> = HashMap::new();
    let mut shell_ext = None;
    for (name, attrs) in &ext {
        match name.as_str() {
            "spring" => {
                let joint = attrs
                    .get("joint")
                    .ok_or_else(|| err("drillsim:spring", "missing attribute `joint`".into()))?;
                let elem = format!("drillsim:spring for joint \"{joint}\"");
                let k = num(&elem, attrs, "stiffness")?;
                let rest = match attrs.get("rest") {
                    Some(_) => num(&elem, attrs, "rest")?,
                    None => 0.0,
                };
                if k <= 0.0 {
                    return Err(err(
                        &elem,
                        format!("a spring without stiffness (stiffness = {k}): it must be > 0"),
                    ));
                }
                springs.insert(joint.clone(), (k, rest));
            }
            "shell" => {
                let elem = "drillsim:shell";
                let link = attrs
                    .get("link")
                    .cloned()
                    .ok_or_else(|| err(elem, "missing attribute `link`".into()))?;
                let d = num(elem, attrs, "inner_diameter")?;
                let wall = num(elem, attrs, "wall")?;
                let len = num(elem, attrs, "length")?;
                let k = num(elem, attrs, "contact_stiffness")?;
                let c = match attrs.get("contact_damping") {
                    Some(_) => num(elem, attrs, "contact_damping")?,
                    None => 0.0,
                };
                for (key, v) in [
                    ("inner_diameter", d),
                    ("wall", wall),
                    ("length", len),
                    ("contact_stiffness", k),
                ] {
                    if v <= 0.0 {
                        return Err(err(elem, format!("`{key}` = {v} must be > 0")));
                    }
                }
                if c < 0.0 {
                    return Err(err(elem, format!("`contact_damping` = {c} must be >= 0")));
                }
                shell_ext = Some((link, d, wall, len, k, c));
            }
            other => {
                return Err(err(
                    &format!("drillsim:{other}"),
                    "unknown extension element (known: drillsim:spring, drillsim:shell)".into(),
                ))
            }
        }
    }

    // The tree.
    let links: HashMap<&str, &urdf_rs::Link> =
        robot.links.iter().map(|l| (l.name.as_str(), l)).collect();
    let mut parent_of: HashMap<&str, &urdf_rs::Joint> = HashMap::new();
    let mut children: HashMap<&str, Vec<&urdf_rs::Joint>> = HashMap::new();
    for j in &robot.joints {
        for (role, name) in [("parent", &j.parent.link), ("child", &j.child.link)] {
            if !links.contains_key(name.as_str()) {
                return Err(err(
                    &format!("joint \"{}\"", j.name),
                    format!("its {role} link \"{name}\" is not defined"),
                ));
            }
        }
        if let Some(other) = parent_of.insert(j.child.link.as_str(), j) {
            return Err(err(
                &format!("link \"{}\"", j.child.link),
                format!(
                    "has two parent joints (\"{}\" and \"{}\"): the rig must be a tree without loops",
                    other.name, j.name
                ),
            ));
        }
        children.entry(j.parent.link.as_str()).or_default().push(j);
    }
    let roots: Vec<&str> = robot
        .links
        .iter()
        .map(|l| l.name.as_str())
        .filter(|n| !parent_of.contains_key(n))
        .collect();
    if roots.len() != 1 {
        return Err(err(
            "",
            if roots.is_empty() {
                "every link has a parent: the joints form a loop".to_string()
            } else {
                format!(
                    "needs exactly one root link (`world`), found {}: {}",
                    roots.len(),
                    roots.join(", ")
                )
            },
        ));
    }
    // Every link must be reachable from the root (else a loop hides it).
    {
        let mut seen = 0usize;
        let mut stack = vec![roots[0]];
        while let Some(l) = stack.pop() {
            seen += 1;
            if seen > links.len() {
                break;
            }
            for j in children.get(l).into_iter().flatten() {
                stack.push(j.child.link.as_str());
            }
        }
        if seen != links.len() {
            return Err(err(
                "",
                "some links are not reachable from the root: the joints form a loop".into(),
            ));
        }
    }
    for need in ["world", "top_disc", "bottom_disc", "shell"] {
        if !links.contains_key(need) {
            return Err(err(
                &format!("link \"{need}\""),
                "missing: the rig needs links world, top_disc, the rod chain, bottom_disc and shell"
                    .into(),
            ));
        }
    }
    if roots[0] != "world" {
        return Err(err(
            &format!("link \"{}\"", roots[0]),
            "the root link must be `world`".into(),
        ));
    }

    // Fuse: walk the tree, one body per movable joint.
    struct Pending<'a> {
        link: &'a str,
        frame: Frame,
        body: Option<usize>,
    }
    let mut bodies: Vec<(String, MassAcc, Vec<Shape>)> = Vec::new();
    let mut joints: Vec<Joint> = Vec::new();
    let mut link_body: HashMap<&str, (Option<usize>, Frame)> = HashMap::new();
    let mut stack = vec![Pending {
        link: "world",
        frame: Frame::IDENTITY,
        body: None,
    }];
    let is_massless = |l: &urdf_rs::Link| l.inertial.mass.value == 0.0;
    let axis_of = |j: &urdf_rs::Joint| j.axis.xyz.0;
    while let Some(Pending { link, frame, body }) = stack.pop() {
        link_body.insert(link, (body, frame));
        let l = links[link];
        if let Some(b) = body {
            let inert = &l.inertial;
            let f = frame.then(&Frame::from_urdf(&inert.origin));
            let ii = &inert.inertia;
            let local = [
                [ii.ixx, ii.ixy, ii.ixz],
                [ii.ixy, ii.iyy, ii.iyz],
                [ii.ixz, ii.iyz, ii.izz],
            ];
            // R I R^T: the inertia in the link's axes.
            let rot: [[f64; 3]; 3] = std::array::from_fn(|a| {
                std::array::from_fn(|c| {
                    (0..3)
                        .flat_map(|k| (0..3).map(move |m| (k, m)))
                        .map(|(k, m)| f.r[a][k] * local[k][m] * f.r[c][m])
                        .sum()
                })
            });
            if inert.mass.value < 0.0 {
                return Err(err(
                    &format!("link \"{link}\""),
                    format!("negative mass {}", inert.mass.value),
                ));
            }
            bodies[b].1.add(inert.mass.value, f.p, rot);
            for v in &l.visual {
                if let urdf_rs::Geometry::Cylinder { radius, length } = v.geometry {
                    let vf = frame.then(&Frame::from_urdf(&v.origin));
                    bodies[b].2.push(Shape {
                        link: link.to_string(),
                        centre: vf.p,
                        cylinder: Cylinder { radius, length },
                    });
                }
            }
        }
        for j in children.get(link).into_iter().flatten() {
            let jf = frame.then(&Frame::from_urdf(&j.origin));
            let elem = format!("joint \"{}\"", j.name);
            match j.joint_type {
                urdf_rs::JointType::Fixed => stack.push(Pending {
                    link: j.child.link.as_str(),
                    frame: jf,
                    body,
                }),
                urdf_rs::JointType::Revolute | urdf_rs::JointType::Continuous => {
                    if !jf.is_pure_translation() {
                        return Err(err(
                            &elem,
                            "rotated joint frames are not supported: give origin rpy = 0 0 0"
                                .into(),
                        ));
                    }
                    // Collect a run of revolute joints through massless links.
                    let mut run = vec![*j];
                    let mut end = j.child.link.as_str();
                    while run.len() < 3 && is_massless(links[end]) {
                        let next = children.get(end).map(|v| v.as_slice()).unwrap_or(&[]);
                        match next {
                            [n] if matches!(
                                n.joint_type,
                                urdf_rs::JointType::Revolute | urdf_rs::JointType::Continuous
                            ) =>
                            {
                                if n.origin
                                    .xyz
                                    .0
                                    .iter()
                                    .chain(n.origin.rpy.0.iter())
                                    .any(|x| *x != 0.0)
                                {
                                    return Err(err(
                                        &format!("joint \"{}\"", n.name),
                                        "the joints of one rod joint must sit at one point (origin 0 0 0, rpy 0 0 0)".into(),
                                    ));
                                }
                                run.push(*n);
                                end = n.child.link.as_str();
                            }
                            _ => break,
                        }
                    }
                    let child_body = bodies.len();
                    bodies.push((end.to_string(), MassAcc::default(), Vec::new()));
                    let kind = if body.is_none() && run.len() == 1 {
                        if j.name != "drive" || j.child.link != "top_disc" {
                            return Err(err(
                                &elem,
                                "the only movable joint on `world` must be `drive`, to `top_disc`"
                                    .into(),
                            ));
                        }
                        JointKind::Drive {
                            axis: axis_of(j),
                            damping: j.dynamics.as_ref().map(|d| d.damping).unwrap_or(0.0),
                        }
                    } else if run.len() == 3 {
                        let want = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
                        let mut stiffness = [0.0; 3];
                        let mut rest = [0.0; 3];
                        let mut damping = [0.0; 3];
                        for (a, jj) in run.iter().enumerate() {
                            if axis_of(jj) != want[a] {
                                return Err(err(
                                    &format!("joint \"{}\"", jj.name),
                                    format!(
                                        "axis {:?}: a rod joint's three revolute joints must turn about x, y, z in that order",
                                        axis_of(jj)
                                    ),
                                ));
                            }
                            let (k, r) = springs.get(&jj.name).copied().ok_or_else(|| {
                                err(
                                    &format!("joint \"{}\"", jj.name),
                                    "a rod joint without a spring: add <drillsim:spring joint=... stiffness=.../>".into(),
                                )
                            })?;
                            stiffness[a] = k;
                            rest[a] = r;
                            damping[a] = jj.dynamics.as_ref().map(|d| d.damping).unwrap_or(0.0);
                            if damping[a] < 0.0 {
                                return Err(err(
                                    &format!("joint \"{}\"", jj.name),
                                    format!("negative damping {}", damping[a]),
                                ));
                            }
                        }
                        JointKind::Ball {
                            stiffness,
                            rest,
                            damping,
                        }
                    } else {
                        return Err(err(
                            &elem,
                            format!(
                                "a rod joint must be three revolute joints about x, y, z at one point, joined by massless links (found a run of {})",
                                run.len()
                            ),
                        ));
                    };
                    joints.push(Joint {
                        name: j.name.clone(),
                        parent: body,
                        child: child_body,
                        origin: jf.p,
                        kind,
                    });
                    stack.push(Pending {
                        link: end,
                        frame: Frame::IDENTITY,
                        body: Some(child_body),
                    });
                }
                _ => {
                    return Err(err(
                        &elem,
                        format!(
                            "joint type {:?} is not supported (fixed, continuous, revolute)",
                            j.joint_type
                        ),
                    ))
                }
            }
        }
    }

    // A chain: each body has one movable parent and at most one movable child.
    let mut has_child = vec![false; bodies.len()];
    for j in &joints {
        if let Some(p) = j.parent {
            if has_child[p] {
                return Err(err(
                    &format!("link \"{}\"", bodies[p].0),
                    "has two movable child joints: the rod must be a single chain".into(),
                ));
            }
            has_child[p] = true;
        }
    }
    // Bodies in chain order (the walk may not visit them in order).
    let mut order = Vec::new();
    let mut cur = joints.iter().find(|j| j.parent.is_none()).map(|j| j.child);
    while let Some(b) = cur {
        order.push(b);
        cur = joints.iter().find(|j| j.parent == Some(b)).map(|j| j.child);
    }
    let mut new_index = vec![usize::MAX; bodies.len()];
    for (k, &b) in order.iter().enumerate() {
        new_index[b] = k;
    }
    let mut out_bodies = Vec::new();
    for &b in &order {
        let (name, acc, shapes) = &bodies[b];
        let (mass, com, inertia) = acc.finish();
        if mass <= 0.0 {
            return Err(err(
                &format!("link \"{name}\""),
                "a massless link where mass is needed: a moving body must have mass > 0".into(),
            ));
        }
        out_bodies.push(Body {
            name: name.clone(),
            mass,
            com,
            inertia,
            shapes: shapes.clone(),
        });
    }
    let mut out_joints: Vec<Joint> = joints
        .into_iter()
        .map(|mut j| {
            j.parent = j.parent.map(|p| new_index[p]);
            j.child = new_index[j.child];
            j
        })
        .collect();
    out_joints.sort_by_key(|j| j.child);
    if !matches!(
        out_joints.first().map(|j| j.kind),
        Some(JointKind::Drive { .. })
    ) {
        return Err(err(
            "joint \"drive\"",
            "missing: the top disc needs a continuous joint `drive` on `world`".into(),
        ));
    }
    if out_joints.len() < 2 {
        return Err(err(
            "",
            "no rod joints: the rod chain (rod_1_x, rod_1_y, rod_1_z, ...) is missing".into(),
        ));
    }

    // Rotor, imbalance, shell.
    let (rb, rframe) = link_body["bottom_disc"];
    let rotor_body = rb.map(|b| new_index[b]).ok_or_else(|| {
        err(
            "link \"bottom_disc\"",
            "must hang from the rod, not be fixed to world".into(),
        )
    })?;
    if rotor_body != out_bodies.len() - 1 {
        return Err(err(
            "link \"bottom_disc\"",
            "must be on the last body of the chain".into(),
        ));
    }
    let disc = links["bottom_disc"];
    let (radius, thickness) = disc
        .collision
        .iter()
        .map(|c| &c.geometry)
        .chain(disc.visual.iter().map(|v| &v.geometry))
        .find_map(|g| match g {
            urdf_rs::Geometry::Cylinder { radius, length } => Some((*radius, *length)),
            _ => None,
        })
        .ok_or_else(|| {
            err(
                "link \"bottom_disc\"",
                "needs a collision cylinder: the rotor's radius and thickness".into(),
            )
        })?;
    let imbalance = match link_body.get("imbalance") {
        Some((Some(b), f)) => Some((new_index[*b], f.p, links["imbalance"].inertial.mass.value)),
        _ => None,
    };
    let (shell_link, d, wall, len, k, c) = shell_ext.ok_or_else(|| {
        err(
            "drillsim:shell",
            "missing: the shell needs <drillsim:shell link=\"shell\" inner_diameter=... wall=... length=... contact_stiffness=.../>".into(),
        )
    })?;
    let (sb, sframe) = link_body.get(shell_link.as_str()).copied().ok_or_else(|| {
        err(
            "drillsim:shell",
            format!("names link \"{shell_link}\", which is not defined"),
        )
    })?;
    if sb.is_some() {
        return Err(err(
            &format!("link \"{shell_link}\""),
            "the shell must be fixed to `world`".into(),
        ));
    }
    if 2.0 * radius >= d {
        return Err(err(
            "drillsim:shell",
            format!(
                "inner_diameter {d} m must exceed the bottom disc's diameter {} m",
                2.0 * radius
            ),
        ));
    }
    let chain = Chain {
        name: robot.name.clone(),
        bodies: out_bodies,
        joints: out_joints,
        shell: ShellContact {
            inner_radius: 0.5 * d,
            wall,
            length: len,
            z: sframe.p[2],
            stiffness: k,
            damping: c,
        },
        rotor: RotorContact {
            body: rotor_body,
            centre: rframe.p,
            radius,
            thickness,
        },
        imbalance,
    };
    Ok(chain)
}

/// The chain of a rig (writes its URDF and reads it back: one code path).
pub fn chain_of(rig: &Rig) -> Chain {
    read_str(&write(rig), &format!("<rig {}>", rig.name)).expect("a written rig reads back")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn written_rig_reads_back_with_its_masses_and_stiffnesses() {
        let rig = Rig::lab();
        let c = chain_of(&rig);
        let n = rig.rod.segments;
        assert_eq!(c.bodies.len(), n + 1);
        assert_eq!(c.joints.len(), n + 1);
        let total = rig.top_disc.mass + rig.rod_mass() + rig.hanging_mass();
        assert!((c.mass() - total).abs() < 1e-12 * total);
        let dl = rig.rod.length / n as f64;
        for j in &c.joints[1..] {
            match j.kind {
                JointKind::Ball { stiffness, .. } => {
                    assert!((stiffness[0] - rig.ei() / dl).abs() < 1e-9);
                    assert!((stiffness[2] - rig.gj() / dl).abs() < 1e-9);
                }
                _ => panic!("rod joint is not a ball joint"),
            }
        }
        // The rotor sits at the rod's end, at the shell's height.
        let o = c.rest_origins();
        let z = o[c.rotor.body][2] + c.rotor.centre[2];
        assert!((z + rig.rod.length).abs() < 1e-12, "{z}");
        assert!((c.shell.z - z).abs() < 1e-12);
        // The imbalance moves the rotor body's centre of mass off the axis.
        let b = &c.bodies[c.rotor.body];
        let expect = rig.imbalance.mass * rig.imbalance.radius / b.mass;
        assert!((b.com[0] - expect).abs() < 1e-12);
    }

    #[test]
    fn refuses_what_the_rig_needs() {
        let good = write(&Rig::lab());
        let cases = [
            (good.replace("<link name=\"shell\"/>", ""), "shell"),
            (
                good.replace(
                    "joint=\"rod_1_x\" stiffness=\"",
                    "joint=\"rod_1_x\" stiffness=\"-",
                ),
                "without stiffness",
            ),
            (good.replace("<robot", "<robt"), "parse"),
        ];
        for (text, want) in cases.iter() {
            let e = read_str(text, "x.urdf").unwrap_err();
            assert!(e.to_string().contains(want), "{e}");
        }
    }
}
