//! The closed-loop co-manipulation program (kim2019 with kim2021 §3): tool
//! detected → part picked → optimised hand-over → hand change → worker
//! moves → push → part returned, on the simulated cell, in real time over
//! real UDP or (`--virtual-time`) as fast as the machine allows. It prints
//! the state transitions, the overloading torque per joint in the initial
//! and the optimised configuration, the manipulability capacity reached,
//! the cell's cost per cycle and the link statistics, and writes an SVG
//! figure like kim2019 Fig. 8.

use std::path::PathBuf;

use ergo_cell::record;
use ergo_examples::outcome::Outcome;
use ergo_examples::report::{self, JOINTS, decrease, first_handover};
use ergo_examples::scenario::Scenario;
use ergo_examples::{real_time, virtual_time};

const HELP: &str = "\
workstation: the closed-loop co-manipulation cell of kim2019 with the posture optimisation of
kim2021, on hal-sim's simulated KUKA LBR (FRI 2.7), Xsens suit (MVN) and SoftHand (CANopen).

usage: workstation [--virtual-time] [--subjects N] [--fri-period MS] [--svg PATH] [--record PATH]

  --virtual-time  step the simulators in virtual time (no threads, no sockets, no sleeps):
                  deterministic, as fast as the machine allows; default: real time over UDP
  --subjects N    run N simulated subjects (kim2019's spread of body sizes) and report
                  mean ± s.e.m.; default 1 (the 75 kg, 1.80 m subject)
  --fri-period MS the LBR's FRI send period, 1-10 ms; default 2 (kim2019's 500 Hz)
  --svg PATH      write the figure (kim2019 Fig. 8 style) of the first run; default workstation.svg
  --record PATH   write the first run's cycle inputs, one ergo_cell::record per FRI cycle
  -h, --help      print this help
";

struct Args {
    virtual_time: bool,
    subjects: usize,
    fri_period_ms: u32,
    svg: PathBuf,
    record: Option<PathBuf>,
}

fn args() -> Result<Option<Args>, String> {
    let mut a = Args {
        virtual_time: false,
        subjects: 1,
        fri_period_ms: ergo_examples::world::PERIOD_MS,
        svg: PathBuf::from("workstation.svg"),
        record: None,
    };
    let mut it = std::env::args().skip(1);
    while let Some(flag) = it.next() {
        match flag.as_str() {
            "-h" | "--help" => return Ok(None),
            "--virtual-time" => a.virtual_time = true,
            "--subjects" => {
                a.subjects = it
                    .next()
                    .and_then(|n| n.parse().ok())
                    .filter(|&n| n >= 1)
                    .ok_or("--subjects takes a whole number ≥ 1")?;
            }
            "--fri-period" => {
                a.fri_period_ms = it
                    .next()
                    .and_then(|n| n.parse().ok())
                    .filter(|n| (1..=10).contains(n))
                    .ok_or("--fri-period takes a whole number of milliseconds, 1-10")?;
            }
            "--svg" => a.svg = it.next().ok_or("--svg takes a path")?.into(),
            "--record" => a.record = Some(it.next().ok_or("--record takes a path")?.into()),
            other => return Err(format!("unknown argument `{other}` (see --help)")),
        }
    }
    Ok(Some(a))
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
    let Some(a) = args()? else {
        print!("{HELP}");
        return Ok(());
    };
    let scenarios = if a.subjects == 1 {
        vec![Scenario::standard()]
    } else {
        Scenario::subjects(a.subjects)
    };
    let mut outcomes = Vec::new();
    for mut s in scenarios {
        s.fri_period_ms = a.fri_period_ms;
        let clock = if a.virtual_time {
            "in virtual time"
        } else {
            "in real time"
        };
        println!(
            "\n=== subject {}: {:?}, {:.1} kg, {:.2} m; {:.1} kg polisher; {:.0} s {clock} ===",
            s.subject, s.sex, s.mass, s.anthropometry.stature, s.tool_mass, s.timeline.end
        );
        let o = if a.virtual_time {
            virtual_time::run(&s)?
        } else {
            real_time::run(&s)?
        };
        report::print(&o, a.virtual_time);
        outcomes.push((s, o));
    }
    if outcomes.len() > 1 {
        summary(&outcomes);
    }
    if let Some((_, o)) = outcomes.first() {
        std::fs::write(&a.svg, report::svg(o))?;
        println!("\nfigure written to {}", a.svg.display());
        if let Some(path) = &a.record {
            let bytes: Vec<u8> = o.log.inputs.iter().flat_map(record::encode).collect();
            std::fs::write(path, bytes)?;
            println!(
                "{} cycle inputs recorded to {}",
                o.log.inputs.len(),
                path.display()
            );
        }
    }
    Ok(())
}
