//! gaitopt's KKT solver (`gaitopt::kkt`) against MUMPS on exactly the matrices Ipopt factorises
//! during a solve: the bench first solves a shipped problem (default `bg_2ms`) with the faer
//! solver and `GAITOPT_KKT_CAPTURE` set, so every matrix Ipopt hands over is written to
//! `target/kkt-capture/`; then it times, per matrix, the numeric factorisation and one solve
//! (both plain solves, as Ipopt calls them) and prints the
//! minimum and median over the matrices, with the inertia agreement and the backward errors.
//!
//! MUMPS is called through its C interface with the settings of Ipopt 3.11's defaults: symmetric
//! (SYM=2), ICNTL(6)=7 (automatic permutation/scaling), ICNTL(7)=7 (automatic ordering),
//! ICNTL(8)=77 (automatic scaling), ICNTL(10)=0 (no refinement), ICNTL(13)=1, ICNTL(14)=1000 (memory
//! percent), CNTL(1)=mumps_pivtol of the problem file (1e-6 in the shipped ones). Both analyse
//! once on the first matrix, as they do inside Ipopt.
//!
//! `cargo bench --features mumps-bench --bench kkt [-- NAME]` (the feature runs bindgen over
//! MUMPS's header, see `build.rs`).

#[allow(non_upper_case_globals, non_camel_case_types, non_snake_case, dead_code, clippy::all)]
mod mumps_sys {
    include!(concat!(env!("OUT_DIR"), "/mumps_bindings.rs"));
}

use std::path::{Path, PathBuf};
use std::time::Instant;

use gaitopt::ipopt::Nlp;
use gaitopt::kkt::{FactorOptions, NumericLdl, Pairing, SymbolicLdl};
use gaitopt::problem::Problem;
use gaitopt::solve::{prepare, solve, SolveOptions};

/// One captured matrix: order, 0-based triplets, values.
struct Matrix {
    n: usize,
    rows: Vec<usize>,
    cols: Vec<usize>,
    values: Vec<f64>,
}

fn read_matrix(path: &Path) -> Matrix {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut words = text.split_ascii_whitespace();
    let mut next = || words.next().unwrap_or_else(|| panic!("{}: truncated", path.display()));
    let n: usize = next().parse().unwrap();
    let nz: usize = next().parse().unwrap();
    let mut m =
        Matrix { n, rows: Vec::with_capacity(nz), cols: Vec::with_capacity(nz), values: Vec::with_capacity(nz) };
    for _ in 0..nz {
        m.rows.push(next().parse::<usize>().unwrap() - 1);
        m.cols.push(next().parse::<usize>().unwrap() - 1);
        m.values.push(next().parse().unwrap());
    }
    m
}

/// Solves the problem with the faer solver while capturing, and returns the matrices in order,
/// MUMPS's pivot tolerance of the problem file and the NLP's number of constraints.
fn capture(name: &str) -> (Vec<Matrix>, f64, usize) {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("target").join("kkt-capture");
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("problems").join(format!("{name}.json"));
    let mut json: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    json["linear_solver"] = "faer".into();
    json["ipopt"]["print_level"] = 0.into();
    let pivtol = json["ipopt"]["mumps_pivtol"].as_f64().unwrap_or(1e-6);
    let problem = Problem::from_json(&json.to_string(), &path).unwrap_or_else(|e| panic!("{e}"));
    std::env::set_var("GAITOPT_KKT_CAPTURE", &dir);
    let constraints = prepare(&problem, &SolveOptions::default()).unwrap_or_else(|e| panic!("{e}")).num_constraints();
    let solution = solve(&problem, &SolveOptions::default(), |_| true).unwrap_or_else(|e| panic!("{e}"));
    std::env::remove_var("GAITOPT_KKT_CAPTURE");
    println!("{name}: {} iterations with the faer solver ({})", solution.summary.iterations, solution.status);
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir).unwrap().map(|e| e.unwrap().path()).collect();
    files.sort();
    (files.iter().map(|f| read_matrix(f)).collect(), pivtol, constraints)
}

/// Normwise backward error |A x - b|_inf / (|A|_inf |x|_inf + |b|_inf) from the triplets.
fn backward_error(m: &Matrix, x: &[f64], b: &[f64]) -> f64 {
    let mut r = b.to_vec();
    let mut row_sum = vec![0.0f64; m.n];
    for ((&i, &j), &v) in m.rows.iter().zip(&m.cols).zip(&m.values) {
        r[i] -= v * x[j];
        row_sum[i] += v.abs();
        if i != j {
            r[j] -= v * x[i];
            row_sum[j] += v.abs();
        }
    }
    let amax = |v: &[f64]| v.iter().fold(0.0f64, |a, x| a.max(x.abs()));
    amax(&r) / (amax(&row_sum) * amax(x) + amax(b))
}

/// The minimum of a few timings of `f`, in seconds.
fn best_of(repeats: usize, mut f: impl FnMut()) -> f64 {
    (0..repeats)
        .map(|_| {
            let start = Instant::now();
            f();
            start.elapsed().as_secs_f64()
        })
        .fold(f64::INFINITY, f64::min)
}

/// MUMPS through its C interface, one instance, analysed once.
struct Mumps {
    id: Box<mumps_sys::DMUMPS_STRUC_C>,
    irn: Vec<i32>,
    jcn: Vec<i32>,
    a: Vec<f64>,
}

impl Mumps {
    fn new(first: &Matrix, pivtol: f64) -> Self {
        // SAFETY: an all-zero DMUMPS_STRUC_C is MUMPS's documented starting state before JOB=-1.
        let mut id: Box<mumps_sys::DMUMPS_STRUC_C> = Box::new(unsafe { std::mem::zeroed() });
        id.sym = 2;
        id.par = 1;
        id.comm_fortran = -987654; // USE_COMM_WORLD of the sequential dummy MPI
        id.job = -1;
        // SAFETY: the structure lives in a Box; MUMPS initialises it.
        unsafe { mumps_sys::dmumps_c(&mut *id) };
        for (k, v) in [(1, -1), (2, -1), (3, -1), (4, 0), (6, 7), (7, 7), (8, 77), (10, 0), (13, 1), (14, 1000)] {
            id.icntl[k - 1] = v;
        }
        id.cntl[0] = pivtol;
        let irn = first.rows.iter().map(|&i| i as i32 + 1).collect();
        let jcn = first.cols.iter().map(|&j| j as i32 + 1).collect();
        let mut mumps = Mumps { id, irn, jcn, a: first.values.clone() };
        mumps.id.n = first.n as i32;
        mumps.id.nnz = first.rows.len() as i64;
        mumps.id.irn = mumps.irn.as_mut_ptr();
        mumps.id.jcn = mumps.jcn.as_mut_ptr();
        mumps.id.a = mumps.a.as_mut_ptr();
        mumps.run(1);
        mumps
    }

    fn run(&mut self, job: i32) {
        self.id.job = job;
        // SAFETY: irn, jcn, a (and rhs when solving) point into live vectors of the right sizes.
        unsafe { mumps_sys::dmumps_c(&mut *self.id) };
        assert!(self.id.infog[0] >= 0, "MUMPS job {job} failed: INFOG(1) = {}", self.id.infog[0]);
    }

    /// Factorises `values`; returns the number of negative pivots (INFOG(12)).
    fn factor(&mut self, values: &[f64]) -> usize {
        self.a.copy_from_slice(values);
        self.id.a = self.a.as_mut_ptr();
        self.run(2);
        self.id.infog[11] as usize
    }

    fn solve(&mut self, rhs: &mut [f64]) {
        self.id.rhs = rhs.as_mut_ptr();
        self.id.nrhs = 1;
        self.id.lrhs = rhs.len() as i32;
        self.run(3);
    }
}

impl Drop for Mumps {
    fn drop(&mut self) {
        self.id.job = -2;
        // SAFETY: ends the instance created in `new`.
        unsafe { mumps_sys::dmumps_c(&mut *self.id) };
    }
}

fn summary(label: &str, mut seconds: Vec<f64>) {
    seconds.sort_by(f64::total_cmp);
    println!(
        "  {label:<34} min {:>7.3} ms  median {:>7.3} ms  total {:>8.1} ms",
        seconds[0] * 1e3,
        seconds[seconds.len() / 2] * 1e3,
        seconds.iter().sum::<f64>() * 1e3
    );
}

fn main() {
    let name = std::env::args().skip(1).find(|a| !a.starts_with('-')).unwrap_or_else(|| "bg_2ms".into());
    let (matrices, pivtol, constraints) = capture(&name);
    let first = &matrices[0];
    let nz_lower = SymbolicLdl::analyse(first.n, &first.rows, &first.cols, Pairing::None).unwrap().lower_entries();
    println!("{} matrices of order {}, {} lower-triangle entries", matrices.len(), first.n, nz_lower);

    // The adapter's settings: analysis with the first matrix's values, gaitopt's ma27_pivtol 1e-6,
    // no refinement inside the solver (Ipopt refines the full system; MUMPS has none either).
    let start = Instant::now();
    let symbolic = SymbolicLdl::analyse(
        first.n,
        &first.rows,
        &first.cols,
        Pairing::Constraints { values: &first.values, rows: constraints },
    )
    .unwrap();
    let faer_analysis = start.elapsed().as_secs_f64();
    println!(
        "  predicted L entries {}, flops {:.3e}, supernodes {}",
        symbolic.predicted_factor_entries(),
        symbolic.predicted_flops(),
        symbolic.supernodes()
    );
    let start = Instant::now();
    let mut mumps = Mumps::new(first, pivtol);
    let mumps_analysis = start.elapsed().as_secs_f64();
    println!("  analysis: faer {:.1} ms, MUMPS {:.1} ms", faer_analysis * 1e3, mumps_analysis * 1e3);

    let options = FactorOptions { pivot_threshold: 1e-6, ..Default::default() };
    let (mut ff, mut fs, mut mf, mut ms) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    let (mut inertia_agree, mut faer_worst, mut mumps_worst, mut entries, mut delays) = (0, 0.0f64, 0.0f64, 0, 0);
    // Each factorisation reuses the previous one's storage, as the solver does inside Ipopt.
    let mut numeric = NumericLdl::default();
    for m in &matrices {
        let rhs: Vec<f64> = (0..m.n).map(|i| ((i * 7919) % 13) as f64 - 6.0).collect();
        ff.push(best_of(3, || numeric = symbolic.refactor(&m.values, options, std::mem::take(&mut numeric))));
        entries += numeric.factor_entries();
        delays += numeric.delayed_pivots();
        let mut x = rhs.clone();
        fs.push(best_of(3, || {
            x.copy_from_slice(&rhs);
            numeric.solve(&symbolic, &mut x, 0, 0.0);
        }));
        faer_worst = faer_worst.max(backward_error(m, &x, &rhs));

        let mut negative = 0;
        mf.push(best_of(3, || negative = mumps.factor(&m.values)));
        let mut y = rhs.clone();
        ms.push(best_of(3, || {
            y.copy_from_slice(&rhs);
            mumps.solve(&mut y);
        }));
        mumps_worst = mumps_worst.max(backward_error(m, &y, &rhs));
        inertia_agree += usize::from(negative == numeric.inertia().negative);
    }
    summary("faer factorisation", ff);
    summary("MUMPS factorisation", mf);
    summary("faer solve", fs);
    summary("MUMPS solve", ms);
    println!(
        "  faer factor entries (mean) {}, delayed pivots (mean) {}; MUMPS INFOG(9) real space {}",
        entries / matrices.len(),
        delays / matrices.len(),
        mumps.id.infog[8]
    );
    println!(
        "  negative pivots agree on {inertia_agree} of {} matrices; worst backward error faer {faer_worst:.1e}, MUMPS {mumps_worst:.1e}",
        matrices.len()
    );
}
