//! Inverse kinematics along the SOFM paper's Eq. 27 path.

mod common;

use kinrel::analysis::path::path_configurations;
use kinrel::study::Study;

use common::{example, load_example};

#[test]
fn eq27_path_is_followed_on_one_branch_holding_the_orientation() {
    // Reference: forward kinematics of each IK solution (position to 1e-6 mm, rotation to 1e-9),
    // and continuity (consecutive points ≤ 60° apart in every joint: one branch).
    let s = load_example("sofm-6dof-normal.toml");
    let path = s.tool_path.as_ref().unwrap();
    let qs = path_configurations(s.scenario.chain(), path).unwrap();
    assert_eq!(qs.len(), 10);
    let r0 = path.orientation.unwrap();
    for (q, p) in qs.iter().zip(&path.points) {
        let pose = s.scenario.chain().pose(q);
        assert!((pose.translation.vector - p).norm() < 1e-6, "{:?}", pose.translation.vector - p);
        assert!(pose.rotation.angle_to(&r0) < 1e-9);
    }
    // Point A is reached at θ̄ itself (the start).
    let home = &s.scenario.robot().home;
    assert!(qs[0].iter().zip(home).all(|(a, b)| (a - b).abs() < 1e-3), "{:?}", qs[0]);
    for w in qs.windows(2) {
        assert!(w[0].iter().zip(&w[1]).all(|(a, b)| (a - b).abs() < 60f64.to_radians()), "{w:?}");
    }
}

#[test]
fn unreachable_path_point_is_named() {
    let dir = tempdir();
    let f = dir.join("far.toml");
    std::fs::write(
        &f,
        format!(
            "include = \"{}\"\n[path]\npoints = [[350, 100, 645], [5000, 0, 0]]\n",
            example("sofm-6dof-normal.toml").display()
        ),
    )
    .unwrap();
    let s = Study::load(&f).unwrap();
    let e = path_configurations(s.scenario.chain(), s.tool_path.as_ref().unwrap()).unwrap_err().to_string();
    assert!(e.contains("path point 2 of 2") && e.contains("5000"), "{e}");
}

fn tempdir() -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("kinrel-path-test-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}
