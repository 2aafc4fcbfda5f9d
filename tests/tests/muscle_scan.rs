//! The muscular manipulability scan: resolution agreement and the capacity map.

use ergo_core::assess::muscle::ArmMuscles;
use ergo_core::assess::workspace::{ArmRange, CapacityMap, DEFAULT_GRID, scan};
use ergo_core::body::Side;
use ergo_core::body::kinematics::{Kinematics, Posture};
use ergo_tests::subject;

#[test]
fn scan_maximum_agrees_with_twice_the_resolution() {
    let model = subject::arm::<f64>().expect("model");
    let muscles = ArmMuscles::mobl().expect("muscles");
    let range = ArmRange::sampled();
    let mut kin = Kinematics::new(&model);
    let base = Posture::zero();
    let joints = [0, 1, 2, 3];
    let t = std::time::Instant::now();
    let coarse = scan(
        &mut kin,
        &base,
        Side::Right,
        joints,
        &muscles,
        &range,
        &DEFAULT_GRID,
        &mut [],
    )
    .expect("scan");
    let elapsed = t.elapsed();
    let fine_grid = DEFAULT_GRID.map(|n| 2 * (n - 1) + 1);
    let fine = scan(
        &mut kin,
        &base,
        Side::Right,
        joints,
        &muscles,
        &range,
        &fine_grid,
        &mut [],
    )
    .expect("scan");
    println!("coarse {coarse:?} in {elapsed:?}\nfine {fine:?}");
    assert!(coarse.max > 0.0 && coarse.max <= 1.0);
    assert!(
        (coarse.max - fine.max).abs() <= 0.01 * fine.max,
        "{} vs {}",
        coarse.max,
        fine.max
    );
}

#[test]
fn capacity_map_interpolates_the_grid() {
    let model = subject::arm::<f64>().expect("model");
    let muscles = ArmMuscles::mobl().expect("muscles");
    let range = ArmRange::sampled();
    let mut kin = Kinematics::new(&model);
    let grid = [4, 4, 3, 5];
    let mut table = vec![0.0; grid.iter().product()];
    let s = scan(
        &mut kin,
        &Posture::zero(),
        Side::Right,
        [0, 1, 2, 3],
        &muscles,
        &range,
        &grid,
        &mut table,
    )
    .expect("scan");
    let map = CapacityMap::new(&table, range, grid, s.max).expect("map");
    // At a grid point the map returns the grid value / max.
    let q = nalgebra::SVector::from([range.upper[0], range.lower[1], 0.0, range.upper[3]]);
    let k = ((3 * 4) * 3 + 1) * 5 + 4;
    assert!((map.normalized(&q).expect("lookup") - table[k] / s.max).abs() < 1e-12);
    assert!(table.iter().all(|m| (0.0..=1.0).contains(m)));
}
