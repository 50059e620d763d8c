//! The kernel against its limits, in one run: the cost of a force evaluation inside the
//! integrator for one J2 orbit (5 periods of r = 7400 km, i = 69.8 deg, at the tolerance that
//! keeps the final position within 1 mm of a Gauss-in-u truth at 1e-13, see
//! `tests/forms.rs`), in each form, against the same Runge-Kutta-Nyström loop written in
//! plain C (`benches/c/rkn_j2.c`, built here with gcc), and the paper's formations per second
//! on one core. Each ratio is printed against its target.
//!
//! Two measures: wall time (median of 7 batches, interleaved with the C loop so that both see
//! the same load) and, when valgrind is installed, instruction counts from
//! `valgrind --tool=callgrind` (the difference between 11 runs and 1 run, divided by 10 runs'
//! evaluations), which do not depend on the machine's load.
//!
//! Run with `cargo bench -p sailform-core --bench kernel` (about 30 s); `-- --quick` skips
//! valgrind.

use sailform_core::Body;
use sailform_core::OrbitElements;
use sailform_core::control::NoSail;
use sailform_core::dynamics::{
    Dynamics, Environment, propagate_cowell, propagate_cowell_nystrom, propagate_gauss_t,
    propagate_gauss_u,
};
use sailform_core::formation::{Formation, Sampling, Strategy, simulate_all_sampled};
use sailform_core::integrators::Settings;
use sailform_core::perturbations::{Force, J2};
use sailform_core::scenario::Scenario;
use std::f64::consts::PI;
use std::hint::black_box;
use std::path::PathBuf;
use std::process::Command;
use std::sync::OnceLock;
use std::time::Instant;

/// The orbit of the C loop and of the Python benchmark's peer comparison.
fn orbit() -> OrbitElements {
    OrbitElements::circular(147.8f64.to_radians(), 69.8f64.to_radians(), 7.4e6, 0.0)
        .expect("a valid orbit")
}

fn settings(tol: f64) -> Settings {
    Settings {
        rtol: tol,
        atol: tol,
        ..Settings::default()
    }
}

/// One kernel configuration: a name, the tolerance at which it meets 1 mm, and a run that
/// returns the evaluations (and steps).
struct Case {
    name: &'static str,
    tol: f64,
    target_ns: f64,
}

const CASES: [Case; 4] = [
    Case {
        name: "cowell_rkn",
        tol: 3.162_277_660_168_379_4e-10,
        target_ns: 40.0,
    },
    Case {
        name: "cowell_dop853",
        tol: 1e-11,
        target_ns: 40.0,
    },
    Case {
        name: "gauss_t",
        tol: 3.162_277_660_168_379_4e-11,
        target_ns: 80.0,
    },
    Case {
        name: "gauss_u",
        tol: 3.162_277_660_168_379_4e-11,
        target_ns: 80.0,
    },
];

/// Runs case `name` once: (evaluations, steps).
fn run_case(name: &str, tol: f64) -> (u64, u64) {
    let el = orbit();
    let env = Environment {
        body: Body::EARTH,
        ..Environment::paper(0.0)
    };
    let forces = [Force::J2(J2 { body: env.body })];
    let dynamics = Dynamics {
        env: &env,
        forces: &forces,
        control: &NoSail,
    };
    let t_end = 5.0 * env.body.period(el.a());
    let s = settings(tol);
    let end = match name {
        "cowell_rkn" => propagate_cowell_nystrom(&env.body, true, &el, 0.0, t_end, &s, |_| {}),
        "cowell_dop853" => propagate_cowell(&dynamics, &el, 0.0, t_end, &s, |_| {}),
        "gauss_t" => propagate_gauss_t(&dynamics, &el, 0.0, t_end, &s, |_| {}),
        "gauss_u" => propagate_gauss_u(&dynamics, &el, 0.0, 10.0 * PI, &s, |_| {}),
        other => panic!("unknown case {other}"),
    }
    .expect("propagation");
    black_box(end.state);
    (end.stats.n_evals, end.stats.n_accepted)
}

/// The paper's formation at tolerance 1e-10, read once (a sweep reads each scenario once
/// too, but that is not the simulation's cost).
fn paper_formation() -> &'static Formation {
    static F: OnceLock<Formation> = OnceLock::new();
    F.get_or_init(|| {
        let mut f = Scenario::paper().resolve().expect("paper").formation;
        f.integrator.rtol = 1e-10;
        f.integrator.atol = 1e-10;
        f
    })
}

/// The paper's 5-period formation (kept design) at tolerance 1e-10, no trajectory kept,
/// sampled on the grid or at the nodes only.
fn run_formation(sampling: Sampling) -> u64 {
    let f = paper_formation();
    let runs = simulate_all_sampled(f, &[Strategy::Kept], sampling, false, &mut |_| true)
        .expect("simulate");
    let m = &runs[0].metrics;
    black_box(m.equal_u.mean_change_per_period);
    m.chief_stats.n_evals + m.deputy_stats.n_evals
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// Seconds per call of `f`: the median of 7 batches of `n` calls.
fn time_it(n: usize, mut f: impl FnMut()) -> f64 {
    f();
    let v = (0..7)
        .map(|_| {
            let t = Instant::now();
            for _ in 0..n {
                f();
            }
            t.elapsed().as_secs_f64() / n as f64
        })
        .collect();
    median(v)
}

/// Builds the C loop; None (with the reason printed) if gcc is missing.
fn build_c() -> Option<PathBuf> {
    let src = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../benches/c/rkn_j2.c");
    let exe = std::env::temp_dir().join(format!("sailform_rkn_j2_{}", std::process::id()));
    let out = Command::new("gcc")
        .args(["-O3", "-march=native", "-o"])
        .arg(&exe)
        .arg(&src)
        .arg("-lm")
        .output();
    match out {
        Ok(o) if o.status.success() => Some(exe),
        Ok(o) => {
            println!("gcc failed: {}", String::from_utf8_lossy(&o.stderr));
            None
        }
        Err(e) => {
            println!("no C comparison (gcc: {e})");
            None
        }
    }
}

/// The C loop's (evals, steps, seconds per run) at `tol` over `repeats` runs.
fn run_c(exe: &PathBuf, tol: f64, repeats: usize) -> (u64, u64, f64) {
    let o = Command::new(exe)
        .args([format!("{tol:e}"), repeats.to_string()])
        .output()
        .expect("the C loop runs");
    let text = String::from_utf8_lossy(&o.stdout);
    let f: Vec<&str> = text.split_whitespace().collect();
    (
        f[0].parse().expect("evals"),
        f[1].parse().expect("steps"),
        f[2].parse().expect("time"),
    )
}

/// Instructions counted by callgrind for `cmd args`, or None without valgrind.
fn callgrind(cmd: &std::path::Path, args: &[String]) -> Option<f64> {
    let o = Command::new("valgrind")
        .args(["--tool=callgrind", "--callgrind-out-file=/dev/null"])
        .arg(cmd)
        .args(args)
        .output()
        .ok()?;
    let err = String::from_utf8_lossy(&o.stderr);
    let line = err.lines().find(|l| l.contains("Collected :"))?;
    line.split(':').nth(1)?.trim().parse().ok()
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    // Child mode for callgrind: `kernel --count NAME N` runs case NAME N times.
    if let Some(i) = args.iter().position(|a| a == "--count") {
        let name = &args[i + 1];
        let n: usize = args[i + 2].parse().expect("a count");
        for _ in 0..n {
            if name == "formation" {
                run_formation(Sampling::Grid);
            } else if name == "formation_nodes" {
                run_formation(Sampling::Nodes);
            } else {
                let tol = CASES.iter().find(|c| c.name == name).expect("a case").tol;
                run_case(name, tol);
            }
        }
        return;
    }
    let quick = args.iter().any(|a| a == "--quick");
    if args.iter().any(|a| a == "--list") {
        return;
    }
    println!("One J2 orbit, 5 periods, at the tolerance of a 1 mm final error (tests/forms.rs):");
    let exe = build_c();
    let c_tol = CASES[0].tol;
    println!(
        "{:<14} {:>8} {:>6} {:>6} {:>10} {:>9} {:>8} {:>10}",
        "form", "tol", "steps", "evals", "per run", "ns/eval", "target", "vs C loop"
    );
    let mut c_ns = None;
    for case in &CASES {
        let (evals, steps) = run_case(case.name, case.tol);
        let n = (20_000_000 / evals.max(1)) as usize;
        let t = time_it(n.clamp(10, 2000), || {
            run_case(case.name, case.tol);
        });
        let ns = t / evals as f64 * 1e9;
        // Every form against the C loop's cost per evaluation, measured right after the
        // first case so that both see about the same load.
        if let (Some(exe), None) = (&exe, c_ns) {
            let (ce, _, ct) = run_c(exe, c_tol, 2000);
            c_ns = Some((ct / ce as f64 * 1e9, ce, ct));
        }
        let vs_c = c_ns.map_or_else(String::new, |(cns, _, _)| format!("{:.2}x", ns / cns));
        let verdict = if ns <= case.target_ns {
            "met"
        } else {
            "MISSED"
        };
        println!(
            "{:<14} {:>8.1e} {:>6} {:>6} {:>7.1} us {:>9.1} {:>5.0} ns {:>10}  {verdict}",
            case.name,
            case.tol,
            steps,
            evals,
            t * 1e6,
            ns,
            case.target_ns,
            vs_c
        );
    }
    if let Some((cns, ce, ct)) = c_ns {
        println!(
            "C loop (benches/c/rkn_j2.c, gcc -O3 -march=native), same method and tolerance: \
             {ce} evals, {:.1} us per run, {cns:.1} ns/eval",
            ct * 1e6
        );
    }
    for (sampling, what) in [
        (Sampling::Grid, "72 samples/rev"),
        (Sampling::Nodes, "nodes only   "),
    ] {
        let ev = run_formation(sampling);
        let tf = time_it(200, || {
            run_formation(sampling);
        });
        let verdict = if 1.0 / tf >= 5000.0 { "met" } else { "MISSED" };
        println!(
            "paper formation, 5 periods, kept, tol 1e-10, {what}: {:5.0} us, {ev} evals: \
             {:5.0} formations per second per core (target >= 5000) {verdict}",
            tf * 1e6,
            1.0 / tf
        );
    }
    println!("(wall times: affected by the machine's load; the instruction counts below are not)");
    if !quick {
        count_instructions(exe.as_ref(), c_tol);
    }
    if let Some(exe) = exe {
        let _ = std::fs::remove_file(exe);
    }
}

/// The instruction counts of every case, of the C loop and of one formation.
fn count_instructions(exe: Option<&PathBuf>, c_tol: f64) {
    let me = std::env::current_exe().expect("the bench's path");
    let count =
        |name: &str, n: usize| callgrind(&me, &["--count".into(), name.into(), n.to_string()]);
    println!("\nInstructions per evaluation (valgrind --tool=callgrind, 11 runs minus 1 run):");
    let mut rust_rkn = None;
    for case in &CASES {
        let (evals, _) = run_case(case.name, case.tol);
        let (Some(a), Some(b)) = (count(case.name, 1), count(case.name, 11)) else {
            println!("valgrind is not available: no instruction counts");
            return;
        };
        let per = (b - a) / (10.0 * evals as f64);
        if case.name == "cowell_rkn" {
            rust_rkn = Some(per);
        }
        println!("  {:<14} {per:8.0} instructions/eval", case.name);
    }
    if let Some(exe) = exe {
        let args = |n: usize| vec![format!("{c_tol:e}"), n.to_string()];
        if let (Some(a), Some(b)) = (callgrind(exe, &args(0)), callgrind(exe, &args(10))) {
            let (ce, _, _) = run_c(exe, c_tol, 0);
            let per = (b - a) / (10.0 * ce as f64);
            print!("  {:<14} {per:8.0} instructions/eval", "C loop (rkn)");
            if let Some(r) = rust_rkn {
                print!(
                    "  (sailform cowell_rkn / C: {:.2}x, target <= 1.3x)",
                    r / per
                );
            }
            println!();
        }
    }
    for name in ["formation", "formation_nodes"] {
        if let (Some(a), Some(b)) = (count(name, 1), count(name, 3)) {
            println!(
                "  paper {name} (kept, tol 1e-10): {:.0} instructions per run",
                (b - a) / 2.0
            );
        }
    }
}
