//! The printed results (shaped like kim2019's and kim2021's tables) and the
//! SVG figure (shaped like kim2019 Fig. 8).

use std::fmt::Write as _;

use ergo_core::robot::task::{Phase, State};
use nalgebra::SVector;

use crate::outcome::{Cost, J, Outcome, Sample};

/// Joint names of the sagittal model, in its order.
pub const JOINTS: [&str; J] = ["hip", "knee", "ankle", "shoulder", "elbow"];

/// The first hand-over's ΔΓ: initial configuration (the presentation pose,
/// when the optimiser started) and the optimised one as measured once the
/// worker settled; `None` if the run never settled at an optimum.
pub fn first_handover(o: &Outcome) -> Option<(SVector<f64, J>, SVector<f64, J>, f64)> {
    let (i, after) = o.settled.first()?;
    let plan = o.log.plans.get(*i)?;
    Some((
        plan.before.torques,
        *after,
        plan.after.capacity.unwrap_or(0.0),
    ))
}

/// Percent decrease of |ΔΓ| from `before` to `after`.
pub fn decrease(before: f64, after: f64) -> f64 {
    if before.abs() < 1e-9 {
        0.0
    } else {
        100.0 * (1.0 - after.abs() / before.abs())
    }
}

/// The per-run report; `virtual_time` says how the run was clocked.
pub fn print(o: &Outcome, virtual_time: bool) {
    println!("state transitions:");
    for t in &o.log.transitions {
        println!(
            "  {:>6.2} s  {:<28} -> {}",
            t.time,
            name(t.from),
            name(t.to)
        );
    }
    println!("\noptimisations (kim2021 eq. 9-15, 19; sagittal model of the operating side):");
    for p in &o.log.plans {
        let Some(target) = p.target else {
            continue;
        };
        let world = (o.robot_base * target.pose).translation.vector;
        println!(
            "  {:>6.2} s  {:?} hand: {} SQP iterations, M̃ {:.0} % -> {:.0} %, grip ({:.2}, {:.2}, {:.2}) -> ({:.2}, {:.2}, {:.2}) m; part target ({:.2}, {:.2}, {:.2}) m{}",
            p.body_time.secs_f64(),
            p.hand,
            p.iterations,
            100.0 * p.before.capacity.unwrap_or(0.0),
            100.0 * p.after.capacity.unwrap_or(0.0),
            p.before.part.x,
            p.before.part.y,
            p.before.part.z,
            p.after.part.x,
            p.after.part.y,
            p.after.part.z,
            world.x,
            world.y,
            world.z,
            if p.clamped {
                ", clamped to the robot's workspace"
            } else {
                ""
            }
        );
    }
    let failed = o.failed_optimisations();
    if failed > 0 {
        println!("  {failed} optimisations found no feasible posture (retried after 1 s)");
    }
    if let Some((before, after, capacity)) = first_handover(o) {
        println!("\noverloading joint torque |ΔΓ| [N·m], first hand-over (kim2019 Table I style):");
        println!(
            "  {:<10}{:>10}{:>12}{:>12}{:>12}",
            "joint", "initial", "optimised", "decrease", "predicted"
        );
        let predicted = o.log.plans.first().map_or(before, |p| p.after.torques);
        for (j, n) in JOINTS.iter().enumerate() {
            println!(
                "  {n:<10}{:>10.2}{:>12.2}{:>11.1} %{:>12.2}",
                before[j].abs(),
                after[j].abs(),
                decrease(before[j], after[j]),
                predicted[j].abs()
            );
        }
        let (b, a) = (before.abs().sum(), after.abs().sum());
        println!(
            "  {:<10}{b:>10.2}{a:>12.2}{:>11.1} %{:>12.2}",
            "sum",
            decrease(b, a),
            predicted.abs().sum()
        );
        println!(
            "  (initial: at the presentation pose, when the optimiser started; optimised: measured over the last second at the optimum; predicted: the optimiser's)"
        );
        println!(
            "  manipulability capacity M̃ of the optimum: {:.1} %",
            100.0 * capacity
        );
    } else {
        println!("\nthe worker never settled at an optimised hand-over");
    }
    println!(
        "\nthe cell's cost per cycle (its step: observe + decide + act, no I/O; share of the 2 ms cycle)"
    );
    if virtual_time {
        println!("as run (in virtual time: the simulators stepped in turn on the same thread):");
    } else {
        println!("as run (in real time: sharing the cores with the simulators' threads):");
    }
    print_costs(&o.log.costs);
    println!("the same inputs replayed through a fresh cell, alone:");
    print_costs(&o.replayed);
    let l = &o.links;
    println!("\nlinks:");
    println!(
        "  FRI: {} replies, {} commands, {} clamped, holds {} missed-cycle / {} quality, {} decode errors, {} stale, {} timeouts; controller: {} replies, round trip median {} µs, max {} µs, {} overlays aborted",
        l.fri.replies,
        l.fri.commands,
        l.fri.clamped,
        l.fri.hold_missed,
        l.fri.hold_quality,
        l.fri.decode_errors,
        l.fri.stale,
        l.fri.timeouts,
        l.fri_round_trip_us.0,
        l.fri_round_trip_us.1,
        l.fri_round_trip_us.2,
        l.fri_aborted
    );
    println!(
        "  MVN: {} datagrams, {} body states, {} malformed, {} late or duplicate, {} unmappable, {} contradicting their header",
        l.mvn.datagrams,
        l.mvn.updates,
        l.mvn.malformed,
        l.mvn.late_or_duplicate,
        l.mvn.unmappable,
        l.mvn.inconsistent
    );
    println!(
        "  CAN: {} frames received, {} unexpected, {} malformed, {} cycles without feedback, {} EMCY, {} hand re-initialisations",
        l.can.received,
        l.can.unexpected,
        l.can.malformed,
        l.can.missed_feedback,
        l.can.emcy,
        l.hand_resets
    );
}

/// Median, 99.9th percentile and worst of `seconds`.
pub fn quantiles(seconds: impl Iterator<Item = f64>) -> Option<[f64; 3]> {
    let mut c: Vec<f64> = seconds.collect();
    c.sort_by(f64::total_cmp);
    let last = c.len().checked_sub(1)?;
    let at = |q: f64| c.get((last as f64 * q).round() as usize).copied();
    Some([at(0.5)?, at(0.999)?, *c.last()?])
}

fn print_costs(costs: &[Cost]) {
    let rows = [
        ("all cycles", None),
        ("without optimisation", Some(false)),
        ("with optimisation", Some(true)),
    ];
    for (label, optimised) in rows {
        let keep = |c: &&Cost| optimised.is_none_or(|o| c.optimised == o);
        let n = costs.iter().filter(keep).count();
        if let Some(q) = quantiles(costs.iter().filter(keep).map(|c| c.seconds)) {
            let [m, p, w] = q.map(|s| s * 1e6);
            println!(
                "  {label:<22}{n:>7} cycles: median {m:>7.1} µs ({:.2} %), 99.9 % {p:>7.1} µs, worst {w:>7.1} µs ({:.1} %)",
                m / 20.0,
                w / 20.0
            );
        }
    }
}

/// A state's name for the log.
pub fn name(s: State) -> String {
    format!("{:?}/{:?}", s.phase, s.step)
}

fn shade(p: Phase) -> &'static str {
    match p {
        Phase::Homing => "#eeeeee",
        Phase::PartPicking => "#dde8f5",
        Phase::CoManipulation => "#e2f2df",
        Phase::HandChange => "#fbe8cc",
        Phase::Replanning => "#f4dcf0",
        Phase::ReturningPart => "#f9f3c8",
        Phase::Stopped => "#f5c6c6",
    }
}

const COLOURS: [&str; 5] = ["#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd"];

/// Panel geometry.
struct Panel {
    top: f64,
    height: f64,
    min: f64,
    max: f64,
}

const LEFT: f64 = 70.0;
const WIDTH: f64 = 860.0;

impl Panel {
    fn y(&self, v: f64) -> f64 {
        self.top + self.height * (1.0 - (v - self.min) / (self.max - self.min).max(1e-9))
    }
}

fn x(t: f64, end: f64) -> f64 {
    LEFT + WIDTH * t / end.max(1e-9)
}

fn polyline(svg: &mut String, points: impl Iterator<Item = (f64, f64)>, colour: &str) {
    let pts: Vec<String> = points.map(|(a, b)| format!("{a:.1},{b:.1}")).collect();
    let _ = writeln!(
        svg,
        r##"<polyline fill="none" stroke="{colour}" stroke-width="1.5" points="{}"/>"##,
        pts.join(" ")
    );
}

fn panel<F: Fn(&Sample) -> Option<f64>>(
    svg: &mut String,
    samples: &[Sample],
    end: f64,
    p: &Panel,
    title: &str,
    series: &[(&str, F)],
) {
    let _ = writeln!(
        svg,
        r##"<rect x="{LEFT}" y="{}" width="{WIDTH}" height="{}" fill="none" stroke="#444"/><text x="8" y="{}" font-size="12">{title}</text><text x="{}" y="{}" font-size="10" text-anchor="end">{:.2}</text><text x="{}" y="{}" font-size="10" text-anchor="end">{:.2}</text>"##,
        p.top,
        p.height,
        p.top - 4.0,
        LEFT - 4.0,
        p.top + 10.0,
        p.max,
        LEFT - 4.0,
        p.top + p.height,
        p.min
    );
    for (k, (label, f)) in series.iter().enumerate() {
        let c = COLOURS[k % COLOURS.len()];
        polyline(
            svg,
            samples
                .iter()
                .filter_map(|s| Some((x(s.time, end), p.y(f(s)?)))),
            c,
        );
        let _ = writeln!(
            svg,
            r##"<text x="{}" y="{}" font-size="11" fill="{c}">{label}</text>"##,
            LEFT + WIDTH + 8.0,
            p.top + 14.0 * (k as f64 + 1.0)
        );
    }
}

fn range(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = values.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
        (a.min(v), b.max(v))
    });
    if lo.is_finite() {
        (lo - 0.02, hi + 0.02)
    } else {
        (0.0, 1.0)
    }
}

/// The figure: state shading; ΔΓ per joint; the worker's pelvis position;
/// the robot's TCP path (world x, y, z).
pub fn svg(o: &Outcome) -> String {
    let s = &o.log.samples;
    let end = s.last().map_or(1.0, |l| l.time);
    let mut svg = String::new();
    let _ = writeln!(
        svg,
        r##"<svg xmlns="http://www.w3.org/2000/svg" width="1020" height="640" font-family="sans-serif"><rect width="100%" height="100%" fill="white"/>"##
    );
    for w in s.windows(2) {
        let _ = writeln!(
            svg,
            r##"<rect x="{:.1}" y="20" width="{:.1}" height="590" fill="{}"/>"##,
            x(w[0].time, end),
            x(w[1].time, end) - x(w[0].time, end) + 0.3,
            shade(w[0].state.phase)
        );
    }
    let ov = |j: usize| move |x: &Sample| x.overloading.map(|t| t[j].abs());
    let (_, hi) = range(
        s.iter()
            .filter_map(|x| x.overloading)
            .flat_map(|t| t.abs().iter().copied().collect::<Vec<_>>()),
    );
    let series: Vec<(&str, _)> = (0..J).map(|j| (JOINTS[j], ov(j))).collect();
    panel(
        &mut svg,
        s,
        end,
        &Panel {
            top: 40.0,
            height: 200.0,
            min: 0.0,
            max: hi,
        },
        "|ΔΓ| [N·m]",
        &series,
    );
    let pel = [("pelvis x", 0usize), ("pelvis y", 1)]
        .map(|(n, i)| (n, move |x: &Sample| Some(x.pelvis[i])));
    let (lo, hi) = range(s.iter().flat_map(|x| [x.pelvis.x, x.pelvis.y]));
    panel(
        &mut svg,
        s,
        end,
        &Panel {
            top: 280.0,
            height: 120.0,
            min: lo,
            max: hi,
        },
        "worker [m]",
        &pel,
    );
    let tcp = [("TCP x", 0usize), ("TCP y", 1), ("TCP z", 2)]
        .map(|(n, i)| (n, move |x: &Sample| Some(x.tcp[i])));
    let (lo, hi) = range(s.iter().flat_map(|x| [x.tcp.x, x.tcp.y, x.tcp.z]));
    panel(
        &mut svg,
        s,
        end,
        &Panel {
            top: 440.0,
            height: 160.0,
            min: lo,
            max: hi,
        },
        "robot TCP, world [m]",
        &tcp,
    );
    let phases = [
        Phase::Homing,
        Phase::PartPicking,
        Phase::CoManipulation,
        Phase::HandChange,
        Phase::Replanning,
        Phase::ReturningPart,
        Phase::Stopped,
    ];
    for (k, p) in phases.iter().enumerate() {
        let _ = writeln!(
            svg,
            r##"<rect x="{}" y="622" width="10" height="10" fill="{}" stroke="#888"/><text x="{}" y="631" font-size="10">{p:?}</text>"##,
            LEFT + 130.0 * k as f64,
            shade(*p),
            LEFT + 14.0 + 130.0 * k as f64
        );
    }
    let _ = writeln!(
        svg,
        r##"<text x="{}" y="14" font-size="12" text-anchor="middle">time 0 – {end:.1} s</text></svg>"##,
        LEFT + WIDTH / 2.0
    );
    svg
}
