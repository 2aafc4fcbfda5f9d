//! The polishing task of kim2021 §4: a 75 kg, 1.80 m worker holds a 3.4 kg
//! polishing machine in the right hand. For a set of named arm postures this
//! prints the overloading torque ΔΓ (eq. 8) in every joint, shaped like the
//! paper's Table 1: first for the paper's five-joint sagittal model on one
//! foot, then for ergo's 23-joint whole-body model standing on both feet.
//! Last, the anticipation layer (kim2021 §3.1-3.2): the optimised posture
//! beside six REBA-risky ones, with the muscular manipulability capacity M̃
//! and ΔΓ per joint as in the paper's Table 1, and the part target the robot
//! is sent.
//!
//! Run with `cargo run -p ergo-examples --bin polishing`.

use ergo_core::Error;
use ergo_core::body::Side;
use ergo_core::body::anthropometry::{Anthropometry, Sex};
use ergo_core::body::environment::Environment;
use ergo_core::body::kinematics::{Kinematics, Posture};
use ergo_core::body::model::BodyModel;
use ergo_core::body::presets::{sagittal, whole_body};
use ergo_core::decide::optimal_posture::{Optimizer, SagittalWorkstation, Settings, Start};
use ergo_core::observe::cop::Stance;
use ergo_core::observe::load::{HandLoads, Tool};
use ergo_core::observe::overloading::{Overloading, overloading_torques};
use ergo_core::observe::sesc::Sesc;
use nalgebra::{SVector, Vector3};

/// Named arm postures: (name, shoulder flexion, elbow flexion) in degrees.
const POSTURES: [(&str, f64, f64); 4] = [
    ("arm hanging", 0.0, 0.0),
    ("forearm horizontal", 0.0, 90.0),
    ("reaching forward", 90.0, 0.0),
    ("overhead", 150.0, 30.0),
];

/// The polishing machine: 3.4 kg (kim2021 §4), held at its centre of mass.
const TOOL_MASS: f64 = 3.4;

/// ΔΓ with the pelvis at `hip_height` above level ground and joint angles `q`.
fn overloading<const N: usize>(
    model: &BodyModel<f64, N>,
    hip_height: f64,
    q: SVector<f64, N>,
    stance: Stance,
) -> Result<Overloading<f64, N>, Error> {
    let env = Environment::default();
    let posture = Posture::new(Vector3::new(0.0, 0.0, hip_height), q);
    let kin = Kinematics::compute(model, &posture)?;
    let tool = Tool::new(TOOL_MASS, Vector3::zeros())?;
    let loads = HandLoads::tool(&kin, Side::Right, &tool, &env)?;
    let zero = Vector3::zeros();
    overloading_torques(&kin, &Sesc::from_model(model), &loads, stance, &zero, &env)
}

fn print_table(title: &str, rows: &[(&str, usize)], results: &[SVector<f64, 32>]) {
    println!("{title}");
    print!("{:<22}", "joint \\ posture");
    for (name, ..) in POSTURES {
        print!("{name:>20}");
    }
    println!();
    for (label, j) in rows {
        print!("{label:<22}");
        for r in results {
            print!("{:>20.2}", r[*j]);
        }
        println!();
    }
    print!("{:<22}", "sum |ΔΓ|");
    for r in results {
        let sum: f64 = rows.iter().map(|(_, j)| r[*j].abs()).sum();
        print!("{sum:>20.2}");
    }
    println!("\n");
}

fn widen<const N: usize>(v: &SVector<f64, N>) -> SVector<f64, 32> {
    SVector::from_fn(|i, _| if i < N { v[i] } else { 0.0 })
}

fn main() -> Result<(), Error> {
    let a = Anthropometry::de_leva(Sex::Male, 75.0, 1.80)?;
    println!(
        "Polishing with a {TOOL_MASS} kg tool in the right hand; subject 75 kg, 1.80 m (de Leva male).\n\
         Overloading joint torque ΔΓ = Γ_wt − Γ_wo [N·m] (kim2021 eq. 8); positive means the joint\n\
         must add torque in its positive direction (flexion; dorsiflexion at the ankle).\n"
    );
    let sag = sagittal::model(&a, Side::Right)?;
    let mut results = Vec::new();
    for (_, shoulder, elbow) in POSTURES {
        let mut q = SVector::<f64, { sagittal::JOINTS }>::zeros();
        q[sagittal::SHOULDER] = shoulder.to_radians();
        q[sagittal::ELBOW] = elbow.to_radians();
        results.push(widen(
            &overloading(&sag, a.hip_height(), q, Stance::Single(Side::Right))?.torques,
        ));
    }
    let rows = [
        ("Hip", sagittal::HIP),
        ("Knee", sagittal::KNEE),
        ("Ankle", sagittal::ANKLE),
        ("Shoulder", sagittal::SHOULDER),
        ("Elbow", sagittal::ELBOW),
    ];
    print_table(
        "Five-joint sagittal model (kim2021 §4), one foot:",
        &rows,
        &results,
    );

    let whole = whole_body::model(&a)?;
    let mut results = Vec::new();
    for (_, shoulder, elbow) in POSTURES {
        let mut q = SVector::<f64, { whole_body::JOINTS }>::zeros();
        q[whole_body::RIGHT_ARM] = shoulder.to_radians();
        q[whole_body::RIGHT_ARM + 3] = elbow.to_radians();
        results.push(widen(
            &overloading(&whole, a.hip_height(), q, Stance::Double)?.torques,
        ));
    }
    let (r, l) = (whole_body::RIGHT_LEG, whole_body::LEFT_LEG);
    let rows = [
        ("right hip flexion", r),
        ("left hip flexion", l),
        ("right knee", r + 3),
        ("left knee", l + 3),
        ("right ankle dorsifl.", r + 4),
        ("left ankle dorsifl.", l + 4),
        ("right hip adduction", r + 1),
        ("left hip adduction", l + 1),
        ("lumbar flexion", whole_body::LUMBAR),
        ("lumbar lat. bending", whole_body::LUMBAR + 1),
        ("right shoulder flex.", whole_body::RIGHT_ARM),
        ("right elbow", whole_body::RIGHT_ARM + 3),
    ];
    print_table(
        "23-joint whole-body model, both feet (lever-rule split):",
        &rows,
        &results,
    );
    optimise(&a)
}

/// REBA-risky sagittal postures (hip, knee, ankle, shoulder, elbow; degrees):
/// upper arm beyond 45° or elbow outside 60-100°, trunk or legs bent.
const RISKY: [(&str, [f64; 5]); 6] = [
    ("A reach, arm high", [0.0, 0.0, 0.0, 80.0, 20.0]),
    ("B stoop, arm out", [30.0, 0.0, 0.0, 90.0, 10.0]),
    ("C arm out, elbow 50", [0.0, 0.0, 0.0, 85.0, 50.0]),
    ("D crouch, forearm up", [20.0, 30.0, 10.0, 10.0, 115.0]),
    ("E stoop, reach", [45.0, 10.0, 5.0, 50.0, 30.0]),
    ("F arm low", [0.0, 0.0, 0.0, 5.0, 15.0]),
];

/// kim2021 §3.1: minimise the weighted ΔΓ under joint limits, CoP margin,
/// shared-workspace box and M̃ ≥ 80 %, on the five-joint model.
fn optimise(a: &Anthropometry<f64>) -> Result<(), Error> {
    let w = SagittalWorkstation::new(a, Side::Right)?;
    let model = &w.model;
    let tool = Tool::new(TOOL_MASS, Vector3::zeros())?;
    let p = w.problem(tool, SagittalWorkstation::part_box());
    let deg = |d: [f64; 5]| SVector::from(d.map(f64::to_radians));
    let mut opt = Optimizer::<f64, 5, 8>::new(Settings::default())?;
    println!(
        "Posture optimisation (kim2021 §3.1): 3.4 kg tool, M̃ ≥ 80 %, CoP 2 cm inside the foot,\n\
         part in the box x 0.25-0.70 m, z 0.80-1.50 m; the worker starts in posture A.\n"
    );
    print!("{:<22}", "");
    for (name, _) in RISKY {
        print!("{:>12}", &name[..1]);
    }
    println!("{:>12}", "optimum");
    let start = Posture::standing(model, Side::Right, &deg(RISKY[0].1))?;
    let best = opt.solve(&p, &start, Start::Cold)?;
    let mut columns = Vec::new();
    for (_, q) in RISKY {
        let s = Posture::standing(model, Side::Right, &deg(q))?;
        columns.push(opt.solve(&p, &s, Start::Cold)?.before);
    }
    columns.push(best.after);
    print!("{:<22}", "M̃ [%]");
    for c in &columns {
        print!("{:>12.1}", 100.0 * c.capacity.unwrap_or(0.0));
    }
    println!();
    let names = ["Hip", "Knee", "Ankle", "Shoulder", "Elbow"];
    for (j, name) in names.iter().enumerate() {
        print!("{:<22}", format!("ΔΓ {name} [N·m]"));
        for c in &columns {
            print!("{:>12.2}", c.torques[j]);
        }
        println!();
    }
    print!("{:<22}", "sum |ΔΓ| [N·m]");
    for c in &columns {
        print!("{:>12.2}", c.torques.abs().sum());
    }
    println!();
    let q = best.posture.q.map(f64::to_degrees);
    println!(
        "\noptimum ({:?}, {} iterations): hip {:.1}°, knee {:.1}°, ankle {:.1}°, shoulder {:.1}°, elbow {:.1}°",
        best.status, best.info.iterations, q[0], q[1], q[2], q[3], q[4]
    );
    let active: Vec<_> = opt.active().collect();
    println!("active constraints: {active:?}");
    let d = best.after.part - best.before.part;
    println!(
        "robot target (kim2021 §3.2): move the part by ({:+.3}, {:+.3}, {:+.3}) m in the world frame,\n\
         to ({:.3}, {:.3}, {:.3}) m in the worker's current base frame Σ0",
        d.x, d.y, d.z, best.part_in_base.x, best.part_in_base.y, best.part_in_base.z
    );
    Ok(())
}
