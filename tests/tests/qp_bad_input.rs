//! Bad QP data is refused with the offending entry named; arbitrary data
//! never panics and always ends in a status. The same for the hand load:
//! bad contacts or object data are an error naming them, a solve a status.

use ergo_core::decide::handload::{Contact, HandLoad, HandLoad2, HandLoadError, HandLoadSolution};
use ergo_core::decide::qp::{QpData, QpError, QpSolver, Settings, Status};
use nalgebra::{Isometry3, SMatrix, SVector, Vector3};
use proptest::prelude::*;

type Qp = QpSolver<f64, 3, 2>;

/// The data of a small problem: H, f, l, u, A, b_l, b_u.
struct Data {
    h: SMatrix<f64, 3, 3>,
    f: SVector<f64, 3>,
    l: SVector<f64, 3>,
    u: SVector<f64, 3>,
    a: SMatrix<f64, 2, 3>,
    bl: SVector<f64, 2>,
    bu: SVector<f64, 2>,
}

fn base() -> Data {
    Data {
        h: SMatrix::identity(),
        f: SVector::from([1.0, -2.0, 0.5]),
        l: SVector::repeat(-10.0),
        u: SVector::repeat(10.0),
        a: SMatrix::from_row_slice(&[1.0, 1.0, 0.0, 0.0, 1.0, -1.0]),
        bl: SVector::repeat(-1.0),
        bu: SVector::repeat(1.0),
    }
}

fn build_with(d: &Data, s: Settings<f64>) -> Result<Qp, QpError> {
    Qp::new(&d.h, &d.f, &d.l, &d.u, &d.a, &d.bl, &d.bu, s)
}

fn build(d: &Data) -> Result<Qp, QpError> {
    build_with(d, Settings::default())
}

#[test]
fn bad_data_is_named() {
    let mut d = base();
    d.h[(1, 2)] = f64::NAN;
    assert_eq!(
        build(&d).err(),
        Some(QpError::NotFinite(QpData::Hessian(1, 2)))
    );
    let mut d = base();
    d.h[(0, 2)] = 0.5;
    assert_eq!(
        build(&d).err(),
        Some(QpError::NotSymmetric(QpData::Hessian(0, 2)))
    );
    let mut d = base();
    d.h[(2, 2)] = -1.0;
    assert_eq!(build(&d).err(), Some(QpError::Indefinite));
    let mut d = base();
    d.f[1] = f64::INFINITY;
    assert_eq!(build(&d).err(), Some(QpError::NotFinite(QpData::Linear(1))));
    let mut d = base();
    d.l[0] = 11.0;
    assert_eq!(
        build(&d).err(),
        Some(QpError::InvertedBounds(QpData::Bound(0)))
    );
    let mut d = base();
    d.bu[1] = f64::NEG_INFINITY;
    assert_eq!(
        build(&d).err(),
        Some(QpError::NotFinite(QpData::RowBound(1)))
    );
    let mut d = base();
    d.a[(1, 0)] = f64::NAN;
    assert_eq!(
        build(&d).err(),
        Some(QpError::NotFinite(QpData::Rows(1, 0)))
    );
    let d = base();
    let s = Settings {
        max_iterations: 0,
        ..Settings::default()
    };
    assert_eq!(
        build_with(&d, s).err(),
        Some(QpError::BadSetting("max_iterations"))
    );
    let s = Settings {
        primal_tolerance: -1.0,
        ..Settings::default()
    };
    assert_eq!(
        build_with(&d, s).err(),
        Some(QpError::BadSetting("primal_tolerance"))
    );
    // A refused update leaves the solver usable.
    let mut qp = build(&d).expect("problem");
    assert!(
        qp.update_linear(&SVector::repeat(f64::NAN), &d.l, &d.u, &d.bl, &d.bu)
            .is_err()
    );
    assert_eq!(qp.solve(), Status::Solved);
    // The iteration cap is a status.
    let s = Settings {
        max_iterations: 1,
        ..Settings::default()
    };
    let steep = Data {
        f: SVector::from([-30.0, -30.0, 30.0]),
        ..base()
    };
    let mut qp = build_with(&steep, s).expect("problem");
    assert_eq!(qp.solve(), Status::MaxIterations);
}

/// An in-place edit of `A` solves as the same rows given whole; an edit
/// that leaves a non-finite entry is refused with the entry named, and no
/// solve happens until the rows are set again.
#[test]
fn edited_rows_solve_as_given_rows_and_a_bad_edit_blocks_solving() {
    let d = base();
    let mut moved = base();
    moved.a[(0, 2)] = 0.7;
    moved.a[(1, 0)] = -0.4;
    let mut given = build(&d).expect("problem");
    given.update_rows(&moved.a).expect("rows");
    let mut edited = build(&d).expect("problem");
    edited
        .edit_rows(|a| {
            a[(0, 2)] = 0.7;
            a[(1, 0)] = -0.4;
        })
        .expect("rows");
    assert_eq!(given.solve(), Status::Solved);
    assert_eq!(edited.solve(), Status::Solved);
    assert_eq!(given.solution(), edited.solution());
    assert_eq!(edited.problem().4, &moved.a);

    assert_eq!(
        edited.edit_rows(|a| a[(1, 2)] = f64::INFINITY).err(),
        Some(QpError::NotFinite(QpData::Rows(1, 2)))
    );
    assert_eq!(edited.solve(), Status::InvalidData);
    assert_eq!(edited.info().status, Status::InvalidData);
    edited.update_rows(&moved.a).expect("rows");
    assert_eq!(edited.solve(), Status::Solved);
    assert_eq!(given.solution(), edited.solution());
}

/// A box squeezed between two hands at y = ±0.15 m.
fn squeeze() -> [Contact<f64>; 2] {
    let hand = |y: f64| {
        Contact::human(
            Vector3::new(0.0, y, 0.0),
            Vector3::new(0.0, -y.signum(), 0.0),
        )
    };
    [hand(0.15), hand(-0.15)]
}

#[test]
fn hand_load_names_bad_data_and_keeps_the_previous_problem() {
    let pose = Isometry3::identity();
    let com = Vector3::zeros();
    let new = |mass: f64, com: &Vector3<f64>, contacts: &[Contact<f64>; 2]| {
        HandLoad2::new(&pose, com, mass, 9.81, contacts).err()
    };
    let good = squeeze();
    assert_eq!(new(5.0, &com, &good), None);
    let mut bad = good;
    bad[1].normal = Vector3::zeros();
    assert_eq!(new(5.0, &com, &bad), Some(HandLoadError::BadContact(1)));
    bad[1].normal.x = f64::NAN;
    assert_eq!(new(5.0, &com, &bad), Some(HandLoadError::BadContact(1)));
    let mut bad = good;
    bad[0].friction = -0.1;
    assert_eq!(new(5.0, &com, &bad), Some(HandLoadError::BadContact(0)));
    assert_eq!(new(0.0, &com, &good), Some(HandLoadError::BadObject));
    assert_eq!(
        new(5.0, &Vector3::new(0.0, f64::INFINITY, 0.0), &good),
        Some(HandLoadError::BadObject)
    );
    let wrong = HandLoad::<f64, 2, 6, 13>::new(&pose, &com, 5.0, 9.81, &good).err();
    assert_eq!(wrong, Some(HandLoadError::Size));
    // A refused update keeps the problem: the next solve is the old one's.
    let mut load = HandLoad2::new(&pose, &com, 5.0, 9.81, &good).expect("hand load");
    let before = load.solve();
    assert_eq!(before.status, Status::Solved);
    assert_eq!(
        load.update(&pose, &com, -1.0, 9.81, &good),
        Err(HandLoadError::BadObject)
    );
    let after = load.solve();
    assert_eq!(after.status, Status::Solved);
    let lift = |s: &HandLoadSolution<f64, 2>| {
        s.forces
            .expect("balanced")
            .iter()
            .map(|f| f.force.z)
            .sum::<f64>()
    };
    assert!((lift(&before) - 5.0 * 9.81).abs() < 1e-9);
    assert!((lift(&after) - 5.0 * 9.81).abs() < 1e-9);
}

fn float() -> impl Strategy<Value = f64> {
    prop_oneof![
        -10.0..10.0f64,
        any::<f64>(),
        Just(0.0),
        Just(f64::INFINITY),
        Just(f64::NEG_INFINITY),
        Just(f64::NAN),
        Just(1e300),
        Just(1e-300)
    ]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(1000))]

    #[test]
    fn arbitrary_data_never_panics(v in prop::collection::vec(float(), 9 + 3 + 3 + 3 + 6 + 2 + 2)) {
        let h = SMatrix::<f64, 3, 3>::from_iterator(v[0..9].iter().copied());
        let h = (h + h.transpose()) * 0.5;
        let f = SVector::<f64, 3>::from_iterator(v[9..12].iter().copied());
        let l = SVector::<f64, 3>::from_iterator(v[12..15].iter().copied());
        let u = SVector::<f64, 3>::from_iterator(v[15..18].iter().copied());
        let a = SMatrix::<f64, 2, 3>::from_iterator(v[18..24].iter().copied());
        let bl = SVector::<f64, 2>::from_iterator(v[24..26].iter().copied());
        let bu = SVector::<f64, 2>::from_iterator(v[26..28].iter().copied());
        if let Ok(mut qp) = Qp::new(&h, &f, &l, &u, &a, &bl, &bu, Settings::default()) {
            let status = qp.solve();
            prop_assert_ne!(status, Status::Unsolved);
            prop_assert_eq!(qp.info().status, status);
            let _ = qp.solve();
        }
    }
}
