//! Seeded structured fuzzing on stable, in every `cargo test`: the shipped
//! scenario files (with and without `[sweep]`), the lab rig's URDF and a
//! sweep's point file, mutated by a fixed-seed generator (bit flips,
//! truncations, deleted and doubled lines, inserted keys and values,
//! numbers replaced by extremes), each case fed to the same target body as
//! the `cargo fuzz` targets (`fuzz/targets.rs`): no panic, and either `Ok`
//! or a well-formed error. A crash found here becomes a named case of
//! `regressions` below, and a fix.

#[path = "../../fuzz/targets.rs"]
mod targets;

use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};

/// Cases per target.
const CASES: usize = 2000;

/// Numbers and values a mutation puts in place of a number or a value.
const EXTREMES: [&str; 24] = [
    "nan",
    "inf",
    "-inf",
    "1e308",
    "-1e308",
    "1e-320",
    "0",
    "-0.0",
    "-1",
    "1e9",
    "1e12",
    "9223372036854775807",
    "-9223372036854775808",
    "18446744073709551616",
    "0.5",
    "\"\"",
    "\"../../x\"",
    "\"a\\u0000b\"",
    "[]",
    "{}",
    "[[[[1]]]]",
    "true",
    "\"save=../x.rrd\"",
    "{ from = 0, to = 1e308, step = 1e-308 }",
];

/// Keys a mutation inserts (dotted, or a table header).
const KEYS: [&str; 22] = [
    "name",
    "duration",
    "schema",
    "model",
    "rig.m",
    "rig.k_p",
    "rig.urdf",
    "rig.segments",
    "drive.speed_rpm",
    "drive.torque",
    "contact.law",
    "contact.mu",
    "initial.rho",
    "integrator.dt",
    "integrator.method",
    "output.sample_rate",
    "output.rerun",
    "output.frame_rate",
    "sweep.drive.speed_rpm",
    "sweep.rig.m_b",
    "sweep.mode",
    "rapier.dt",
];

/// One mutation of `text`, chosen by `rng`.
fn mutate(rng: &mut StdRng, text: &str, kind: Kind) -> String {
    let mut bytes = text.as_bytes().to_vec();
    let n = bytes.len().max(1);
    match rng.random_range(0..8) {
        0 => {
            let i = rng.random_range(0..n);
            if let Some(b) = bytes.get_mut(i) {
                *b ^= 1 << rng.random_range(0..8);
            }
        }
        1 => bytes.truncate(rng.random_range(0..n)),
        2 | 3 => {
            // A number replaced by an extreme.
            let s = String::from_utf8_lossy(&bytes).into_owned();
            let starts: Vec<usize> = s
                .char_indices()
                .filter(|(i, c)| {
                    c.is_ascii_digit() && (*i == 0 || !s.as_bytes()[i - 1].is_ascii_alphanumeric())
                })
                .map(|(i, _)| i)
                .collect();
            if let Some(&at) = starts.get(rng.random_range(0..starts.len().max(1))) {
                let end = s[at..]
                    .find(|c: char| {
                        !(c.is_ascii_alphanumeric() || c == '.' || c == '-' || c == '+')
                    })
                    .map_or(s.len(), |e| at + e);
                let x = match kind {
                    Kind::Json => [
                        "1e999",
                        "-1",
                        "0",
                        "1.5",
                        "18446744073709551616",
                        "null",
                        "\"x\"",
                    ][rng.random_range(0..7)],
                    Kind::Urdf => {
                        ["NaN", "inf", "-1", "0", "1e308", "-0", "1e-320"][rng.random_range(0..7)]
                    }
                    Kind::Toml => EXTREMES[rng.random_range(0..EXTREMES.len())],
                };
                return format!("{}{x}{}", &s[..at], &s[end..]);
            }
        }
        4 => {
            // A line deleted or doubled.
            let s = String::from_utf8_lossy(&bytes).into_owned();
            let mut lines: Vec<&str> = s.lines().collect();
            if !lines.is_empty() {
                let i = rng.random_range(0..lines.len());
                if rng.random_bool(0.5) {
                    lines.remove(i);
                } else {
                    lines.insert(i, lines[i]);
                }
            }
            return lines.join("\n");
        }
        5 | 6 => {
            // A key with a value inserted at a line start.
            let s = String::from_utf8_lossy(&bytes).into_owned();
            let line_starts: Vec<usize> = std::iter::once(0)
                .chain(s.match_indices('\n').map(|(i, _)| i + 1))
                .collect();
            let at = line_starts[rng.random_range(0..line_starts.len())];
            let ins = match kind {
                Kind::Toml => {
                    let key = KEYS[rng.random_range(0..KEYS.len())];
                    let v = EXTREMES[rng.random_range(0..EXTREMES.len())];
                    if rng.random_bool(0.2) {
                        format!("[{}]\n", key.split('.').next().unwrap_or(key))
                    } else {
                        format!("{key} = {v}\n")
                    }
                }
                Kind::Urdf => [
                    "<link name=\"rod_1\"/>\n",
                    "<joint name=\"drive\" type=\"fixed\"><parent link=\"world\"/><child link=\"shell\"/></joint>\n",
                    "<drillsim:spring joint=\"rod_1_x\" stiffness=\"1\"/>\n",
                    "<drillsim:shell link=\"shell\" inner_diameter=\"0\" wall=\"1\" length=\"1\" contact_stiffness=\"1\"/>\n",
                    "<a><b><c><d></d></c></b></a>\n",
                    "<inertial><mass value=\"-1\"/></inertial>\n",
                    "<!-- -->\n",
                    "<![CDATA[ x ]]>\n",
                ][rng.random_range(0..8)]
                .to_string(),
                Kind::Json => ["\"steps\":-1,", "\"index\":1,", "\"metrics\":{},", "\"dots\":[[1e308,null]],", ",", "{"]
                    [rng.random_range(0..6)]
                    .to_string(),
            };
            return format!("{}{ins}{}", &s[..at], &s[at..]);
        }
        _ => {
            // A random byte inserted.
            let i = rng.random_range(0..=bytes.len());
            bytes.insert(i, rng.random());
        }
    }
    String::from_utf8_lossy(&bytes).into_owned()
}

#[derive(Clone, Copy)]
enum Kind {
    Toml,
    Urdf,
    Json,
}

/// Runs `CASES` mutated inputs (1 to 4 mutations of a seed each) through `target`.
fn fuzz(name: &str, seed: u64, seeds: &[String], kind: Kind, target: fn(&[u8])) {
    let mut rng = StdRng::seed_from_u64(seed);
    for case in 0..CASES {
        let base = &seeds[rng.random_range(0..seeds.len())];
        let mut text = base.clone();
        for _ in 0..rng.random_range(1..=4) {
            text = mutate(&mut rng, &text, kind);
        }
        let r = std::panic::catch_unwind(|| target(text.as_bytes()));
        if r.is_err() {
            let path = std::env::temp_dir().join(format!("drillsim-fuzz-{name}-{case}.txt"));
            let _ = std::fs::write(&path, &text);
            panic!(
                "{name}: case {case} (seed {seed}) panicked; input saved to {}",
                path.display()
            );
        }
    }
}

fn shipped_scenarios() -> Vec<String> {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios");
    let mut v: Vec<_> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    v.sort();
    // The rig scenarios read a URDF (slow to identify per case): keep the
    // ROM ones and the default (the built-in rig) as seeds.
    v.iter()
        .map(|p| std::fs::read_to_string(p).unwrap())
        .filter(|t| !t.contains("urdf ="))
        .collect()
}

#[test]
fn scenario_parser_with_sweeps() {
    let seeds = shipped_scenarios();
    assert!(seeds.iter().any(|s| s.contains("[sweep]")));
    fuzz("scenario", 14, &seeds, Kind::Toml, targets::scenario);
}

#[test]
fn urdf_reader() {
    let seeds = vec![drillsim::run::LAB_RIG_URDF.to_string()];
    fuzz("urdf", 15, &seeds, Kind::Urdf, targets::urdf);
}

#[test]
fn point_file_reader() {
    let (_, good) = targets::small_grid();
    let seeds = vec![String::from_utf8(good.clone()).unwrap()];
    fuzz("point_file", 16, &seeds, Kind::Json, targets::point_file);
}

#[test]
fn calibration_spec_reader() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let shipped = std::fs::read_to_string(root.join("scenarios/calibration/lab-rig.toml")).unwrap();
    // A second seed with the keys a hostile spec would give: a name that is
    // a path, a key free twice.
    let hostile = shipped
        .replace("name = \"lab-rig\"", "name = \"../../x\"")
        .replace("key = \"rod.rho0\"", "key = \"support.bending_stiffness\"");
    assert_ne!(hostile, shipped);
    assert!(
        drillsim::calibrate::spec::Spec::from_text(&hostile, std::path::Path::new("h.toml"))
            .is_err()
    );
    let seeds = vec![shipped, hostile];
    fuzz(
        "calibration_spec",
        17,
        &seeds,
        Kind::Toml,
        targets::calibration_spec,
    );
}

/// Inputs the fuzzing found that once crashed or were wrongly accepted, and
/// the deep nesting that crashed the URDF reader (the TOML parser bounds
/// its recursion itself).
#[test]
fn regressions() {
    let deep_array = format!(
        "schema = 1\nmodel = \"rom.liao4\"\nduration = 1.0\nname = {}{}\n",
        "[".repeat(50_000),
        "]".repeat(50_000)
    );
    let deep_table = format!(
        "schema = 1\nmodel = \"rom.liao4\"\nduration = 1.0\nname = {}1{}\n",
        "{a=".repeat(50_000),
        "}".repeat(50_000)
    );
    let deep_urdf = format!(
        "<robot name=\"x\">{}{}</robot>",
        "<a>".repeat(50_000),
        "</a>".repeat(50_000)
    );
    targets::urdf(deep_urdf.as_bytes());
    assert!(drillsim::rig::urdf::read_str(&deep_urdf, "d.urdf").is_err());
    for text in [
        deep_array.as_str(),
        deep_table.as_str(),
        // A range of more values than usize holds overflowed the value count.
        "schema = 1\nmodel = \"rom.exact3\"\nduration = 1.0\n[drive]\nspeed_rpm = 50.0\n[initial]\nrho = 0.01\n[contact]\nmu_s = 0.3\nmu_k = 0.3\n[sweep]\nrig.m_b = { from = 0, to = 1e308, step = 1e-308 }\n",
    ] {
        targets::scenario(text.as_bytes());
        let r = drillsim::run::load_text(text, "r.toml", "r");
        assert!(r.is_err(), "{text}");
    }
}

/// A scenario that names an endless device as its URDF (found reading the
/// scenario target's reach: the file a scenario names is read from disk) is
/// refused at once; it was read to the end of memory (`check` ended with
/// "out of memory" under a 2 GB `ulimit -v`, and without one the machine's
/// memory filled).
#[cfg(unix)]
#[test]
fn urdf_path_to_a_device() {
    for dev in ["/dev/zero", "/dev/urandom"] {
        if !std::path::Path::new(dev).exists() {
            continue;
        }
        for model in ["rapier", "rom.exact3"] {
            let text = format!(
                "schema = 1\nmodel = \"{model}\"\nduration = 1.0\n[rig]\nurdf = \"{dev}\"\n\
                 [contact]\nmu_s = 0.3\nmu_k = 0.3\n[drive]\nspeed_rpm = 50.0\n[initial]\nrho = 0.01\n"
            );
            targets::scenario(text.as_bytes());
            let e = drillsim::run::load_text(&text, "r.toml", "r").unwrap_err();
            assert_eq!(e.key, "rig.urdf", "{e}");
            assert!(e.to_string().contains("a device, not a file"), "{e}");
        }
    }
}

/// The scenario file itself (and a calibration spec) named as a device is
/// refused without reading (it filled the memory), exit 2.
#[test]
fn scenario_or_spec_path_to_a_device() {
    for dev in ["/dev/zero", "/dev/urandom"] {
        if !std::path::Path::new(dev).exists() {
            continue;
        }
        for args in [&["check", dev][..], &["run", dev], &["calibrate", dev]] {
            let o = crate::support::drillsim().args(args).output().unwrap();
            let err = String::from_utf8_lossy(&o.stderr);
            assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
            assert!(
                err.contains("a device, not a file") && err.contains(dev),
                "{args:?}: {err}"
            );
        }
    }
}

/// Found by `cargo fuzz run urdf` (a lab-rig URDF whose `<?xml` and one end
/// tag were mangled, 14 kB; minimised by hand to the mismatched end tag): the
/// XML error quoted the whole "end tag" up to the next `>`, and a refusal
/// was 9 kB long. Likewise a long element name in any refusal. Both are cut
/// to `MAX_MESSAGE` bytes and say how long they were.
#[test]
fn urdf_refusal_quoting_the_file_stays_short() {
    let end_tag = format!(
        "<robot name=\"x\"><link name=\"a\"></{}></robot>",
        "x".repeat(9000)
    );
    let name = "\u{e9}".repeat(5000);
    let dup_link =
        format!("<robot name=\"x\"><link name=\"{name}\"/><link name=\"{name}\"/></robot>");
    for text in [end_tag, dup_link] {
        targets::urdf(text.as_bytes());
        let e = drillsim::rig::urdf::read_str(&text, "r.urdf").unwrap_err();
        let max = drillsim::rig::urdf::MAX_MESSAGE;
        assert!(
            e.problem.len() < max + 40 && e.element.len() < max + 40,
            "{e}"
        );
        assert!(e.to_string().contains("bytes in all"), "{e}");
    }
}
