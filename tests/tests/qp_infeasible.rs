//! Infeasibility found through a dependent constraint whose certificate has
//! rounding-level entries: a regression case captured from the posture
//! optimiser (a manipulability row that the step bounds cannot reach),
//! which the solver once reported as a numerical error.

use ergo_core::decide::qp::{Constraint, QpSolver, Settings, Status};
use nalgebra::{SMatrix, SVector};

#[test]
fn unreachable_row_inside_a_box_is_infeasible() {
    let h = SMatrix::<f64, 5, 5>::from_column_slice(&[
        157.23147898867683,
        -252.2724563704758,
        290.52128560076756,
        -12.480079627535108,
        -47.35842510597304,
        -252.2724563704758,
        424.219857970564,
        -493.4180840236904,
        17.42264862896464,
        73.17569525659547,
        290.52128560076756,
        -493.4180840236904,
        593.7565415118679,
        -19.41174974941929,
        -83.56567340746126,
        -12.480079627535108,
        17.42264862896464,
        -19.41174974941929,
        4.953015606289509,
        8.038057943358666,
        -47.35842510597304,
        73.17569525659547,
        -83.56567340746126,
        8.038057943358666,
        24.156325203219478,
    ]);
    let f = SVector::from([
        162.85529524023525,
        -253.0634078970249,
        288.6820679058548,
        -23.082677531384043,
        -84.49167402778083,
    ]);
    let l = SVector::from([-0.3, -0.03664472847056913, -0.3, -0.3, -0.3]);
    let u = SVector::repeat(0.3);
    let a = SMatrix::<f64, 8, 5>::from_column_slice(&[
        0.0,
        0.2253505370169422,
        0.0,
        -0.2253505370169422,
        0.5435367237672797,
        0.0,
        -0.5546752148095859,
        0.0,
        0.0,
        -0.5684083667664428,
        0.0,
        0.5684083667664428,
        -0.9833529266551795,
        0.0,
        0.522383408111348,
        0.0,
        0.0,
        0.9832007616814694,
        0.0,
        -0.9832007616814694,
        1.4258556049595608,
        0.0,
        -0.5061608715639442,
        0.0,
        0.0,
        0.001420367969991306,
        0.0,
        -0.001420367969991306,
        -0.028266231491985837,
        0.0,
        0.6115503475902825,
        -0.12948192469188438,
        0.0,
        -0.008090008734859742,
        0.0,
        0.008090008734859742,
        -0.14764731310302823,
        0.0,
        0.2987577730985337,
        0.42161351864855634,
    ]);
    let inf = f64::INFINITY;
    let bl = SVector::from([
        -inf,
        -inf,
        -inf,
        -inf,
        -0.2561608009423273,
        -1.0,
        -0.6960556295291478,
        0.5809337169950008,
    ]);
    let bu = SVector::from([
        0.11545000000000001,
        0.2079637645192581,
        0.11545000000000001,
        0.025636235480741888,
        0.19383919905767266,
        1.0,
        0.003944370470852165,
        inf,
    ]);
    let mut qp =
        QpSolver::new(&h, &f, &l, &u, &a, &bl, &bu, Settings::default()).expect("valid data");
    // Row 7 needs −0.129 x₃ + 0.422 x₄ ≥ 0.581; within |x| ≤ 0.3 it reaches at most 0.165.
    assert_eq!(qp.solve(), Status::Infeasible);
    let set = qp.infeasible_set();
    assert!(set.contains(&Constraint::Row(7)), "{set:?}");
    assert!(
        set.contains(&Constraint::Bound(3)) && set.contains(&Constraint::Bound(4)),
        "{set:?}"
    );
}

/// A 23-variable subproblem of the whole-body posture optimiser: six
/// equalities (the foot closure), four support rows and a capacity row,
/// inside a step box of ±0.0375 rad. DAQP reports it infeasible.
#[test]
fn whole_body_step_subproblem_is_infeasible() {
    use serde::Deserialize;
    #[derive(Deserialize)]
    #[serde(untagged)]
    enum Num {
        Finite(f64),
        Named(String),
    }
    impl Num {
        fn get(&self) -> f64 {
            match self {
                Num::Finite(x) => *x,
                Num::Named(s) if s == "inf" => f64::INFINITY,
                Num::Named(s) if s == "-inf" => f64::NEG_INFINITY,
                Num::Named(s) => panic!("{s}"),
            }
        }
    }
    #[derive(Deserialize)]
    #[allow(non_snake_case)]
    struct Data {
        H: Vec<Vec<Num>>,
        A: Vec<Vec<Num>>,
        f: Vec<Num>,
        l: Vec<Num>,
        u: Vec<Num>,
        bl: Vec<Num>,
        bu: Vec<Num>,
    }
    let d: Data = ergo_tests::oracle::load("qp/regression_whole_body_step.json");
    let vec = |v: &[Num]| v.iter().map(Num::get).collect::<Vec<_>>();
    let mat = |m: &[Vec<Num>]| m.iter().flat_map(|r| vec(r)).collect::<Vec<_>>();
    let h = SMatrix::<f64, 23, 23>::from_row_slice(&mat(&d.H));
    let a = SMatrix::<f64, 20, 23>::from_row_slice(&mat(&d.A));
    let mut qp = QpSolver::new(
        &h,
        &SVector::from_column_slice(&vec(&d.f)),
        &SVector::from_column_slice(&vec(&d.l)),
        &SVector::from_column_slice(&vec(&d.u)),
        &a,
        &SVector::from_column_slice(&vec(&d.bl)),
        &SVector::from_column_slice(&vec(&d.bu)),
        Settings::default(),
    )
    .expect("valid data");
    assert_eq!(qp.solve(), Status::Infeasible, "{:?}", qp.info());
    assert!(!qp.infeasible_set().is_empty());
}
