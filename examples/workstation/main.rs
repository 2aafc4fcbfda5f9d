//! The closed-loop co-manipulation program (kim2019 with kim2021 §3): tool
//! detected → part picked → optimised hand-over → hand change → worker
//! moves → push → part returned, in real time on the simulated cell. It
//! prints the state transitions, the overloading torque per joint in the
//! initial and the optimised configuration, the manipulability capacity
//! reached, the controller's cost per cycle and the link statistics, and
//! writes an SVG figure like kim2019 Fig. 8.
//!
//! `cargo run --release -p ergo-examples --bin workstation [-- --subjects N] [--svg PATH]`

use ergo_examples::cell::{Outcome, run};
use ergo_examples::report::{self, JOINTS, decrease, first_handover};
use ergo_examples::scenario::Scenario;

struct Args {
    subjects: usize,
    svg: String,
}

fn args() -> Result<Args, String> {
    let mut a = Args {
        subjects: 1,
        svg: "workstation.svg".to_owned(),
    };
    let mut it = std::env::args().skip(1);
    while let Some(flag) = it.next() {
        match flag.as_str() {
            "--subjects" => {
                a.subjects = it
                    .next()
                    .and_then(|n| n.parse().ok())
                    .filter(|&n| n >= 1)
                    .ok_or("--subjects takes a whole number ≥ 1")?;
            }
            "--svg" => a.svg = it.next().ok_or("--svg takes a path")?,
            other => return Err(format!("unknown argument `{other}`")),
        }
    }
    Ok(a)
}

/// Mean and standard error of the mean.
fn mean_sem(v: &[f64]) -> (f64, f64) {
    let n = v.len() as f64;
    let mean = v.iter().sum::<f64>() / n;
    if v.len() < 2 {
        return (mean, 0.0);
    }
    let var = v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0);
    (mean, (var / n).sqrt())
}

fn summary(outcomes: &[(Scenario, Outcome)]) {
    println!(
        "\n{} subjects: decrease of |ΔΓ| from the initial to the optimised hand-over, mean ± s.e.m.",
        outcomes.len()
    );
    let rows: Vec<_> = outcomes
        .iter()
        .filter_map(|(_, o)| first_handover(o))
        .collect();
    for (j, n) in JOINTS.iter().enumerate() {
        let d: Vec<f64> = rows.iter().map(|(b, a, _)| decrease(b[j], a[j])).collect();
        let (m, s) = mean_sem(&d);
        println!("  {n:<10}{m:>8.1} ± {s:.1} %");
    }
    let d: Vec<f64> = rows
        .iter()
        .map(|(b, a, _)| decrease(b.abs().sum(), a.abs().sum()))
        .collect();
    let (m, s) = mean_sem(&d);
    println!(
        "  {:<10}{m:>8.1} ± {s:.1} %   (kim2019: 30 % on average over ten subjects)",
        "sum"
    );
    let c: Vec<f64> = rows.iter().map(|r| 100.0 * r.2).collect();
    let (m, s) = mean_sem(&c);
    println!("  manipulability capacity of the optimum: {m:.1} ± {s:.1} %");
    if rows.len() < outcomes.len() {
        println!(
            "  ({} runs never settled at an optimum)",
            outcomes.len() - rows.len()
        );
    }
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let a = args()?;
    let scenarios = if a.subjects == 1 {
        vec![Scenario::standard()]
    } else {
        Scenario::subjects(a.subjects)
    };
    let mut outcomes = Vec::new();
    for s in scenarios {
        println!(
            "\n=== subject {}: {:?}, {:.1} kg, {:.2} m; {:.1} kg polisher; {:.0} s in real time ===",
            s.subject, s.sex, s.mass, s.anthropometry.stature, s.tool_mass, s.timeline.end
        );
        let o = run(&s)?;
        report::print(&o);
        outcomes.push((s, o));
    }
    if outcomes.len() > 1 {
        summary(&outcomes);
    }
    if let Some((_, o)) = outcomes.first() {
        std::fs::write(&a.svg, report::svg(o))?;
        println!("\nfigure written to {}", a.svg);
    }
    Ok(())
}
