//! SESC identification (kim2021 eq. 3) from synthetic calibration poses.

use ergo_core::Error;
use ergo_core::body::kinematics::{Kinematics, Posture};
use ergo_core::body::model::BodyModel;
use ergo_core::math::RankSettings;
use ergo_core::observe::identification::{PoseRows, Selection, SescIdentification, select_poses};
use ergo_core::observe::sesc::Sesc;
use ergo_tests::subject;
use nalgebra::{SVector, UnitQuaternion, Vector2, Vector3};

/// xorshift64*: deterministic test randomness.
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        (self.0.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11) as f64 / (1u64 << 53) as f64
    }
    fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.next()
    }
    /// Approximately standard normal (sum of 12 uniforms).
    fn normal(&mut self) -> f64 {
        (0..12).map(|_| self.next()).sum::<f64>() - 6.0
    }
}

fn random_posture<const N: usize>(rng: &mut Rng, planar: bool) -> Posture<f64, N> {
    let orientation = if planar {
        UnitQuaternion::from_euler_angles(0.0, rng.uniform(-0.6, 0.6), 0.0)
    } else {
        UnitQuaternion::from_euler_angles(
            rng.uniform(-0.5, 0.5),
            rng.uniform(-0.6, 0.6),
            rng.uniform(-3.1, 3.1),
        )
    };
    Posture {
        position: Vector3::new(rng.uniform(-0.3, 0.3), rng.uniform(-0.3, 0.3), 0.95),
        orientation,
        q: SVector::from_fn(|_, _| rng.uniform(-1.2, 1.2)),
    }
}

/// A "true" subject: the model's Φ with every selected component moved by up to ±2 cm.
fn perturbed<const N: usize, const P: usize>(
    model: &BodyModel<f64, N>,
    sel: &Selection<P>,
    rng: &mut Rng,
) -> Sesc<f64, N> {
    let mut truth = Sesc::from_model(model);
    for c in sel.components() {
        truth.vector_mut(c.link).expect("link")[c.axis] += rng.uniform(-0.02, 0.02);
    }
    truth
}

/// Identifies from `poses` poses with CoP noise `sigma`; returns the RMS CoM
/// prediction error on 50 fresh poses and the identification's diagnostics.
fn identify<const N: usize, const P: usize>(
    model: &BodyModel<f64, N>,
    axes: [bool; 3],
    planar: bool,
    poses: usize,
    sigma: f64,
    seed: u64,
) -> Result<(f64, ergo_core::observe::identification::Identified<f64, N>), Error> {
    let mut rng = Rng(seed);
    let sel = Selection::<P>::structural(model, axes)?;
    let truth = perturbed(model, &sel, &mut rng);
    let mut id = SescIdentification::new(sel, Sesc::from_model(model))?;
    for _ in 0..poses {
        let kin = Kinematics::compute(model, &random_posture::<N>(&mut rng, planar))?;
        let com = truth.com(&kin);
        let cop = Vector2::new(com.x + sigma * rng.normal(), com.y + sigma * rng.normal());
        id.add_pose(&kin, &cop)?;
    }
    let result = id.solve(&RankSettings::default())?;
    let mut sq = 0.0;
    for _ in 0..50 {
        let kin = Kinematics::compute(model, &random_posture::<N>(&mut rng, planar))?;
        sq += (result.sesc.com(&kin) - truth.com(&kin))
            .xy()
            .norm_squared();
    }
    Ok(((sq / 50.0).sqrt(), result))
}

#[test]
fn recovers_the_sagittal_parameters_from_21_noise_free_poses() {
    let model = subject::sagittal::<f64>().expect("model");
    let (err, r) =
        identify::<5, 12>(&model, [true, false, true], true, 21, 0.0, 1).expect("identified");
    assert_eq!(r.rank, 12);
    assert_eq!(r.poses, 21);
    assert!(err < 1e-10, "prediction error {err}");
    assert!(r.rms_residual < 1e-10);
    assert!(r.condition.is_finite() && r.condition > 1.0);
}

#[test]
fn recovers_the_whole_body_parameters_from_noise_free_poses() {
    let model = subject::whole_body::<f64>().expect("model");
    let (err, r) = identify::<23, 32>(&model, [true; 3], false, 60, 0.0, 2).expect("identified");
    assert_eq!(r.rank, 32);
    assert!(err < 1e-9, "prediction error {err}");
}

#[test]
fn degrades_gracefully_with_cop_noise() {
    let model = subject::sagittal::<f64>().expect("model");
    let mut last = 0.0;
    for sigma in [1e-4, 1e-3, 1e-2] {
        let (err, r) =
            identify::<5, 12>(&model, [true, false, true], true, 21, sigma, 3).expect("identified");
        // The prediction error scales with the noise (here a few σ), never blows up.
        assert!(err < 5.0 * sigma, "σ = {sigma}: error {err}");
        assert!(err > last, "error must grow with the noise");
        assert!(r.rms_residual < 3.0 * sigma);
        last = err;
    }
}

#[test]
fn merges_components_along_single_joint_axes() {
    let model = subject::sagittal::<f64>().expect("model");
    // All five joints turn about y: of the six links' y components only the
    // base's is identified (6 × 3 − 5 = 13), and planar poses determine it.
    let (err, r) = identify::<5, 13>(&model, [true; 3], true, 30, 0.0, 4).expect("identified");
    assert_eq!(r.rank, 13);
    assert!(err < 1e-10, "prediction error {err}");
    // The knee and elbow axes of the whole body merge four components.
    let whole = subject::whole_body::<f64>().expect("model");
    assert_eq!(
        Selection::<36>::structural(&whole, [true; 3]).err(),
        Some(Error::ParameterCount {
            selected: 32,
            capacity: 36
        })
    );
}

#[test]
fn refuses_a_rank_deficient_pose_set() {
    let model = subject::sagittal::<f64>().expect("model");
    let sel = Selection::<12>::structural(&model, [true, false, true]).expect("selection");
    let mut id = SescIdentification::new(sel, Sesc::from_model(&model)).expect("id");
    let mut rng = Rng(5);
    let kin = Kinematics::compute(&model, &random_posture::<5>(&mut rng, true)).expect("posture");
    // One pose repeated: planar poses have zero y rows, so rank 1.
    for _ in 0..30 {
        id.add_pose(&kin, &kin.com().xy()).expect("pose");
    }
    assert_eq!(
        id.solve(&RankSettings::default()).err(),
        Some(Error::RankDeficient {
            rank: 1,
            needed: 12
        })
    );
    // Too few poses: 3 planar poses give 3 informative equations for 12 unknowns.
    match identify::<5, 12>(&model, [true, false, true], true, 3, 0.0, 5) {
        Err(Error::RankDeficient {
            rank: 3,
            needed: 12,
        }) => {}
        other => panic!("expected rank deficiency, got {other:?}"),
    }
    // A selection that does not match the capacity.
    assert_eq!(
        Selection::<11>::structural(&model, [true, false, true]).err(),
        Some(Error::ParameterCount {
            selected: 12,
            capacity: 11
        })
    );
}

#[test]
fn selects_21_well_conditioned_poses_of_140() {
    let model = subject::sagittal::<f64>().expect("model");
    let mut rng = Rng(6);
    let sel = Selection::<12>::structural(&model, [true, false, true]).expect("selection");
    let truth = perturbed(&model, &sel, &mut rng);
    let id = SescIdentification::new(sel, Sesc::from_model(&model)).expect("id");
    // 120 near-repeats of a few standing poses, then 20 varied ones: the
    // first 21 recorded poses are poor, a good choice takes the varied ones.
    let base: Vec<Posture<f64, 5>> = (0..4).map(|_| random_posture(&mut rng, true)).collect();
    let mut candidates: Vec<PoseRows<f64, 12>> = Vec::new();
    for k in 0..140 {
        let mut p = if k < 120 {
            base[k % 4]
        } else {
            random_posture(&mut rng, true)
        };
        if k < 120 {
            p.q = p.q.map(|x| x + 1e-3 * rng.normal());
        }
        let kin = Kinematics::compute(&model, &p).expect("posture");
        let com = truth.com(&kin);
        candidates.push(id.rows(&kin, &com.xy()).expect("rows"));
    }
    let condition = |indices: &[usize]| {
        let mut id = id;
        for &i in indices {
            id.add_rows(&candidates[i]).expect("rows");
        }
        id.solve(&RankSettings::default()).map(|r| r.condition)
    };
    let mut chosen = [0usize; 21];
    select_poses(&candidates, &mut chosen).expect("selection");
    let mut unique = chosen.to_vec();
    unique.sort_unstable();
    unique.dedup();
    assert_eq!(unique.len(), 21, "poses chosen twice");
    let picked = condition(&chosen).expect("full rank");
    let first: Vec<usize> = (0..21).collect();
    match condition(&first) {
        Ok(c) => assert!(
            picked < c / 10.0,
            "selected condition {picked} vs first-21 {c}"
        ),
        Err(Error::RankDeficient { .. }) => {}
        Err(e) => panic!("{e}"),
    }
    assert!(picked < 1e3, "condition {picked}");
}
