//! Writes the body presets as JSON for the reference generators in
//! `tests/refgen/` (Pinocchio builds its models from these files).
//!
//! `cargo run -p ergo-tests --bin export-models` rewrites `tests/data/models/`.

use std::path::Path;

use ergo_core::body::model::{BodyModel, LinkId};
use ergo_tests::subject;
use serde_json::{Value, json};

fn link(id: LinkId) -> i64 {
    match id {
        LinkId::Base => -1,
        LinkId::Joint(i) => i as i64,
    }
}

fn vec3(v: &nalgebra::Vector3<f64>) -> Value {
    json!([v.x, v.y, v.z])
}

fn export<const N: usize>(name: &str, model: &BodyModel<f64, N>) -> Value {
    let joints: Vec<Value> = model
        .joints()
        .iter()
        .zip(model.links())
        .map(|(j, l)| {
            json!({
                "name": j.name,
                "parent": link(j.parent),
                "origin": vec3(&j.origin),
                "axis": vec3(&j.axis),
                "mass": l.mass,
                "com": vec3(&l.com),
            })
        })
        .collect();
    let side = |i: usize| ["left", "right"][i];
    let mut hands = serde_json::Map::new();
    let mut feet = serde_json::Map::new();
    for s in ergo_core::body::Side::BOTH {
        if let Ok(h) = model.hand(s) {
            hands.insert(
                side(s.index()).into(),
                json!({"link": link(h.link), "grip": vec3(&h.grip)}),
            );
        }
        if let Ok(f) = model.foot(s) {
            feet.insert(
                side(s.index()).into(),
                json!({"link": link(f.link), "heel": vec3(&f.heel), "toe": vec3(&f.toe), "half_width": f.half_width}),
            );
        }
    }
    json!({
        "name": name,
        "base": {"mass": model.base().mass, "com": vec3(&model.base().com)},
        "joints": joints,
        "hands": hands,
        "feet": feet,
    })
}

/// The ten-muscle arm: the raw MoBL samples (the reference fits them on its
/// own) and the model's other parameters.
fn muscles() -> Result<Value, ergo_core::Error> {
    let arm = ergo_core::assess::muscle::ArmMuscles::<f64>::mobl()?;
    let rows: Vec<Value> = ergo_core::assess::muscle::MOBL
        .iter()
        .map(|(name, f0, l_opt, pennation, samples)| {
            json!({"name": name, "max_force": f0, "optimal_length": l_opt, "pennation_deg": pennation, "samples": samples.iter().map(|s| s.to_vec()).collect::<Vec<_>>()})
        })
        .collect();
    Ok(
        json!({"muscles": rows, "reference": arm.reference.iter().collect::<Vec<_>>(), "width": arm.width}),
    )
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("data/models");
    std::fs::create_dir_all(&dir)?;
    let write = |name: &str, v: Value| -> std::io::Result<()> {
        let text = serde_json::to_string_pretty(&v).map_err(std::io::Error::other)?;
        std::fs::write(dir.join(format!("{name}.json")), text + "\n")
    };
    write("sagittal", export("sagittal", &subject::sagittal()?))?;
    write("whole_body", export("whole_body", &subject::whole_body()?))?;
    write("arm", export("arm", &subject::arm()?))?;
    write("arm_muscles", muscles()?)?;
    Ok(())
}
