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

// Reproducer of the silent path (issue: `path --method sofm,form` ran for minutes on long
// curves without a word): a FORM and SOFM path analysis reports `(points done, points)` after
// every point, in order, and a set cancellation flag stops it before the first point with
// `Error::Cancelled` naming the path. Reference: the 10 points of the study's Eq. 27 path.
#[test]
fn path_reports_progress_per_point_and_can_be_cancelled() {
    use kinrel::analysis::reliability::{Method, analyze_path};
    use kinrel::reliability::context::RunContext;
    let s = load_example("sofm-6dof-normal.toml");
    let path = s.tool_path.as_ref().unwrap();
    let calls = std::sync::Mutex::new(Vec::new());
    let progress = |d: u64, t: u64| calls.lock().unwrap().push((d, t));
    let methods = [Method::Form, Method::Sofm];
    let r =
        analyze_path(&s.scenario, path, &methods, &s.settings, &RunContext::new().with_progress(&progress)).unwrap();
    assert_eq!(r.points.len(), 10);
    let want: Vec<(u64, u64)> = (1..=10).map(|i| (i, 10)).collect();
    assert_eq!(*calls.lock().unwrap(), want);
    // Nothing a path report prints is lost: each point keeps FORM's β and SOFM's moments,
    // without the SOFM density curve that only a pose's figure draws.
    assert!(r.points.iter().all(|p| p.results[0].beta.is_some() && p.results[1].moments.is_some()));
    assert!(r.points.iter().all(|p| p.results.iter().all(|m| m.error_density.is_none())));
    let stop = std::sync::atomic::AtomicBool::new(true);
    let e = analyze_path(&s.scenario, path, &methods, &s.settings, &RunContext::new().with_cancel(&stop)).unwrap_err();
    assert!(matches!(&e, kinrel::Error::Cancelled { what } if what == "path"), "{e}");
}
