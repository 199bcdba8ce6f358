//! The volume fill of a shelled swimmer mesh, measured against another mesher's (docs/methods/meshing.md,
//! "What a Delaunay fill would save"; the records in docs/records/volume-fill/).
//!
//! `cargo run --release --example volume_fill -- carve CASE OUT.msh` writes the carved part of the
//! case's mesh (everything outside the shell's offset tube) as gmsh MSH 4.1, for
//! `docs/records/volume-fill/delaunay_packing.py`, which fills the same boundary with gmsh.
//!
//! `cargo run --release --example volume_fill -- swim CASE CARVED.msh` reads a carved part (this
//! mesher's, or gmsh's fill of the same boundary), sweeps the shell onto it with the mesher's own
//! passes (`swimmer::shell_on_carved`: sweep, polish, filament slides, straightening of inverted
//! curved elements) and solves the free-swimming problem on the result (the tail at the case's
//! phase), so that two fills compare like with like.
use meshing::shell::offset_tube;
use meshing::swimmer::{carved_part_sizes, shell_on_carved, swimmer_mesh};

fn main() {
    let a: Vec<String> = std::env::args().skip(1).collect();
    if a.len() != 3 || !["carve", "swim"].contains(&a[0].as_str()) {
        eprintln!("usage: volume_fill (carve|swim) CASE.toml FILE.msh");
        std::process::exit(2);
    }
    let case = helisim::case::Case::load(std::path::Path::new(&a[1])).unwrap_or_else(|e| panic!("{e}"));
    let d = helisim::swimming::domain(&case);
    let chi = case.tail.helix().handedness().chi();
    let sizes = helisim::swimming::mesh_sizes(&case);
    let shell = sizes.shell.expect("a helical tube with its shell (the default)");
    let offset = offset_tube(&d, shell).unwrap();
    if a[0] == "carve" {
        let outer = carved_part_sizes(&offset, &sizes, d.filament_radius).unwrap();
        let (m, r) = swimmer_mesh(&offset.domain, &outer).unwrap();
        println!(
            "carved part: {} tets, ratio {}, offset tube size {:.4}, dihedral {:.2}..{:.2}",
            r.quality.tets, offset.ratio, outer.tail, r.quality.min_dihedral, r.quality.max_dihedral
        );
        std::fs::write(&a[2], meshing::io::gmsh::write_msh(&m)).unwrap();
        return;
    }
    // Unchecked: another mesher's flat elements on a curved boundary can invert, and
    // `shell_on_carved` straightens those as the mesher does its own.
    let carved = meshing::io::gmsh::read_msh_unchecked(&std::fs::read_to_string(&a[2]).unwrap()).unwrap();
    carved.check_topology().unwrap();
    let cq = carved.quality();
    let (mesh, stats) = shell_on_carved(&carved, &offset, &d, shell.layers).unwrap();
    mesh.check_topology().unwrap();
    let q = mesh.quality();
    let fs = helisim::swimming::free_swimming(&mesh, chi).unwrap();
    println!(
        "{}: carved {} tets ({:.2}..{:.2} deg, curved Jacobian ratio as read {:.3}), shell {} tets, total {} tets, \
         {} DOFs, dihedral {:.2}..{:.2}, min curved Jacobian ratio {:.3}, volume {:.6}, tail area {:.6}; \
         U* {:.6e} Omega* {:.6e} Q* {:.6e}; refinement steps {:?}",
        a[2],
        cq.tets,
        cq.min_dihedral,
        cq.max_dihedral,
        cq.min_jacobian_ratio,
        stats.tets,
        q.tets,
        fs.dofs.0,
        q.min_dihedral,
        q.max_dihedral,
        q.min_jacobian_ratio,
        mesh.volume(),
        mesh.area(meshing::mesh::markers::TAIL),
        fs.u_star,
        fs.omega_star,
        fs.q_star,
        fs.solves.iter().map(|s| s.0).collect::<Vec<_>>()
    );
}
