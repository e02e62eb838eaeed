//! Tests of the SDF/URDF readers against each other, hand values and error reports.

use super::*;
use crate::multibody::{ContactKind, JointKind};
use crate::spatial::Pose;
use nalgebra::{Matrix3, Vector3};
use proptest::prelude::*;

const SDF: &str = include_str!("../../../../models/jumping_robot.sdf");
const URDF: &str = include_str!("../../../../models/jumping_robot.urdf");
const TOL: f64 = 1e-12;

/// 1-based line of the first occurrence of `needle`.
fn line_of(text: &str, needle: &str) -> u32 {
    let at = text.find(needle).unwrap_or_else(|| panic!("{needle:?} not in text"));
    1 + text[..at].matches('\n').count() as u32
}

/// Replace the first occurrence of `from`, insisting it exists.
fn edit(text: &str, from: &str, to: &str) -> String {
    assert!(text.contains(from), "{from:?} not in text");
    text.replacen(from, to, 1)
}

fn close_pose(a: &Pose, b: &Pose) -> bool {
    (a.rot - b.rot).abs().max() < TOL && (a.trans - b.trans).abs().max() < TOL
}

/// Assert two models are the same robot; `root_home` also compares the root joint's home.
fn assert_same(a: &Model, b: &Model, root_home: bool) {
    assert_eq!(a.n_links(), b.n_links());
    assert_eq!(a.parent, b.parent);
    for (la, lb) in a.links.iter().zip(&b.links) {
        assert_eq!(la.name, lb.name);
        let (ia, ib) = (&la.inertia, &lb.inertia);
        assert!((ia.mass - ib.mass).abs() < TOL, "mass of {}", la.name);
        assert!((ia.com - ib.com).abs().max() < TOL, "COM of {}", la.name);
        assert!(
            (ia.inertia_com - ib.inertia_com).abs().max() < TOL,
            "inertia of {}: {} vs {}",
            la.name,
            ia.inertia_com,
            ib.inertia_com
        );
    }
    for (i, (ja, jb)) in a.joints.iter().zip(&b.joints).enumerate() {
        assert_eq!((&ja.name, ja.kind), (&jb.name, jb.kind));
        assert!((ja.screw() - jb.screw()).abs().max() < TOL, "screw of {}", ja.name);
        assert!((a.screws[i] - b.screws[i]).abs().max() < TOL);
        if i > 0 || root_home {
            assert!(
                close_pose(&ja.home, &jb.home),
                "home of {}: {:?} vs {:?}",
                ja.name,
                ja.home,
                jb.home
            );
        }
        assert_eq!(ja.limits, jb.limits, "limits of {}", ja.name);
    }
    assert_eq!(a.contacts.len(), b.contacts.len());
    for (ca, cb) in a.contacts.iter().zip(&b.contacts) {
        assert_eq!((&ca.name, ca.link), (&cb.name, cb.link));
        assert!((ca.point - cb.point).abs().max() < TOL);
        match (ca.kind, cb.kind) {
            (ContactKind::Pin { axis: x }, ContactKind::Pin { axis: y }) => {
                assert!((x - y).abs().max() < TOL)
            }
            (ContactKind::Point, ContactKind::Point) => {}
            k => panic!("contact kinds differ: {k:?}"),
        }
    }
}

#[test]
fn builtin_files_agree() {
    let s = parse_sdf(SDF, "jumping_robot.sdf").unwrap();
    let u = parse_urdf(URDF, "jumping_robot.urdf").unwrap();
    assert_same(&s, &u, false);
    // The floating root's home: its pose in the SDF model frame; identity in URDF.
    assert!(close_pose(
        &s.joints[0].home,
        &Pose::from_translation(Vector3::new(0.0, 0.0, 1.1))
    ));
    assert!(close_pose(&u.joints[0].home, &Pose::identity()));
    assert_eq!(parse_robot(SDF, "x").unwrap(), s);
    assert_eq!(parse_robot(URDF, "x").unwrap(), u);
}

#[test]
fn builtin_matches_hand_values() {
    let m = parse_sdf(SDF, "jumping_robot.sdf").unwrap();
    let mut names: Vec<&str> = m.links.iter().map(|l| l.name.as_str()).collect();
    names.sort();
    assert_eq!(names, ["shank_l", "shank_r", "thigh_l", "thigh_r", "torso"]);
    assert_eq!(
        (m.links[0].name.as_str(), m.joints[0].name.as_str()),
        ("torso", "floating_base")
    );
    assert!(m.is_floating());
    let mut q = m.q_names();
    q.sort();
    assert_eq!(q, ["hip_l", "hip_r", "knee_l", "knee_r"]);
    for (child, parent) in [
        ("thigh_r", "torso"),
        ("shank_r", "thigh_r"),
        ("thigh_l", "torso"),
        ("shank_l", "thigh_l"),
    ] {
        assert_eq!(m.parent[m.link_index(child).unwrap()], m.link_index(parent));
    }
    assert!((m.total_mass() - 2.309).abs() < TOL);
    let (r, l) = (0.02f64, 0.55f64);
    let thigh = &m.links[m.link_index("thigh_r").unwrap()].inertia;
    let j = 0.428 * (3.0 * r * r + l * l) / 12.0;
    assert!(
        (thigh.inertia_com - Matrix3::from_diagonal(&Vector3::new(j, j, 0.428 * r * r / 2.0)))
            .abs()
            .max()
            < TOL
    );
    assert!((thigh.com - Vector3::new(0.0, 0.0, -0.275)).abs().max() < TOL);
    let torso = &m.links[0].inertia;
    let jt = 0.883 * (3.0 * r * r + l * l) / 12.0;
    assert!(
        (torso.inertia_com - Matrix3::from_diagonal(&Vector3::new(0.883 * r * r / 2.0, jt, jt)))
            .abs()
            .max()
            < TOL
    );
    let knee = &m.joints[m.joint_index("knee_r").unwrap()];
    assert!(
        (knee.screw() - crate::spatial::stack(&-Vector3::y(), &Vector3::zeros()))
            .abs()
            .max()
            < TOL
    );
    assert!(close_pose(
        &knee.home,
        &Pose::from_translation(Vector3::new(0.0, 0.0, -0.55))
    ));
    let hip_l = &m.joints[m.joint_index("hip_l").unwrap()];
    assert!((hip_l.axis - Vector3::y()).norm() < TOL);
    assert!(close_pose(
        &hip_l.home,
        &Pose::from_translation(Vector3::new(0.275, 0.0, 0.0))
    ));
    let lim = knee.limits.unwrap();
    assert_eq!(
        (lim.lower, lim.upper, lim.effort, lim.velocity),
        (-0.2, 3.0, f64::INFINITY, f64::INFINITY)
    );
    assert_eq!(hip_l.limits.unwrap().lower, -1.6);
    let foot = &m.contacts[m.contact_index("foot_r").unwrap()];
    assert_eq!(m.links[foot.link].name, "shank_r");
    assert_eq!(foot.point, Vector3::new(0.0, 0.0, -0.55));
    assert_eq!(foot.kind, ContactKind::Pin { axis: Vector3::y() });
}

#[test]
fn sdf_frames_match_hand_computed_urdf() {
    // Link a yawed 90° at (0, 0, 1); link b yawed 150° at (0.5, 0, 1) in the model frame.
    let yb = 150f64.to_radians();
    // b's axis is the model x axis; in b's frame Rz(150°)ᵀ·x. The joint pose lies on it.
    let ab = Vector3::new(yb.cos(), -yb.sin(), 0.0);
    let sdf = format!(
        r#"<sdf version="1.6"><model name="pair">
      <link name="a"><pose>0 0 1 0 0 1.5707963267948966</pose>
        <inertial><pose>0.1 0 0 0.3 0 0</pose><mass>2</mass>
          <inertia><ixx>1</ixx><iyy>2</iyy><izz>3</izz></inertia></inertial></link>
      <link name="b"><pose>0.5 0 1 0 0 {yb:?}</pose>
        <inertial><mass>1</mass><inertia><ixx>0.1</ixx><iyy>0.1</iyy><izz>0.1</izz></inertia></inertial></link>
      <joint name="base" type="revolute"><parent>world</parent><child>a</child>
        <pose>0 0 0 0 0 1.5707963267948966</pose><axis><xyz>1 0 0</xyz></axis></joint>
      <joint name="j" type="revolute"><parent>a</parent><child>b</child><pose>{:?} {:?} 0 0.4 0.5 0.6</pose>
        <axis><xyz>2 0 0</xyz><use_parent_model_frame>true</use_parent_model_frame>
          <limit><lower>-1</lower><upper>1</upper><effort>-1</effort><velocity>3</velocity></limit></axis></joint>
    </model></sdf>"#,
        0.2 * ab.x,
        0.2 * ab.y
    );
    // By hand: a's inertia Rx(0.3) diag(1,2,3) Rx(0.3)ᵀ; the base axis Rz(90°)·x = y;
    // b in a is Rz(60°) at Rz(−90°)·(0.5, 0, 0) = (0, −0.5, 0).
    let (c, s) = (0.3f64.cos(), 0.3f64.sin());
    let a_hand = format!(
        r#"<origin xyz="0.1 0 0"/><mass value="2"/><inertia ixx="1" iyy="{:?}" izz="{:?}" iyz="{:?}"/>"#,
        2.0 * c * c + 3.0 * s * s,
        2.0 * s * s + 3.0 * c * c,
        -c * s,
    );
    let urdf = |a_inertial: &str| {
        format!(
            r#"<robot name="pair"><link name="world"/>
      <link name="a"><inertial>{a_inertial}</inertial></link>
      <link name="b"><inertial><mass value="1"/><inertia ixx="0.1" iyy="0.1" izz="0.1"/></inertial></link>
      <joint name="base" type="revolute"><parent link="world"/><child link="a"/><origin xyz="0 0 1" rpy="0 0 1.5707963267948966"/><axis xyz="0 1 0"/></joint>
      <joint name="j" type="revolute"><parent link="a"/><child link="b"/>
        <origin xyz="0 -0.5 0" rpy="0 0 {:?}"/><axis xyz="{:?} {:?} 0"/><limit lower="-1" upper="1" velocity="3"/></joint>
    </robot>"#,
            60f64.to_radians(),
            ab.x,
            ab.y
        )
    };
    let ms = parse_sdf(&sdf, "pair.sdf").unwrap();
    let mu = parse_urdf(&urdf(&a_hand), "pair.urdf").unwrap();
    assert_same(&ms, &mu, true);
    // URDF's inertial rpy rotates the inertia the same way.
    let a_rot = r#"<origin xyz="0.1 0 0" rpy="0.3 0 0"/><mass value="2"/><inertia ixx="1" iyy="2" izz="3"/>"#;
    assert_same(&parse_urdf(&urdf(a_rot), "pair.urdf").unwrap(), &mu, true);
    assert!(!ms.is_floating());
    assert_eq!(ms.joints[0].kind, JointKind::Revolute);
    assert!((ms.joints[1].origin - ab * 0.2).norm() < TOL);
    assert!((ms.joints[0].axis - Vector3::y()).norm() < TOL);
    // Without use_parent_model_frame the axis follows the joint pose's rotation instead.
    let ms2 = parse_sdf(&sdf.replace("true</use", "false</use"), "pair.sdf").unwrap();
    let r = Pose::from_xyz_rpy(Vector3::zeros(), Vector3::new(0.4, 0.5, 0.6)).rot;
    assert!((ms2.joints[1].axis - r * Vector3::x()).norm() < TOL);
}

#[test]
fn world_joint_gives_fixed_base() {
    let sdf = edit(
        SDF,
        "<joint name=\"hip_r\"",
        "<joint name=\"slider\" type=\"prismatic\"><parent>world</parent><child>torso</child><axis><xyz>0 0 3</xyz></axis></joint><joint name=\"hip_r\"",
    );
    let m = parse_sdf(&sdf, "x").unwrap();
    assert!(!m.is_floating());
    assert_eq!(
        (m.joints[0].name.as_str(), m.joints[0].kind),
        ("slider", JointKind::Prismatic)
    );
    assert_eq!(m.nv, 5);
    assert!(close_pose(
        &m.joints[0].home,
        &Pose::from_translation(Vector3::new(0.0, 0.0, 1.1))
    ));
    assert!((m.joints[0].screw() - crate::spatial::stack(&Vector3::zeros(), &Vector3::z())).norm() < TOL);
    let urdf = edit(
        URDF,
        "<joint name=\"hip_r\"",
        "<link name=\"world\"/><joint name=\"weld\" type=\"fixed\"><parent link=\"world\"/><child link=\"torso\"/><origin xyz=\"0 0 1.1\"/></joint><joint name=\"hip_r\"",
    );
    let m = parse_urdf(&urdf, "x").unwrap();
    assert_eq!(
        (m.joints[0].name.as_str(), m.joints[0].kind, m.nv),
        ("weld", JointKind::Fixed, 4)
    );
    assert!(close_pose(
        &m.joints[0].home,
        &Pose::from_translation(Vector3::new(0.0, 0.0, 1.1))
    ));
}

/// Parse `text` (either format), expect an error at the line of `at`, and return it.
fn fails(text: &str, at: &str, element: &str, attribute: Option<&str>, words: &[&str]) -> DescriptionError {
    let e = parse_robot(text, "robot.xml").expect_err("should fail");
    let shown = e.to_string();
    assert_eq!(e.line, line_of(text, at), "{shown}");
    assert_eq!(e.element, element, "{shown}");
    assert_eq!(e.attribute.as_deref(), attribute, "{shown}");
    let prefix = format!("robot.xml:{}: <{element}>", e.line);
    assert!(shown.starts_with(&prefix), "{shown}");
    if let Some(a) = attribute {
        assert!(shown.contains(&format!(" attribute \"{a}\"")), "{shown}");
    }
    for w in words {
        assert!(shown.contains(w), "{shown} lacks {w}");
    }
    e
}

#[test]
fn errors_name_line_element_and_expectation() {
    let t = edit(SDF, "<mass>0.428</mass>", "<mass>0.2x</mass>");
    let e = fails(&t, "<mass>0.2x", "mass", None, &[]);
    assert_eq!(
        e.to_string(),
        format!(
            "robot.xml:{}: <mass>: \"0.2x\" is not a number: expected the link mass in kg",
            e.line
        )
    );
    let t = edit(URDF, "<mass value=\"0.428\"/>", "<mass value=\"0.2x\"/>");
    fails(
        &t,
        "<mass value=\"0.2x",
        "mass",
        Some("value"),
        &["\"0.2x\" is not a number", "kg"],
    );
    let t = edit(SDF, "<mass>0.883</mass>", "<mass>-0.883</mass>");
    fails(
        &t,
        "<mass>-0.883",
        "mass",
        None,
        &["-0.883", "plausible link mass", "0.001 to 1000 kg"],
    );
    let t = edit(URDF, "<mass value=\"0.883\"/>", "<mass value=\"-1\"/>");
    fails(&t, "<mass value=\"-1", "mass", Some("value"), &["plausible link mass"]);
    let t = edit(
        SDF,
        "name=\"knee_l\" type=\"revolute\"",
        "name=\"knee_l\" type=\"ball\"",
    );
    fails(
        &t,
        "\"knee_l\" type=\"ball",
        "joint",
        Some("type"),
        &["\"ball\"", "revolute", "continuous", "prismatic", "fixed"],
    );
    let t = edit(
        URDF,
        "name=\"hip_l\" type=\"revolute\"",
        "name=\"hip_l\" type=\"universal\"",
    );
    fails(
        &t,
        "type=\"universal",
        "joint",
        Some("type"),
        &["\"universal\"", "revolute"],
    );
    let t = edit(SDF, "<child>shank_l</child>", "<child>shin_l</child>");
    fails(&t, "<child>shin_l", "child", None, &["unknown link \"shin_l\""]);
    let t = edit(URDF, "<parent link=\"thigh_l\"/>", "<parent link=\"thighl\"/>");
    fails(
        &t,
        "<parent link=\"thighl",
        "parent",
        Some("link"),
        &["unknown link \"thighl\""],
    );
    let t = edit(SDF, "<pose>0.275 0 1.1 0 0 0</pose>", "<pose>0.275 0 1.1 0 0</pose>");
    fails(
        &t,
        "<pose>0.275 0 1.1 0 0<",
        "pose",
        None,
        &["5 numbers", "expected 6", "m", "rad"],
    );
    let t = edit(URDF, "<origin xyz=\"0 0 -0.55\" rpy", "<origin xyz=\"0 0 -0.55 1\" rpy");
    fails(
        &t,
        "xyz=\"0 0 -0.55 1\"",
        "origin",
        Some("xyz"),
        &["4 numbers", "expected 3"],
    );
    let t = edit(SDF, "<mass>0.285</mass>", "<mass>0.285</mas>");
    fails(&t, "</mas>", "xml", None, &["malformed XML", "mas"]);
    let t = edit(
        URDF,
        "<limit lower=\"-1.6\" upper=\"1.6\"/>",
        "<limit lower=\"-1.6\" upper=\"1.6\">",
    );
    fails(
        &t,
        "</joint>\n  <joint name=\"knee_r\"",
        "xml",
        None,
        &["malformed XML"],
    );
    // Two roots: without hip_l, thigh_l has no parent joint.
    let start = SDF.find("<joint name=\"hip_l\"").unwrap();
    let end = start + SDF[start..].find("</joint>").unwrap() + "</joint>".len();
    let t = format!("{}{}", &SDF[..start], &SDF[end..]);
    fails(&t, "<model", "model", None, &["more than one root", "torso", "thigh_l"]);
    let start = URDF.find("<joint name=\"hip_r\"").unwrap();
    let end = start + URDF[start..].find("</joint>").unwrap() + "</joint>".len();
    let t = format!("{}{}", &URDF[..start], &URDF[end..]);
    fails(&t, "<robot", "robot", None, &["more than one root", "thigh_r"]);
}

#[test]
fn more_errors() {
    // A child with two parent joints.
    let t = edit(
        URDF,
        "<joint name=\"hip_r\"",
        "<joint name=\"extra\" type=\"fixed\"><parent link=\"torso\"/><child link=\"shank_r\"/></joint>\n<joint name=\"hip_r\"",
    );
    fails(
        &t,
        "<joint name=\"knee_r\"",
        "joint",
        None,
        &["shank_r", "already has parent joint \"extra\""],
    );
    // A ModelError from Model::new (unphysical inertia) is reported at <model>.
    let t = edit(SDF, "<ixx>0.0001766</ixx>", "<ixx>1</ixx>");
    fails(&t, "<model", "model", None, &["torso", "not physical"]);
    fails(
        &edit(SDF, "<link name=\"thigh_l\">", "<link name=\"thigh_r\">"),
        "<link name=\"thigh_r\">\n      <pose>0.275",
        "link",
        Some("name"),
        &["duplicate link"],
    );
    fails(
        &edit(SDF, "<xyz>0 1 0</xyz>", "<xyz>0 0 0</xyz>"),
        "<xyz>0 0 0",
        "xyz",
        None,
        &["zero length"],
    );
    fails(
        &edit(
            SDF,
            "<pose>0 0 -0.55 0 0 0</pose>",
            "<pose relative_to=\"x\">0 0 -0.55 0 0 0</pose>",
        ),
        "relative_to",
        "pose",
        Some("relative_to"),
        &["not supported"],
    );
    fails(
        &edit(
            SDF,
            "<xyz>0 -1 0</xyz>",
            "<xyz>0 -1 0</xyz><use_parent_model_frame>yes</use_parent_model_frame>",
        ),
        "yes",
        "use_parent_model_frame",
        None,
        &["\"yes\" is not a boolean"],
    );
    fails(
        &edit(SDF, "<lower>-0.2</lower>", "<lower>9</lower>"),
        "<limit><lower>9",
        "limit",
        None,
        &["lower limit 9 exceeds upper limit 3 rad"],
    );
    fails(
        &edit(SDF, "<upper>1.6</upper>", "<upper>1.6rad</upper>"),
        "1.6rad",
        "upper",
        None,
        &["upper position limit in rad"],
    );
    fails(
        &edit(URDF, "upper=\"3.0\"/>", "upper=\"3.0\" velocity=\"-2\"/>"),
        "velocity=\"-2",
        "limit",
        Some("velocity"),
        &["negative", "rad/s"],
    );
    fails(
        &edit(SDF, "link=\"shank_l\" type=\"pin\"", "link=\"shank_x\" type=\"pin\""),
        "shank_x",
        "pamkit:contact",
        Some("link"),
        &["unknown link"],
    );
    fails(
        &edit(URDF, "link=\"shank_l\" type=\"pin\"", "link=\"shank_l\" type=\"point\""),
        "<axis xyz=\"0 1 0\"/>\n  </pamkit:contact>\n</robot>",
        "axis",
        None,
        &["point contact has no axis"],
    );
    fails(
        &edit(SDF, "type=\"pin\"", "type=\"hinge\""),
        "hinge",
        "pamkit:contact",
        Some("type"),
        &["point or pin"],
    );
    let start = SDF.find("<link name=\"torso\">").unwrap();
    let (a, b) = (
        start + SDF[start..].find("<inertial>").unwrap(),
        start + SDF[start..].find("</inertial>").unwrap(),
    );
    let t = format!("{}{}", &SDF[..a], &SDF[b + "</inertial>".len()..]);
    fails(&t, "<link name=\"torso\">", "link", None, &["missing <inertial>", "kg"]);
    fails(
        &edit(SDF, "<sdf version", "<sdx version").replace("</sdf>", "</sdx>"),
        "<sdx",
        "sdx",
        None,
        &["<sdf>", "<robot>"],
    );
    fails(
        &edit(SDF, "<model name=\"jumping_robot\">", "<world name=\"w\">").replace("</model>", "</world>"),
        "<sdf",
        "sdf",
        None,
        &["missing <model>"],
    );
    assert!(parse_urdf(SDF, "x").unwrap_err().message.contains("expected <robot>"));
    // A point contact needs no axis.
    let m = parse_robot(
        &edit(
            SDF,
            "type=\"pin\">\n      <pose>0 0 -0.55 0 0 0</pose>\n      <axis>0 1 0</axis>",
            "type=\"point\"><pose>0 0 -0.55 0 0 0</pose>",
        ),
        "x",
    )
    .unwrap();
    assert_eq!(m.contacts[0].kind, ContactKind::Point);
    // Continuous joints have no limits.
    let m = parse_urdf(
        &edit(
            URDF,
            "name=\"hip_r\" type=\"revolute\"",
            "name=\"hip_r\" type=\"continuous\"",
        ),
        "x",
    )
    .unwrap();
    assert!(m.joints[m.joint_index("hip_r").unwrap()].limits.is_none());
}

#[test]
fn load_file_reads_and_names_path() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../models");
    assert_eq!(
        load_robot_file(&dir.join("jumping_robot.urdf")).unwrap(),
        parse_urdf(URDF, "u").unwrap()
    );
    let missing = dir.join("no_such_robot.sdf");
    let e = load_robot_file(&missing).unwrap_err();
    assert!(e.to_string().starts_with(&missing.display().to_string()), "{e}");
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(512))]
    /// Random deletions and insertions in the built-in files never panic.
    #[test]
    fn mutated_files_never_panic(
        urdf in any::<bool>(),
        edits in prop::collection::vec((any::<prop::sample::Index>(), 0usize..12, prop::sample::select(&b"<>/\"= -.0e9x\n"[..])), 1..6),
    ) {
        let mut bytes = if urdf { URDF } else { SDF }.as_bytes().to_vec();
        for (at, op, ch) in edits {
            let i = at.index(bytes.len().max(1)).min(bytes.len());
            match op {
                0..=7 if i < bytes.len() => { bytes.remove(i); }
                8..=9 => bytes.insert(i, ch),
                _ if i < bytes.len() => bytes[i] = ch,
                _ => {}
            }
        }
        let _ = parse_robot(&String::from_utf8_lossy(&bytes), "fuzz");
    }

    /// Arbitrary short markup-like strings never panic.
    #[test]
    fn random_text_never_panics(s in "[<>/a-z:= \"0-9.\\-]{0,300}") {
        let _ = parse_robot(&s, "fuzz");
        let _ = parse_robot(&format!("<sdf><model name=\"m\">{s}</model></sdf>"), "fuzz");
        let _ = parse_robot(&format!("<robot name=\"r\" xmlns:pamkit=\"urn:pamkit\">{s}</robot>"), "fuzz");
    }
}

#[test]
fn huge_angles_are_refused_not_turned_into_nan() {
    // Found by the fuzz tests: rpy = 1e200 rad read as a finite number but its rotation was NaN.
    let t = edit(
        URDF,
        "<origin xyz=\"0 0 -0.275\" rpy=\"0 0 0\"/>",
        "<origin xyz=\"0 0 -0.275\" rpy=\"0 1e200 0\"/>",
    );
    fails(
        &t,
        "<origin xyz=\"0 0 -0.275\" rpy=\"0 1e200",
        "origin",
        Some("rpy"),
        &["finite rotation"],
    );
    let t = edit(
        SDF,
        "<pose>0 0 -0.275 0 0 0</pose>",
        "<pose>0 0 -0.275 1e200 0 0</pose>",
    );
    fails(&t, "<pose>0 0 -0.275 1e200", "pose", None, &["finite rotation"]);
}
