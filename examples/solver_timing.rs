//! Timing of assembly, factorisation and solve on the sphere-in-tube mesh (a/R = 0.3, closed
//! ends at +-4R), and its drag factor K. `cargo run --release --example solver_timing -- N LAYERS`;
//! `ORDERING=amd` for faer's AMD; `PRECISION=double` for a double-precision factor; `EXPORT=file.mtx` writes the factorised matrix for
//! `benches/pardiso_compare.py`.
use helisim::fem::stokes::Loads;
use helisim::fem::Stokes;
use meshing::mesh::markers;
fn main() {
    let args: Vec<usize> = std::env::args().skip(1).map(|a| a.parse().unwrap()).collect();
    let (n, layers) = (args.first().copied().unwrap_or(6), args.get(1).copied().unwrap_or(12));
    let t = std::time::Instant::now();
    let mesh = meshing::structured::sphere_in_closed_tube(0.3, 1.0, 4.0, n, layers).unwrap();
    let t_mesh = t.elapsed().as_secs_f64();
    let ordering = if std::env::var("ORDERING").as_deref() == Ok("amd") {
        helisim::fem::ordering::Ordering::Amd
    } else {
        Default::default()
    };
    let precision = if std::env::var("PRECISION").as_deref() == Ok("double") {
        helisim::fem::solver::FactorPrecision::Double
    } else {
        Default::default()
    };
    let s = Stokes::with_solver(&mesh, 1.0, &[markers::WALL, markers::BODY], true, ordering, precision).unwrap();
    let t1 = std::time::Instant::now();
    let sol = s
        .solve(&Loads {
            dirichlet: &|m, _| if m == markers::BODY { [1.0, 0.0, 0.0] } else { [0.0; 3] },
            traction: &[],
            body_force: None,
        })
        .unwrap();
    let t_solve = t1.elapsed().as_secs_f64();
    if let Ok(path) = std::env::var("EXPORT") {
        // Lower triangle of the factorised matrix, Matrix Market symmetric, for an independent
        // solver (docs/performance.md compares with MKL PARDISO through pypardiso).
        use std::io::Write;
        let block = s.factorised_block();
        let lower = block.entries().count();
        let mut f = std::io::BufWriter::new(std::fs::File::create(&path).unwrap());
        writeln!(f, "%%MatrixMarket matrix coordinate real symmetric\n{} {} {}", block.dim(), block.dim(), lower)
            .unwrap();
        for (i, j, v) in block.entries() {
            writeln!(f, "{} {} {:e}", i + 1, j + 1, v).unwrap();
        }
    }
    // The drag of the same run against Haberman-Sayre (docs/methods/fem.md quotes these).
    let drag = 6.0 * std::f64::consts::PI * 0.3;
    let (fr, _) = s.reaction(&sol, markers::BODY, [0.0; 3]);
    let (ft, _) = s.traction_integral(&sol, markers::BODY, [0.0; 3]);
    println!(
        "K reaction {:.4}, K traction {:.4}, Haberman-Sayre {:.4}",
        -fr[0] / drag,
        -ft[0] / drag,
        helisim::validation::haberman_sayre(0.3)
    );
    println!("tets {} dofs {} free {} nnz {} | mesh {t_mesh:.2}s assembly {:.2}s factor {:.2}s solve {t_solve:.2}s (refinements {}, residual {:.1e})",
        mesh.tets.len(), s.dofs().len(), s.free_dofs(), s.matrix_nnz(), s.timings.0, s.timings.1, sol.stats.refinements, sol.stats.residual);
}
