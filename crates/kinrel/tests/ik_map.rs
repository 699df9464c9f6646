//! The inverse kinematics behind the crisp error map of the fuzzy paper's 3R arm (Lara-Molina &
//! Dumur 2021, Table I; Fig. 6: the xz plane, 5 mm grid), checked against independent references:
//!
//! - a closed-form inverse kinematics of the arm (base yaw, then a planar two-link arm with a
//!   0.01 m offset along the joint axes), which gives every solution within the limits;
//! - the map values the 16-start solver gave before the unreachability proof and the duplicate
//!   stop were added (commit b36c93d), at a row and three columns of the grid;
//! - brute-force sampling of the joint box, for the distance bound of the unreachability proof.

mod common;

use std::f64::consts::{FRAC_PI_2, PI, TAU};

use kinrel::Error;
use kinrel::analysis::reliability::resolve;
use kinrel::analysis::scenario::Target;
use kinrel::analysis::workspace::{Grid, Metric, Plane, metrics_at};
use kinrel::mechanism::Chain;
use kinrel::mechanism::ik::{self, PROOF_GIVE_UP, PROOF_MARGIN, unreachable_bound};
use nalgebra::Vector3;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

use common::load_example;

/// The grid of the study's `[[map]] fig6-error`.
fn fig6_grid() -> Grid {
    Grid::new(Plane::Xz, 0.0, &[-0.27, 0.27], 0.005, false).unwrap()
}

fn wrap(a: f64) -> f64 {
    let r = a.rem_euclid(TAU);
    if r > PI { r - TAU } else { r }
}

/// Every solution of the 3R arm within its limits, by closed form. In the arm's frames (modified
/// DH, Table I) the tool point is `Rz(q1) · (u_x, d3, −u_y)` with `(u_x, u_y) = R(q2) · (a2 − l sin q3,
/// l cos q3)`, a2 = 0.15, d3 = 0.01, l = 0.10 m: so `u_x = ±√(x² + y² − d3²)`, `u_y = −z`,
/// `sin q3 = (a2² + l² − |u|²) / (2 a2 l)` (q3 ∈ [−90°, 90°] leaves one root), then q2 and q1 from
/// the angles of `u` and of `(x, y)`. `slack` widens the limits and the domain of asin, so that a
/// target reached exactly at a limit (round-off either way) counts. The caller checks each solution
/// by forward kinematics.
fn closed_form(chain: &Chain, p: &Vector3<f64>, slack: f64) -> Vec<[f64; 3]> {
    let (a2, d3, l) = (0.15, 0.01, 0.10);
    let rho2 = p.x * p.x + p.y * p.y - d3 * d3;
    if rho2 < -slack {
        return Vec::new();
    }
    let rho = rho2.max(0.0).sqrt();
    let mut out: Vec<[f64; 3]> = Vec::new();
    for ux in [rho, -rho] {
        let uy = -p.z;
        let s3 = (a2 * a2 + l * l - (ux * ux + uy * uy)) / (2.0 * a2 * l);
        if s3.abs() > 1.0 + slack {
            continue;
        }
        let q3 = s3.clamp(-1.0, 1.0).asin();
        let (px, py) = (a2 - l * q3.sin(), l * q3.cos());
        let q2 = wrap(uy.atan2(ux) - py.atan2(px));
        let q1 = wrap(p.y.atan2(p.x) - d3.atan2(ux));
        let q = [q1, q2, q3];
        let inside = chain.joints.iter().zip(q).all(|(j, v)| {
            let (lo, hi) = j.limits.unwrap();
            v >= lo - slack && v <= hi + slack
        });
        if inside && out.iter().all(|s| s.iter().zip(q).any(|(a, b)| (a - b).abs() > 1e-9)) {
            out.push(q);
        }
    }
    out
}

fn distance(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| (x - y).powi(2)).sum::<f64>().sqrt()
}

// Reference: the closed form above, checked by forward kinematics (to 1e-9 m). At every node of
// the 5 mm map grid: a node with a closed-form solution (limits and asin domain widened by 1e-9)
// is reachable for the solver, which returns the closed-form solution nearest home, to 2e-5 rad
// and no other one that close, and to 1e-10 rad where q3 is more than 1e-3 rad from its limits
// ±90° (seen: 8e-15; at the nodes where the arm is folded or stretched against the elbow limit the position is quadratic in q3, so the position
// tolerance 1e-10 × reach fixes q only to about √(1e-10 × reach / (a2 l / r)) ≈ 1e-5); a node
// without one, even with a 1e-6 slack, is
// Unreachable. Nodes between the two slacks would be undecided: the test requires there are
// none. The unreachability proof alone must refuse none of the reachable nodes and (this is what
// makes the map fast) at least 95% of the unreachable ones inside the reach sphere.
#[test]
fn map_grid_matches_the_closed_form() {
    let study = load_example("fuzzy-3r.toml");
    let chain = study.scenario.chain();
    let home = &study.scenario.robot().home;
    let grid = fig6_grid();
    let (mut reachable, mut unreachable_in_sphere, mut proven) = (0, 0, 0);
    for k in 0..grid.len() {
        let p = grid.position(k);
        let strict = closed_form(chain, &p, 1e-9);
        for q in &strict {
            let reached = chain.pose(q).translation.vector;
            assert!((reached - p).norm() < 1e-9, "closed form misses {p:?} by {:e}", (reached - p).norm());
        }
        let pose = resolve(&study.scenario, &Target::Position(p));
        let in_sphere = p.norm() <= chain.reach();
        let bound = in_sphere.then(|| unreachable_bound(chain, &p, ik::PROOF_BOXES)).flatten();
        if strict.is_empty() {
            assert!(closed_form(chain, &p, 1e-6).is_empty(), "node {p:?} is undecided by the closed form");
            assert!(matches!(pose, Err(Error::Unreachable { .. })), "node {p:?}: {:?}", pose.map(|x| x.q));
            if in_sphere {
                unreachable_in_sphere += 1;
                proven += usize::from(bound.is_some());
            }
        } else {
            reachable += 1;
            assert!(bound.is_none(), "reachable node {p:?} refused by the proof");
            let q = pose.unwrap_or_else(|e| panic!("node {p:?} is reachable by closed form: {e}")).q.unwrap();
            let nearest = strict.iter().min_by(|a, b| distance(*a, home).total_cmp(&distance(*b, home))).unwrap();
            assert!(distance(&q, nearest) < 2e-5, "node {p:?}: solver {q:?}, closed form nearest home {nearest:?}");
            let off = strict.iter().filter(|s| distance(&q, *s) < 2e-5).count();
            assert_eq!(off, 1, "node {p:?}: {strict:?} do not tell the solver's branch apart");
            if (nearest[2].abs() - FRAC_PI_2).abs() > 1e-3 {
                assert!(distance(&q, nearest) < 1e-10, "regular node {p:?}: solver {q:?}, closed form {nearest:?}");
            }
        }
    }
    // the count the 16-start solver gave (docs/performance.md)
    assert_eq!(reachable, 2808);
    assert!(proven * 100 >= 95 * unreachable_in_sphere, "{proven} of {unreachable_in_sphere} proven");
}

// Reference: the map values of the 16-start solver before the unreachability proof and the
// duplicate stop (commit b36c93d, `kinrel map examples/fuzzy-3r.toml --metric error --plane xz
// --range -0.27,0.27 --step 0.005`), printed with 17 significant digits: the row z = 0.05 m and
// the columns x = −0.01, 0.01, 0.2 m, which hold the nodes reached only exactly at a joint limit
// and a singularity (x = ±0.01). Every reachable node there must give e_t (m) and e_r (deg) to a
// relative 1e-12, and every other node of the strip must stay out of reach.
#[test]
fn map_strip_equals_the_values_before() {
    let study = load_example("fuzzy-3r.toml");
    let settings = study.settings.clone();
    let grid = fig6_grid();
    let golden: Vec<[f64; 4]> = GOLDEN
        .lines()
        .map(|l| {
            let v: Vec<f64> = l.trim().split(',').map(|x| x.parse().unwrap()).collect();
            [v[0], v[1], v[2], v[3]]
        })
        .collect();
    assert_eq!(golden.len(), 111);
    let mut seen = 0;
    for k in 0..grid.len() {
        let c = grid.coordinates(k);
        let (x, z) = (c[0], c[1]);
        if !(z == 0.05 || x == -0.01 || x == 0.01 || x == 0.2) {
            continue;
        }
        let values = metrics_at(&study.scenario, k, &grid.position(k), &[Metric::Error], &settings).unwrap();
        match golden.iter().find(|g| g[0] == x && g[1] == z) {
            Some(g) => {
                let v = values.unwrap_or_else(|| panic!("node ({x}, {z}) became unreachable"));
                for (got, want) in v.iter().zip(&g[2..]) {
                    assert!((got - want).abs() <= 1e-12 * want.abs(), "node ({x}, {z}): {got:e} vs {want:e}");
                }
                seen += 1;
            }
            None => assert!(values.is_none(), "node ({x}, {z}) became reachable"),
        }
    }
    assert_eq!(seen, golden.len());
}

// Reference: forward kinematics. A target moved by ε from a reachable position (random
// configurations within the limits, random directions) is at most ε from the workspace, so a
// proof must not claim more: a gap ≤ ε, and no proof at all for ε = 0. Checked on the 3R arm and
// the SOFM paper's 6-joint arm, with a large box budget so that the search goes deep; ε ranges
// from below the give-up distance to twice the reach.
#[test]
fn proof_gap_never_exceeds_the_distance_to_a_reachable_point() {
    for file in ["fuzzy-3r.toml", "sofm-6dof-normal.toml"] {
        let chain = load_example(file).scenario.chain().clone();
        let reach = chain.reach();
        let mut rng = ChaCha8Rng::seed_from_u64(17);
        let mut proofs = 0;
        for i in 0..400 {
            let q: Vec<f64> = chain
                .joints
                .iter()
                .map(|j| {
                    let (lo, hi) = j.limits.unwrap_or((-PI, PI));
                    lo + rng.random::<f64>() * (hi - lo)
                })
                .collect();
            let p = chain.pose(&q).translation.vector;
            let dir = Vector3::new(rng.random::<f64>() - 0.5, rng.random::<f64>() - 0.5, rng.random::<f64>() - 0.5)
                .normalize();
            let eps = [0.0, 0.1 * PROOF_GIVE_UP, PROOF_GIVE_UP, 0.2, 2.0][i % 5] * reach;
            if let Some(gap) = unreachable_bound(&chain, &(p + eps * dir), 20_000) {
                proofs += 1;
                assert!(gap <= eps && gap > PROOF_MARGIN * reach, "{file}: gap {gap:e} for ε = {eps:e}");
            }
        }
        // the farthest targets (2 × reach off a reachable point) are mostly out of reach
        assert!(proofs > 0, "{file}: no proof at all");
    }
}

// Reference: brute force. Targets the proof refuses must lie farther than the proven gap from
// every end-effector position of a 61³ grid over the joint box of the 3R arm (the grid's
// minimum distance bounds the true one from above, so a gap beyond it is wrong); and the proof
// refuses the paper-plane point [−0.2, 0, 0] m behind the arm (inside the reach sphere, outside
// the joint limits) with the same Unreachable error as the search, naming the joint limits.
#[test]
fn proof_gap_is_below_the_sampled_distance() {
    let chain = load_example("fuzzy-3r.toml").scenario.chain().clone();
    let n = 61;
    let lims: Vec<(f64, f64)> = chain.joints.iter().map(|j| j.limits.unwrap()).collect();
    let at = |i: usize, (lo, hi): (f64, f64)| lo + (hi - lo) * i as f64 / (n - 1) as f64;
    let mut points = Vec::with_capacity(n * n * n);
    for a in 0..n {
        for b in 0..n {
            for c in 0..n {
                let q = [at(a, lims[0]), at(b, lims[1]), at(c, lims[2])];
                points.push(chain.pose(&q).translation.vector);
            }
        }
    }
    let targets = [[-0.2, 0.0, 0.0], [-0.1, 0.0, 0.15], [0.0, 0.0, 0.02], [-0.15, 0.0, -0.15], [0.03, 0.0, -0.03]];
    for t in targets {
        let t = Vector3::from(t);
        let gap = unreachable_bound(&chain, &t, ik::PROOF_BOXES).unwrap_or_else(|| panic!("{t:?} not proven"));
        let sampled = points.iter().map(|p| (p - t).norm()).fold(f64::INFINITY, f64::min);
        assert!(gap <= sampled, "{t:?}: gap {gap} above the sampled distance {sampled}");
    }
    let err = ik::solve(&chain, &ik::IkTarget::at([-0.2, 0.0, 0.0]), &ik::IkOptions::default()).unwrap_err();
    match &err {
        Error::Unreachable { message, .. } => assert!(message.contains("joint limits"), "{message}"),
        e => panic!("expected Unreachable, got {e}"),
    }
    // a chain with a prismatic joint without limits is never proven
    let mut free = chain.clone();
    free.joints[2].kind = kinrel::mechanism::JointKind::Prismatic;
    free.joints[2].limits = None;
    assert!(unreachable_bound(&free, &Vector3::new(5.0, 0.0, 0.0), 1000).is_none());
}

const GOLDEN: &str = "\
    0.2,-0.15,0.00024825123766496177,0.13354266921723926\n\
    0.2,-0.145,0.0002581259558101518,0.14063771832156893\n\
    0.2,-0.14,0.00026126990438740856,0.14375764525714724\n\
    0.2,-0.135,0.0002626188369384214,0.14586502075277485\n\
    0.2,-0.13,0.000262977477152607,0.1474233935009697\n\
    0.2,-0.125,0.0002626814239867944,0.14861901907244535\n\
    0.2,-0.12,0.0002619135851609108,0.1495494323105681\n\
    0.2,-0.115,0.00026078910595510503,0.15027342515329772\n\
    0.2,-0.11,0.0002593874825672974,0.15082972618149243\n\
    0.2,-0.105,0.0002577672698177234,0.15124546195130903\n\
    0.2,-0.1,0.0002559737200722333,0.1515405058960767\n\
    0.2,-0.095,0.0002540431235204744,0.15172992513642347\n\
    0.2,-0.09,0.00025200544674280353,0.151825454607295\n\
    0.2,-0.085,0.00024988602386895976,0.15183643431503444\n\
    0.2,-0.08,0.00024770668768528626,0.1517704318830893\n\
    0.2,-0.075,0.0002454865532896332,0.15163367139129158\n\
    0.2,-0.07,0.00024324257750033972,0.15143133806898815\n\
    0.2,-0.065,0.0002409899687394018,0.1511678006561606\n\
    0.2,-0.06,0.00023874249448642716,0.15084677752713935\n\
    0.2,-0.055,0.00023651271698643737,0.15047146338361048\n\
    0.2,-0.05,0.0002343121777772688,0.15004462763242055\n\
    0.2,-0.045,0.00023215154515897484,0.14956869196325331\n\
    0.2,-0.04,0.0002300407345009528,0.14904579229829532\n\
    0.2,-0.035,0.00022798900843393134,0.1484778287228236\n\
    0.2,-0.03,0.0002260050620064099,0.1478665059397356\n\
    0.2,-0.025,0.00022409709649660452,0.14721336605065022\n\
    0.2,-0.02,0.00022227288457421737,0.14651981494429023\n\
    0.2,-0.015,0.00022053982878350714,0.1457871432010281\n\
    0.2,-0.01,0.00021890501479510493,0.1450165421559875\n\
    0.2,-0.005,0.00021737526050043122,0.14420911557176166\n\
    0.2,0,0.00021595716176799488,0.1433658872345523\n\
    0.2,0.005,0.00021465713552447455,0.14248780468890712\n\
    0.2,0.01,0.00021348146075120353,0.14157573925425168\n\
    0.2,0.015,0.00021243631798865888,0.14063048241112017\n\
    0.2,0.02,0.00021152782801086434,0.13965273859753097\n\
    0.2,0.025,0.00021076209046368404,0.13864311440787475\n\
    0.2,0.03,0.00021014522345381864,0.13760210412939775\n\
    0.2,0.035,0.000209683405330342,0.13653007147556367\n\
    0.2,0.04,0.00020938292022429998,0.13542722727052908\n\
    0.2,0.045,0.00020925020931827348,0.13429360269143062\n\
    -0.01,0.05,0.00013057045183508144,0.11456439237389603\n\
    0.01,0.05,0.0001305704553178902,0.11456439998012138\n\
    0.015,0.05,0.0001320658776777195,0.11686013973878077\n\
    0.02,0.05,0.0001331507665947976,0.11808254737049473\n\
    0.025,0.05,0.00013429440687975452,0.11917098746660681\n\
    0.03,0.05,0.00013552691930496894,0.12019323618013569\n\
    0.035,0.05,0.0001368548537793397,0.1211709193893389\n\
    0.04,0.05,0.00013827820338121137,0.12211317209410864\n\
    0.045,0.05,0.00013979436201575512,0.1230243828147158\n\
    0.05,0.05,0.00014139947361698464,0.12390676433220749\n\
    0.055,0.05,0.0001430890096889741,0.12476139777514268\n\
    0.06,0.05,0.00014485806142129534,0.12558871611382894\n\
    0.065,0.05,0.00014670150854614536,0.12638874957373983\n\
    0.07,0.05,0.00014861412810324387,0.12716125862195218\n\
    0.075,0.05,0.00015059067073610246,0.1279058092935377\n\
    0.08,0.05,0.0001526259178038248,0.12862181685814705\n\
    0.085,0.05,0.0001547147262736577,0.12930857102160487\n\
    0.09,0.05,0.00015685206537720533,0.1299652497147927\n\
    0.095,0.05,0.00015903304752774115,0.13059092538418235\n\
    0.1,0.05,0.0001612529552252582,0.13118456600292763\n\
    0.105,0.05,0.0001635072652659947,0.13174503205412755\n\
    0.11,0.05,0.00016579167135659929,0.13227107015215656\n\
    0.115,0.05,0.00016810210612842796,0.13276130358611496\n\
    0.12,0.05,0.0001704347635154951,0.13321421979492828\n\
    0.125,0.05,0.00017278612248328642,0.1336281545599733\n\
    0.13,0.05,0.00017515297317082938,0.1340012724915805\n\
    0.135,0.05,0.0001775324466397925,0.13433154316227397\n\
    0.14,0.05,0.0001799220496244622,0.13461671197593306\n\
    0.145,0.05,0.0001823197059665042,0.1348542645284994\n\
    0.15,0.05,0.00018472380683149227,0.13504138277379663\n\
    0.155,0.05,0.0001871332723906361,0.13517489070276478\n\
    0.16,0.05,0.00018954762848809596,0.13525118639429737\n\
    0.165,0.05,0.0001919671030218788,0.13526615607464113\n\
    0.17,0.05,0.00019439274853557702,0.13521506402892233\n\
    0.175,0.05,0.00019682660016049624,0.13509240951344087\n\
    0.18,0.05,0.00019927188208490788,0.1348917376652789\n\
    0.185,0.05,0.00020173328206236432,0.13460538482830758\n\
    0.19,0.05,0.00020421732372429664,0.13422412796241084\n\
    0.195,0.05,0.00020673288366232381,0.13373668958137802\n\
    0.2,0.05,0.00020929193033227897,0.13312901746780315\n\
    0.205,0.05,0.00021191061712137716,0.13238319865088427\n\
    0.21,0.05,0.00021461096970791095,0.13147574947291926\n\
    0.215,0.05,0.00021742363369921355,0.13037477462796324\n\
    0.22,0.05,0.00022039266657835065,0.1290349115647827\n\
    0.225,0.05,0.00022358469426126141,0.12738747537045653\n\
    0.23,0.05,0.0002271087991337712,0.12531862914059738\n\
    0.235,0.05,0.00023116904868592967,0.12261059968077763\n\
    0.24,0.05,0.00023626179160778776,0.1187164847562276\n\
    0.245,0.05,0.00024584946005257966,0.10962316233954172\n\
    0.2,0.055,0.0002095150283775185,0.13193304214614696\n\
    0.2,0.06,0.00020992682221396625,0.1307049531174443\n\
    0.2,0.065,0.00021053511116084242,0.12944367852349556\n\
    0.2,0.07,0.00021134830962431285,0.1281477323221485\n\
    0.2,0.075,0.0002123756187033029,0.12681513257040744\n\
    0.2,0.08,0.00021362724806884032,0.12544329816215247\n\
    0.2,0.085,0.0002151147070515475,0.12402891546895177\n\
    0.2,0.09,0.0002168511929429312,0.12256776194230885\n\
    0.2,0.095,0.00021885211930021523,0.12105446659534705\n\
    0.2,0.1,0.00022113585199484353,0.1194821752319668\n\
    0.2,0.105,0.00022372476459729877,0.11784206707498811\n\
    0.2,0.11,0.00022664680556600444,0.11612263019201934\n\
    0.2,0.115,0.00022993792776313676,0.11430852608792873\n\
    0.2,0.12,0.00023364606246662446,0.11237871142944236\n\
    0.2,0.125,0.00023783808094750712,0.11030311033054456\n\
    0.2,0.13,0.00024261314717336286,0.1080361603149963\n\
    0.2,0.135,0.00024813178303009927,0.10550260916970786\n\
    0.2,0.14,0.0002546925377820051,0.10255963461299612\n\
    0.2,0.145,0.00026301697292870535,0.09885438061612739\n\
    0.2,0.15,0.00027753759434446314,0.09215234824956099\n\
    -0.01,0.25,0.0002794008482460055,0.05590169943749476\n\
    0.01,0.25,0.00027940084824600546,0.05590169943749476\n\
";

// Reproducer: a Cartesian PPP robot without link offsets or limits has `Chain::reach()` ≈ 0, so
// the position tolerance (1e-10 × reach) was 0 and a target such as [30, 20, 10] mm was refused
// with a residual of 3.6e-15 mm. Reference: the closed form — the three joint values are the
// target's coordinates along the joints' axes (z, y, x here), to 1e-12 mm.
#[test]
fn a_cartesian_robot_without_offsets_reaches_its_targets() {
    let text = "[robot]\ndh = \"standard\"\nlength_unit = \"mm\"\nangle_unit = \"deg\"\njoints = [\n\
        { kind = \"prismatic\", alpha = -90, a = 0, d = 0, theta = 0 },\n\
        { kind = \"prismatic\", alpha = 90,  a = 0, d = 0, theta = 90 },\n\
        { kind = \"prismatic\", alpha = 0,   a = 0, d = 0, theta = 0 },\n]\n";
    let study = kinrel::study::Study::from_toml(text, std::path::Path::new("ppp.toml")).unwrap();
    let chain = study.scenario.chain();
    for p in [[30.0, 20.0, 10.0], [-400.0, 5.0, 1e-3], [0.0, 0.0, 0.0]] {
        let target = Vector3::from(p);
        let sols = kinrel::mechanism::ik::solve(
            chain,
            &kinrel::mechanism::ik::IkTarget::position(target),
            &kinrel::mechanism::ik::IkOptions::default(),
        )
        .unwrap();
        let reached = chain.pose(&sols[0].q).translation.vector;
        assert!((reached - target).norm() < 1e-12, "{p:?}: {reached:?}");
    }
}
