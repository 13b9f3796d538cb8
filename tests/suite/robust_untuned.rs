//! `arai-tachi-robust` on arms it was not tuned on (issue 38): the cases that broke it (the
//! ICube tutorial's placeholder inertias, the reference arm made faster against its control
//! period, a light CAD-style arm with products of inertia), its invariance under a change of
//! time scale, and a generator of arms far wider than the family its sizes were first measured
//! on. Every arm here is one of our own, written by the test (the ICube file is read from
//! `../shared/real-arms/` where it is present).

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use crate::common::{repo, Rng};
use pathtrack::bench::run_scenario;
use pathtrack::scenario::Scenario;
use pathtrack::sim::{Metrics, Status};

/// The two controllers the issue compares, at the gains a new user would write.
fn controllers(omega: f64) -> String {
    format!(
        "[controller.arai-tachi]\nomega = {omega}\nks = 20.0\n\n[controller.arai-tachi-robust]\nomega = {omega}\nks = 20.0\n"
    )
}

/// A one-lap circle scenario on `urdf`.
#[allow(clippy::too_many_arguments)]
fn circle(
    urdf: &Path,
    robot: &str,
    (center, radius): ([f64; 2], f64),
    margin: f64,
    friction: &str,
    period: f64,
    omega: f64,
    max_time: f64,
) -> Scenario {
    let text = format!(
        "name = \"untuned\"\n[robot]\nurdf = \"{}\"\n{robot}\n[path]\ntype = \"circle\"\ncenter = [{}, {}]\nradius = {radius}\nstart_angle = 0.0\ndirection = \"ccw\"\nlaps = 1\n[plan]\ntorque_margin = {margin}\nvelocity_limits = false\n[plant]\nfriction = \"{friction}\"\n[sim]\ncontrol_period = {period}\nmax_time = {max_time}\n{}",
        urdf.display(),
        center[0],
        center[1],
        controllers(omega)
    );
    Scenario::from_str(&text, Path::new("untuned.toml"), Path::new("."), &[])
        .unwrap_or_else(|e| panic!("{e}\n{text}"))
}

/// (paper's method, robust) of a run.
fn pair(s: &Scenario) -> (Metrics, Metrics) {
    try_pair(s).unwrap_or_else(|e| panic!("{e}"))
}

/// (paper's method, robust) of a run, or why it did not run (a plan refused, say).
fn try_pair(s: &Scenario) -> Result<(Metrics, Metrics), String> {
    let r = run_scenario(s).map_err(|e| e.to_string())?;
    let get = |k: &str| r.runs.iter().find(|m| m.controller == k).unwrap().clone();
    Ok((get("arai-tachi"), get("arai-tachi-robust")))
}

fn mm(m: &Metrics) -> f64 {
    m.max_normal_error_m * 1e3
}

/// Completion time over the plan's duration (NaN where not completed).
fn time_ratio(m: &Metrics) -> f64 {
    m.completion_time_s
        .map_or(f64::NAN, |t| t / m.plan_duration_s)
}

/// The reference SCARA with its efforts ×k and its joint friction scaled with them (Coulomb
/// ×k, viscous ×√k: the same arm on a time scale 1/√k).
fn reference_scaled(dir: &Path, k: f64) -> PathBuf {
    let text = std::fs::read_to_string(repo("models/scara.urdf")).unwrap();
    let r = k.sqrt();
    let text = text
        .replace("effort=\"2.0\"", &format!("effort=\"{}\"", 2.0 * k))
        .replace("effort=\"1.0\"", &format!("effort=\"{}\"", k))
        .replace(
            "damping=\"0.4\" friction=\"0.2\"",
            &format!("damping=\"{}\" friction=\"{}\"", 0.4 * r, 0.2 * k),
        )
        .replace(
            "damping=\"0.2\" friction=\"0.1\"",
            &format!("damping=\"{}\" friction=\"{}\"", 0.2 * r, 0.1 * k),
        );
    let file = dir.join(format!("scara_x{k}.urdf"));
    std::fs::write(&file, text).unwrap();
    file
}

const REFERENCE: &str = "ik_seed = [0.0, 1.5]";
const REFERENCE_CIRCLE: ([f64; 2], f64) = ([0.0, 0.4], 0.1);

#[test]
fn the_robust_controller_is_invariant_under_a_change_of_time_scale() {
    // Efforts ×4, gains ×2, control period ×1/2: the same arm on half the time scale. The
    // paper's method gives the same figures to three digits; so must the bench's own.
    let dir = tempfile::tempdir().unwrap();
    let base = circle(
        &reference_scaled(dir.path(), 1.0),
        REFERENCE,
        REFERENCE_CIRCLE,
        1.0,
        "urdf",
        1e-3,
        60.0,
        4.0,
    );
    let fast = circle(
        &reference_scaled(dir.path(), 4.0),
        REFERENCE,
        REFERENCE_CIRCLE,
        1.0,
        "urdf",
        5e-4,
        120.0,
        2.0,
    );
    let (p0, r0) = pair(&base);
    let (p1, r1) = pair(&fast);
    println!(
        "paper's method {:.4} / {:.4} mm, robust {:.4} / {:.4} mm; time ratio {:.4} / {:.4}",
        mm(&p0),
        mm(&p1),
        mm(&r0),
        mm(&r1),
        time_ratio(&r0),
        time_ratio(&r1)
    );
    for (what, a, b, timed) in [
        ("paper's method", &p0, &p1, false),
        ("arai-tachi-robust", &r0, &r1, true),
    ] {
        assert_eq!(a.status, Status::Completed, "{what}");
        assert_eq!(b.status, Status::Completed, "{what}");
        let rel = (mm(a) - mm(b)).abs() / mm(a);
        assert!(
            rel <= 5e-3,
            "{what}: {:.5} mm against {:.5} mm on the faster arm ({rel:.2e} apart)",
            mm(a),
            mm(b)
        );
        // (The paper's method's terminal regulator has a bandwidth of its own, not scaled
        // with ω: its arrival differs.)
        let (ta, tb) = (time_ratio(a), time_ratio(b));
        assert!(
            !timed || (ta - tb).abs() <= 2e-3 * ta,
            "{what}: time ratio {ta:.5} against {tb:.5}"
        );
    }
}

#[test]
fn on_a_plan_fast_against_its_control_period_the_robust_controller_is_never_worse() {
    // The reference arm ×4, ×25, ×100 at the 1 ms period, ω ×√k, friction scaled with it,
    // planned at the full limits. Before issue 38, ×25: paper's 2.28 mm, robust 3.40 mm.
    let dir = tempfile::tempdir().unwrap();
    for k in [4.0, 25.0, 100.0] {
        let s = circle(
            &reference_scaled(dir.path(), k),
            REFERENCE,
            REFERENCE_CIRCLE,
            1.0,
            "urdf",
            1e-3,
            60.0 * f64::sqrt(k),
            4.0,
        );
        let (p, r) = pair(&s);
        println!(
            "×{k}: paper's method {:.4} mm ({:?}), arai-tachi-robust {:.4} mm ({:?}, time ratio {:.3})",
            mm(&p),
            p.status,
            mm(&r),
            r.status,
            time_ratio(&r)
        );
        assert_eq!(r.status, Status::Completed, "×{k}");
        assert!(
            mm(&r) <= mm(&p),
            "×{k}: {:.4} mm against the paper's {:.4} mm",
            mm(&r),
            mm(&p)
        );
    }
}

#[test]
fn on_the_icube_tutorial_arm_the_robust_controller_stays_on_the_circle() {
    let p = repo("../shared/real-arms/icube_scara_tutorial/scara.urdf");
    if !p.is_file() {
        println!("skipped: {} is not here", p.display());
        return;
    }
    // Placeholder inertias (I = 0.5 kg·m² ≫ m l²), efforts 1000: a 0.12 s lap. Before issue
    // 38 the robust controller left the circle by 79.97 mm (the paper's method 0.44 mm).
    let s = circle(
        &p,
        "tip = \"tool0\"\nik_seed = [0.0, 1.0]\nlocked_joints = { joint3 = 0.1 }",
        ([0.62, 0.1], 0.05),
        0.9,
        "none",
        1e-3,
        60.0,
        2.0,
    );
    let (p, r) = pair(&s);
    println!(
        "ICube: paper's method {:.4} mm, arai-tachi-robust {:.4} mm (time ratio {:.3})",
        mm(&p),
        mm(&r),
        time_ratio(&r)
    );
    assert_eq!(r.status, Status::Completed);
    assert!(
        mm(&r) <= mm(&p),
        "{:.4} mm against {:.4} mm",
        mm(&r),
        mm(&p)
    );
}

#[test]
fn on_a_light_cad_style_arm_the_robust_controller_stays_on_the_circle() {
    // An arm of our own with the features of a CAD SCARA exported from Onshape: light links
    // (0.35 and 0.22 kg) with products of inertia, joint 2's frame written upside down, a
    // quill and a wrist locked, efforts 10 N·m, planned at a margin of 0.5. Before issue 38
    // (on the exported file itself) the robust controller left the circle by 18.7 mm, the
    // paper's method 0.18 mm.
    let dir = tempfile::tempdir().unwrap();
    let d = Drawn {
        family: "cad",
        lengths: [0.25, 0.2],
        bodies: [
            (
                0.35,
                0.45,
                [2.1e-4, -3.0e-5, 1.2e-5, 1.9e-3, 4.0e-6, 1.95e-3],
            ),
            (
                0.22,
                0.4,
                [9.0e-5, 2.2e-5, -8.0e-6, 7.6e-4, -3.0e-6, 8.0e-4],
            ),
        ],
        efforts: [10.0, 10.0],
        friction: [(0.01, 0.02), (0.01, 0.02)],
        flipped: [false, true],
        wrist: true,
        elbow: 1.5,
    };
    let file = dir.path().join("cad.urdf");
    std::fs::write(&file, urdf(&d, [10.0, 10.0])).unwrap();
    let s = circle(
        &file,
        "tip = \"tool0\"\nik_seed = [0.5, 1.5]\nlocked_joints = { joint3 = 0.05, joint4 = 0.3 }",
        ([0.2, 0.25], 0.05),
        0.5,
        "urdf",
        1e-3,
        60.0,
        3.0,
    );
    let (p, r) = pair(&s);
    println!(
        "CAD-style: plan {:.4} s, paper's method {:.4} mm, arai-tachi-robust {:.4} mm (time ratio {:.3})",
        p.plan_duration_s,
        mm(&p),
        mm(&r),
        time_ratio(&r)
    );
    assert_eq!(p.status, Status::Completed, "{}", p.reason);
    assert_eq!(r.status, Status::Completed, "{}", r.reason);
    assert!(
        mm(&r) <= mm(&p),
        "{:.4} mm against {:.4} mm",
        mm(&r),
        mm(&p)
    );
}

/// An arm of the generator: link lengths, bodies, efforts, friction, frames.
#[derive(Debug, Clone)]
struct Drawn {
    family: &'static str,
    lengths: [f64; 2],
    /// Per link: mass, centre of mass along the link (fraction), inertia about the centre of
    /// mass (xx, xy, xz, yy, yz, zz).
    bodies: [(f64, f64, [f64; 6]); 2],
    efforts: [f64; 2],
    /// Per joint: viscous coefficient and Coulomb level, as fractions (see `urdf`).
    friction: [(f64, f64); 2],
    /// Joint frames flipped (rpy π about x, axis −z: the same joint, written upside down).
    flipped: [bool; 2],
    /// A locked quill and wrist after the arm (R R P R, as the CAD exports are).
    wrist: bool,
    elbow: f64,
}

/// A random rotation (unit quaternion from four normal-ish draws) applied to principal
/// moments: an inertia with products of inertia.
fn rotated_inertia(rng: &mut Rng, principal: [f64; 3]) -> [f64; 6] {
    let q: Vec<f64> = (0..4).map(|_| rng.uniform(-1.0, 1.0)).collect();
    let n = q.iter().map(|v| v * v).sum::<f64>().sqrt().max(1e-9);
    let (w, x, y, z) = (q[0] / n, q[1] / n, q[2] / n, q[3] / n);
    let r = [
        [
            1.0 - 2.0 * (y * y + z * z),
            2.0 * (x * y - w * z),
            2.0 * (x * z + w * y),
        ],
        [
            2.0 * (x * y + w * z),
            1.0 - 2.0 * (x * x + z * z),
            2.0 * (y * z - w * x),
        ],
        [
            2.0 * (x * z - w * y),
            2.0 * (y * z + w * x),
            1.0 - 2.0 * (x * x + y * y),
        ],
    ];
    let i = |a: usize, b: usize| {
        (0..3)
            .map(|k| r[a][k] * principal[k] * r[b][k])
            .sum::<f64>()
    };
    [i(0, 0), i(0, 1), i(0, 2), i(1, 1), i(1, 2), i(2, 2)]
}

/// Principal moments that satisfy the triangle inequality, around `scale`.
fn principal(rng: &mut Rng, scale: f64) -> [f64; 3] {
    let a = scale * rng.uniform(0.3, 1.0);
    let b = scale * rng.uniform(0.3, 1.0);
    let c = (a + b) * rng.uniform(0.6, 0.98);
    [a, b, c]
}

fn draw(rng: &mut Rng, case: usize) -> Drawn {
    let family = ["placeholder", "cad", "rods", "mixed"][case % 4];
    let lengths = [rng.uniform(0.12, 0.6), rng.uniform(0.1, 0.5)];
    let mut bodies = [(0.0, 0.5, [0.0; 6]); 2];
    for (k, b) in bodies.iter_mut().enumerate() {
        let l = lengths[k];
        *b = match family {
            // I ≫ m l²: a placeholder inertia of 0.1–0.5 kg·m² about every axis.
            "placeholder" => {
                let i = rng.uniform(0.1, 0.5);
                (
                    rng.uniform(0.3, 2.0),
                    rng.uniform(0.0, 0.6),
                    [i, 0.0, 0.0, i, 0.0, i],
                )
            }
            // Light links with products of inertia.
            "cad" => {
                let m = rng.uniform(0.05, 0.6);
                let scale = m * l * l / 12.0 * rng.uniform(0.5, 2.0);
                let p = principal(rng, scale);
                (m, rng.uniform(0.2, 0.6), rotated_inertia(rng, p))
            }
            // Slender rods, as the reference arm.
            "rods" => {
                let m = rng.uniform(0.2, 3.0);
                let i = m * l * l / 12.0;
                (m, 0.5, [i / 40.0, 0.0, 0.0, i, 0.0, i])
            }
            _ => {
                let m = rng.uniform(0.05, 3.0);
                let scale = m * l * l * rng.uniform(0.02, 2.0);
                let p = principal(rng, scale);
                (m, rng.uniform(0.0, 0.7), rotated_inertia(rng, p))
            }
        };
    }
    // Efforts: joint 2 a fraction of joint 1 (scaled to the drawn plan duration, see
    // `sized`).
    let efforts = [1.0, rng.uniform(0.2, 0.8)];
    // Friction from none to sticking: Coulomb up to 30 % of the effort.
    let level = match case % 3 {
        0 => 0.0,
        1 => rng.uniform(0.0, 0.1),
        _ => rng.uniform(0.1, 0.3),
    };
    let friction = [
        (rng.uniform(0.0, 0.05), level * rng.uniform(0.5, 1.0)),
        (rng.uniform(0.0, 0.05), level * rng.uniform(0.5, 1.0)),
    ];
    Drawn {
        family,
        lengths,
        bodies,
        efforts,
        friction,
        flipped: [rng.uniform(0.0, 1.0) < 0.4, rng.uniform(0.0, 1.0) < 0.4],
        wrist: family == "cad" || rng.uniform(0.0, 1.0) < 0.25,
        elbow: if rng.uniform(0.0, 1.0) < 0.5 {
            1.5
        } else {
            -1.5
        },
    }
}

/// The drawn arm as a URDF. Viscous coefficients are `fraction × effort / peak speed` (the
/// fraction of the effort that the viscous torque takes at the joint's peak speed on the
/// plan), Coulomb levels `fraction × effort`.
fn urdf(d: &Drawn, peak: [f64; 2]) -> String {
    let mut s = String::from(
        "<?xml version=\"1.0\"?>\n<robot name=\"drawn\">\n  <link name=\"base_link\"/>\n",
    );
    let mut parent = "base_link".to_string();
    for k in 0..2 {
        let name = format!("link{}", k + 1);
        let offset = if k == 0 {
            [0.0, 0.0, 0.3]
        } else {
            [d.lengths[0], 0.0, 0.0]
        };
        // A flipped frame: rpy π about x turns the child's z down; the axis −z is then +z.
        // (The child's own geometry is written in its frame: y and z of the centre of mass
        // and the next joint's offset flip with it.)
        let flip = d.flipped[k];
        let (rpy, axis) = if flip {
            ("3.14159265358979 0 0", "0 0 -1")
        } else {
            ("0 0 0", "0 0 1")
        };
        let unflip = k > 0 && d.flipped[k - 1];
        let oz = if unflip { -offset[2] } else { offset[2] };
        let (m, c, i) = d.bodies[k];
        let fric = d.friction[k];
        let _ = writeln!(
            s,
            "  <joint name=\"joint{}\" type=\"revolute\">\n    <parent link=\"{parent}\"/>\n    <child link=\"{name}\"/>\n    <origin xyz=\"{} {} {oz}\" rpy=\"{rpy}\"/>\n    <axis xyz=\"{axis}\"/>\n    <limit lower=\"-6.2\" upper=\"6.2\" effort=\"{}\" velocity=\"100\"/>\n    <dynamics damping=\"{}\" friction=\"{}\"/>\n  </joint>",
            k + 1,
            offset[0],
            offset[1],
            d.efforts[k],
            fric.0 * d.efforts[k] / peak[k].max(1e-6),
            fric.1 * d.efforts[k],
        );
        let _ = writeln!(
            s,
            "  <link name=\"{name}\">\n    <inertial>\n      <origin xyz=\"{} 0 0\" rpy=\"0 0 0\"/>\n      <mass value=\"{m}\"/>\n      <inertia ixx=\"{}\" ixy=\"{}\" ixz=\"{}\" iyy=\"{}\" iyz=\"{}\" izz=\"{}\"/>\n    </inertial>\n  </link>",
            c * d.lengths[k],
            i[0],
            i[1],
            i[2],
            i[3],
            i[4],
            i[5]
        );
        parent = name;
    }
    // Down in the world: link 2's frame is upside down where one of the two joints is.
    let down = if d.flipped[0] ^ d.flipped[1] {
        1.0
    } else {
        -1.0
    };
    if d.wrist {
        // R R P R: a quill along the vertical and a wrist about it, both locked by the
        // scenario; light bodies.
        let _ = writeln!(
            s,
            "  <joint name=\"joint3\" type=\"prismatic\">\n    <parent link=\"link2\"/>\n    <child link=\"quill\"/>\n    <origin xyz=\"{} 0 0\" rpy=\"0 0 0\"/>\n    <axis xyz=\"0 0 {down}\"/>\n    <limit lower=\"0\" upper=\"0.15\" effort=\"50\" velocity=\"1\"/>\n  </joint>\n  <link name=\"quill\">\n    <inertial>\n      <origin xyz=\"0 0 0\" rpy=\"0 0 0\"/>\n      <mass value=\"0.05\"/>\n      <inertia ixx=\"2e-5\" ixy=\"1e-6\" ixz=\"0\" iyy=\"2e-5\" iyz=\"0\" izz=\"1e-5\"/>\n    </inertial>\n  </link>\n  <joint name=\"joint4\" type=\"revolute\">\n    <parent link=\"quill\"/>\n    <child link=\"wrist\"/>\n    <origin xyz=\"0 0 0\" rpy=\"0 0 0\"/>\n    <axis xyz=\"0 0 {down}\"/>\n    <limit lower=\"-3\" upper=\"3\" effort=\"5\" velocity=\"10\"/>\n  </joint>\n  <link name=\"wrist\">\n    <inertial>\n      <origin xyz=\"0 0 0\" rpy=\"0 0 0\"/>\n      <mass value=\"0.02\"/>\n      <inertia ixx=\"4e-6\" ixy=\"0\" ixz=\"0\" iyy=\"4e-6\" iyz=\"0\" izz=\"2e-6\"/>\n    </inertial>\n  </link>\n  <joint name=\"tool_joint\" type=\"fixed\">\n    <parent link=\"wrist\"/>\n    <child link=\"tool0\"/>\n    <origin xyz=\"0 0 0\" rpy=\"0 0 0\"/>\n  </joint>\n  <link name=\"tool0\"/>",
            d.lengths[1]
        );
    } else {
        let _ = writeln!(
            s,
            "  <joint name=\"tool_joint\" type=\"fixed\">\n    <parent link=\"link2\"/>\n    <child link=\"tool0\"/>\n    <origin xyz=\"{} 0 0\" rpy=\"0 0 0\"/>\n  </joint>\n  <link name=\"tool0\"/>",
            d.lengths[1]
        );
    }
    s.push_str("</robot>\n");
    s
}

/// A circle well inside the annulus the arm reaches, away from its singular rims.
fn circle_for(rng: &mut Rng, d: &Drawn) -> ([f64; 2], f64) {
    let (l1, l2) = (d.lengths[0], d.lengths[1]);
    let total = l1 + l2;
    let inner = (l1 - l2).abs() + 0.15 * total;
    let outer = 0.9 * total;
    let mid = 0.5 * (inner + outer);
    let radius = rng.uniform(0.3, 0.8) * 0.5 * (outer - inner);
    let a = rng.uniform(-std::f64::consts::PI, std::f64::consts::PI);
    ([mid * a.cos(), mid * a.sin()], radius)
}

/// The drawn arm with its efforts scaled so that its plan of `path` at the full limits takes
/// about `duration` (the plan's time goes as 1/√effort on an arm whose joints gravity does
/// not load), clamped to 0.5–1000 N·m; written to `file`, with the robot keys.
fn sized(
    d: &mut Drawn,
    file: &Path,
    robot: &str,
    path: ([f64; 2], f64),
    duration: f64,
) -> Result<(), String> {
    let before = d.efforts[0];
    std::fs::write(file, urdf(d, [1.0; 2])).unwrap();
    let probe = circle(file, robot, path, 1.0, "none", 1e-3, 60.0, 1.0);
    let p = pathtrack::bench::prepare(&probe).map_err(|e| e.to_string())?;
    let k = (p.plan.duration / duration).powi(2);
    let e1 = (d.efforts[0] * k).clamp(0.5, 1000.0);
    let ratio = d.efforts[1] / d.efforts[0];
    d.efforts = [e1, (e1 * ratio).max(0.5)];
    // The joints' peak speeds on the plan (at the new efforts: scaled by √k).
    let plan = &p.plan;
    let mut peak = [0.0f64; 2];
    for w in 1..plan.t.len() {
        let dt = (plan.t[w] - plan.t[w - 1]).max(1e-12);
        for (j, v) in peak.iter_mut().enumerate() {
            *v = v.max((plan.theta[w][j] - plan.theta[w - 1][j]).abs() / dt);
        }
    }
    let speed = (e1 / before).sqrt();
    std::fs::write(file, urdf(d, [peak[0] * speed, peak[1] * speed])).unwrap();
    Ok(())
}

#[test]
fn on_a_wide_family_of_drawn_arms_the_robust_controller_keeps_up_with_the_paper() {
    // Placeholder inertias (I ≫ m l²), light CAD-style links with products of inertia and
    // flipped frames, slender rods and a mixture; efforts 0.5–1000 N·m; friction from none to
    // sticking; quill and wrist locked where the arm has them; margins 0.9 and 1.0. Every
    // drawn arm counts: the robust controller completes wherever the paper's method does,
    // and its largest error is at most max(1.1 × the paper's + 0.05 mm, 0.5 mm).
    let dir = tempfile::tempdir().unwrap();
    let mut rng = Rng(0x0038_2026);
    let mut table = String::new();
    let mut failures = Vec::new();
    let mut durations = Vec::new();
    let mut refused = 0;
    let arms = 24;
    for case in 0..arms {
        let mut d = draw(&mut rng, case);
        let file = dir.path().join(format!("drawn{case}.urdf"));
        let path = circle_for(&mut rng, &d);
        // The inverse kinematics starts from a seed that points the arm at the circle.
        let seed = [path.0[1].atan2(path.0[0]) - 0.5 * d.elbow, d.elbow];
        let robot = if d.wrist {
            format!(
                "tip = \"tool0\"\nik_seed = [{}, {}]\nlocked_joints = {{ joint3 = 0.05, joint4 = 0.3 }}",
                seed[0], seed[1]
            )
        } else {
            format!("tip = \"tool0\"\nik_seed = [{}, {}]", seed[0], seed[1])
        };
        // Plans from 0.1 s to 3 s, log-uniform.
        let duration = rng.uniform(0.1f64.ln(), 3f64.ln()).exp();
        if let Err(e) = sized(&mut d, &file, &robot, path, duration) {
            let _ = writeln!(table, "{case:2} {:11}: not run: {e}", d.family);
            refused += 2;
            continue;
        }
        for margin in [0.9, 1.0] {
            let s = circle(&file, &robot, path, margin, "urdf", 1e-3, 60.0, 12.0);
            let (p, r) = match try_pair(&s) {
                Ok(v) => v,
                Err(e) => {
                    let _ = writeln!(
                        table,
                        "{case:2} {:11} margin {margin}: not run: {e}",
                        d.family
                    );
                    refused += 1;
                    continue;
                }
            };
            durations.push(p.plan_duration_s);
            let bound = (1.1 * mm(&p) + 0.05).max(0.5);
            let ok =
                (p.status != Status::Completed || r.status == Status::Completed) && mm(&r) <= bound;
            let _ = writeln!(
                table,
                "{case:2} {:11} margin {margin}: plan {:.3} s, efforts {:.3}/{:.3}, paper {:.4} mm {:?}, robust {:.4} mm {:?} (bound {bound:.4}){}",
                d.family,
                p.plan_duration_s,
                d.efforts[0],
                d.efforts[1],
                mm(&p),
                p.status,
                mm(&r),
                r.status,
                if ok { "" } else { "  <-- FAILS" }
            );
            if !ok {
                failures.push(format!("arm {case} ({}) at margin {margin}", d.family));
            }
        }
    }
    println!("{table}");
    let (lo, hi) = durations
        .iter()
        .fold((f64::INFINITY, 0.0f64), |(a, b), v| (a.min(*v), b.max(*v)));
    println!(
        "plans from {lo:.3} s to {hi:.3} s; {refused} of {} not run",
        2 * arms
    );
    // The generator draws arms that plan: a refusal is a drawn arm that did not count.
    assert!(refused <= 2, "{refused} drawn arms were not run\n{table}");
    assert!(
        failures.is_empty(),
        "{} of {} runs fail: {failures:?}\n{table}",
        failures.len(),
        2 * arms
    );
}
