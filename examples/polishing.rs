//! The polishing task of kim2021 §4: a 75 kg, 1.80 m worker holds a 3.4 kg
//! polishing machine in the right hand. For a set of named arm postures this
//! prints the overloading torque ΔΓ (eq. 8) in every joint, shaped like the
//! paper's Table 1: first for the paper's five-joint sagittal model on one
//! foot, then for ergo's 23-joint whole-body model standing on both feet.
//!
//! Run with `cargo run -p ergo-examples --bin polishing`.

use ergo_core::Error;
use ergo_core::anthropometry::{Anthropometry, Sex};
use ergo_core::cop::Stance;
use ergo_core::environment::Environment;
use ergo_core::kinematics::{Kinematics, Posture};
use ergo_core::load::{HandLoads, Tool};
use ergo_core::model::{BodyModel, Side};
use ergo_core::overloading::{Overloading, overloading_torques};
use ergo_core::presets::{sagittal, whole_body};
use ergo_core::sesc::Sesc;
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
    Ok(())
}
