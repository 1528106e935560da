//! The authors' FROST libraries imported: the layout against FROST's own parse, the coordinate
//! map against the model's kinematics, their cost against their CostValue, and the import's files.

use std::path::{Path, PathBuf};

use gaitopt::frost::library::{Library, Stride};

fn data(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/authors").join(name)
}

/// The largest difference between two strides, entry by entry (durations for the times).
fn largest_difference(a: &Stride, b: &Stride) -> f64 {
    let mut worst = 0.0f64;
    let mut diff = |x: &[f64], y: &[f64]| {
        assert_eq!(x.len(), y.len());
        for (u, v) in x.iter().zip(y) {
            worst = worst.max((u - v).abs());
        }
    };
    for (p, q) in a.phases.iter().zip(&b.phases) {
        diff(&[p.duration()], &[q.duration()]);
        for (rows_p, rows_q) in [(&p.x, &q.x), (&p.dx, &q.dx), (&p.ddx, &q.ddx), (&p.u, &q.u)] {
            assert_eq!(rows_p.len(), rows_q.len());
            for (u, v) in rows_p.iter().zip(rows_q) {
                diff(u, v);
            }
        }
        for (fp, fq) in p.forces.iter().zip(&q.forces) {
            diff(&fp.concat(), &fq.concat());
        }
        diff(&p.foot_positions.concat(), &q.foot_positions.concat());
        diff(&p.atime, &q.atime);
        diff(&p.ptime, &q.ptime);
    }
    for (j, k) in a.jumps.iter().zip(&b.jumps) {
        for (u, v) in [(&j.x, &k.x), (&j.dx, &k.dx), (&j.xn, &k.xn), (&j.dxn, &k.dxn)] {
            diff(u, v);
        }
        diff(&j.impulses.concat(), &k.impulses.concat());
    }
    worst
}

#[test]
fn unpacking_sol_reproduces_frosts_own_parse_on_the_nominal_libraries() {
    for (file, gait, speeds) in
        [("PF_GaitLibrary.mat", "PF", 47), ("BE_GaitLibrary.mat", "BE", 32), ("B0_GaitLibrary.mat", "B0", 15)]
    {
        let library = Library::read(&data(file), gait).unwrap();
        assert_eq!(library.entries.len(), speeds, "{file}");
        for entry in &library.entries {
            let recorded = entry.recorded.as_ref().unwrap_or_else(|| panic!("{file} {}: no gait", entry.field));
            // `gait` is `sol` parsed by FROST: the same numbers (durations from `tspan` to rounding).
            let worst = largest_difference(&entry.stride, recorded);
            assert!(worst <= 1e-12, "{file} {}: differs by {worst:e}", entry.field);
        }
    }
}
