//! The swimmer mesher on representative thesis robots: A1 (long wave), B3, D6 (six waves, the
//! hardest), on the channel axis and 0.4 off it, at the standard preset, and B2 at the coarse
//! one (the full sweep, both presets, is `cargo test --release swimmer_mesh_full_sweep --
//! --ignored --nocapture`).

use helisim::case::{Case, MeshPreset};
use helisim::swimming::{domain, mesh_sizes};
use meshing::mesh::markers;
use meshing::swimmer::{swimmer_mesh, MeshReport, REFILL_ABOVE};

use crate::util::load;

fn mesh(case: &Case) -> (meshing::TetMesh, MeshReport) {
    swimmer_mesh(&domain(case), &mesh_sizes(case)).unwrap_or_else(|e| panic!("{}: {e}", case.case.name))
}

/// Validity (asserted) and the mesher's targets (returned as the list of misses).
fn check(label: &str, m: &meshing::TetMesh, r: &MeshReport) -> Vec<String> {
    let q = &r.quality;
    let [ev, et, eb] = r.errors();
    println!(
        "{label}: {} tets, {} TH DOFs, dihedral {:.2}..{:.2}, min Jacobian ratio {:.3}, errors volume {ev:+.2e} \
         tail {et:+.2e} body {eb:+.2e}, {:.1} edges around, {} flips, {:.1} s",
        q.tets,
        r.taylor_hood_dofs,
        q.min_dihedral,
        q.max_dihedral,
        q.min_jacobian_ratio,
        r.tail_edges_around,
        r.flips.flips_23 + r.flips.edge_removals,
        r.seconds
    );
    m.check_topology().unwrap_or_else(|e| panic!("{label}: {e}"));
    for marker in [markers::WALL, markers::INLET, markers::OUTLET, markers::BODY, markers::TAIL] {
        assert!(m.faces.iter().any(|f| f.marker == marker), "{label}: no face with marker {marker}");
    }
    assert!(q.min_jacobian_ratio > 0.0, "{label}: curved element inverted ({})", q.min_jacobian_ratio);
    let orphans = meshing::carving::closed_elements::vertices_without_interior_node(m);
    assert!(orphans.is_empty(), "{label}: pressure vertices with every node on the boundary: {orphans:?}");
    // The mesher's targets: volume 0.3 %, tail area 0.5 %, body area 0.3 %, dihedral angles
    // 8..165 degrees.
    r.target_misses().into_iter().map(|m| format!("{label}: {m}")).collect()
}

/// Sort a mesh's target misses: the mesher's targets are for the helical tube and the straight
/// cylinder, which are asserted; the sheared cylinder (the thesis' travelling-wave shape, not one
/// of the target forms) must be valid (asserted in [`check`]) and its misses are reported. Its tail
/// area is erratic in the size (B3: -0.09 % at tail size 0.0975, -1.05 % at 0.09; docs/methods/meshing.md).
fn file_misses(case: &Case, missed: Vec<String>, misses: &mut Vec<String>, reported: &mut Vec<String>) {
    if case.solver.tail_model == helisim::case::TailModel::TravellingWave {
        reported.extend(missed);
    } else {
        misses.extend(missed);
    }
}

fn representative() -> Vec<(String, Case)> {
    let mut out = Vec::new();
    for (set, robot) in [("channel1-center", "A1"), ("channel1-center", "B3"), ("channel1-experiment", "D6")] {
        // The standard preset, for which the mesher's targets are claimed (at the coarse one the 55
        // case files meet them too, A2 off the axis at -0.45 %, but A1
        // moved off the axis, which is no case file, misses the tail area: -0.57 %).
        let mut c = load(set, robot);
        c.mesh.preset = MeshPreset::Standard;
        out.push((format!("{robot} center"), c.clone()));
        c.placement.offset = 0.4;
        out.push((format!("{robot} off-center"), c));
    }
    // The other tail forms: the thesis' sheared cylinder (travelling-wave model) and the straight
    // reference cylinder of the ALE method.
    let mut c = load("channel1-center", "B3");
    c.mesh.preset = MeshPreset::Standard;
    c.solver.tail_model = helisim::case::TailModel::TravellingWave;
    out.push(("B3 sheared (travelling wave)".into(), c.clone()));
    c.solver.tail_model = helisim::case::TailModel::RigidHelix;
    c.mesh.tail_form = helisim::case::TailForm::Straight;
    out.push(("B3 straight".into(), c.clone()));
    // Off the axis too: there the grid's z planes must run through the swimmer's axis, or the
    // thin cylinder is carved into rows of wide chords (tail area +1.3 % before; docs/methods/meshing.md).
    c.placement.offset = 0.4;
    out.push(("B3 straight off-center".into(), c));
    // The isotropic mesh down to the filament, which `mesh.shell = false` asks for.
    let mut c = load("channel1-center", "B3");
    c.mesh.preset = MeshPreset::Standard;
    c.mesh.shell = Some(false);
    out.push(("B3 isotropic".into(), c));
    // A coarse helix: where a curved face is too curved for its element, its mid-nodes must be
    // pulled towards the chords only as far as needed. Put onto the chords, the neighbouring thin
    // faces folded and B2's tail area came out +1.37 % (docs/methods/meshing.md, "Pulled, not
    // straightened"); now +0.16 %.
    let mut c = load("channel1-center", "B2");
    c.mesh.preset = MeshPreset::Coarse;
    out.push(("B2 coarse".into(), c));
    out
}

#[test]
fn swimmer_meshes_are_watertight_valid_and_accurate() {
    let (mut misses, mut reported) = (Vec::new(), Vec::new());
    for (label, case) in representative() {
        let (m, r) = mesh(&case);
        file_misses(&case, check(&label, &m, &r), &mut misses, &mut reported);
        // The economy fill: the standard preset's shelled meshes within the element budget. D6
        // would have 150 280 (center) without it and is refilled; B3 (94 747) is not touched.
        let sizes = mesh_sizes(&case);
        if case.mesh.preset == MeshPreset::Standard && sizes.shell.is_some() {
            assert!(r.quality.tets <= REFILL_ABOVE, "{label}: {} tetrahedra", r.quality.tets);
            if label.starts_with("D6") {
                assert!(r.refill.is_some(), "{label}: not refilled, this no longer guards the economy fill");
            }
            if label.starts_with("B3") || label.starts_with("A1") {
                assert!(r.refill.is_none(), "{label}: refilled under the budget");
            }
        }
    }
    println!("sheared-cylinder meshes off the targets ({}):\n{}", reported.len(), reported.join("\n"));
    assert!(misses.is_empty(), "targets missed:\n{}", misses.join("\n"));
}

/// The economy fill gives way to the angle targets: D6 with a shell of ratio 3 (2 layers, size
/// factor 1) passes the budget, and refilled its shell kept elements of 5.96 degrees (the
/// refilled carved part changes the offset tube's flips and slides). The mesher remakes such a
/// mesh without the refill on the same lattice and says so (126 236 tetrahedra, 10.00..161.22).
#[test]
fn a_refilled_mesh_outside_the_angles_is_remade_without_the_refill() {
    let mut c = load("channel1-experiment", "D6");
    c.mesh.preset = MeshPreset::Standard;
    (c.mesh.shell_ratio, c.mesh.shell_layers, c.mesh.shell_size) = (Some(3.0), Some(2), 1.0);
    let (m, r) = mesh(&c);
    let misses = check("D6 with a shell of ratio 3", &m, &r);
    assert!(misses.is_empty(), "targets missed:\n{}", misses.join("\n"));
    assert!(r.refill_dropped && r.refill.is_none(), "refill kept: {:?}", r.refill);
    assert!(r.quality.tets > REFILL_ABOVE, "within the budget unrefilled: this no longer guards the fallback");
}

/// Off the axis the solver meshes every tail phase, and some phases' meshes on the unshifted
/// background lattice missed the angle targets (at grading 0.8 5 of 88 phase meshes at the
/// standard preset and 4 at the coarse one, B2 at 315 degrees coarse 7.66..168.00 degrees; at the
/// default grading 1.0 A4 off the axis at its own phase 0, coarse, 7.24 degrees). The mesher then
/// remakes the mesh on a shifted lattice (`meshing::swimmer::LATTICE_SHIFTS`; A4 is kept at shift
/// 0.25, 9.00..163.05 degrees), and the mesh it keeps must be within the targets and as valid and
/// exact as any; a mesh within them on its first lattice keeps it (A4 at 180 degrees).
#[test]
fn phase_meshes_outside_the_angles_are_remade_on_a_shifted_lattice() {
    let mut c = load("channel1-offcenter", "A4");
    c.mesh.preset = MeshPreset::Coarse;
    c.tail.phase_deg = 0.0;
    let (m, r) = mesh(&c);
    let misses = check("A4 off-center coarse, 0 degrees", &m, &r);
    assert!(misses.is_empty(), "targets missed:\n{}", misses.join("\n"));
    assert_ne!(r.lattice_shift, 0.0, "within the targets on the first lattice: this test no longer guards the retry");
    c.tail.phase_deg = 180.0;
    let (_, r180) = mesh(&c);
    assert_eq!(r180.lattice_shift, 0.0, "a mesh within the targets on the first lattice was remade");
}

/// The tail shell (`meshing::shell`; the helical tube's default, `mesh.shell`):
/// valid and watertight, fewer elements than the isotropic mesh, every vertex of the filament
/// exactly on the tube, volume and areas within the mesher's targets, the shell reaching the rear
/// face all round (its rim on the face: the carving puts vertices on the offset tube's crease with
/// it, `carving::PlaneSide`; with the chamfered crease before, A1's body area was +0.47 % and
/// the rim up to 0.043 short of the face), and no pressure left without an unknown velocity (at
/// the root's rim a prism of three boundary rays has every node on the boundary: B3's coarse
/// solve stopped at a residual of 3e-6 before they were split). The dihedral angle targets are
/// asserted on all six (docs/methods/meshing.md has the census of all 55 case files).
/// B4 off the axis at the tail phase 270 degrees: a closed element split at its curved centre
/// left a flat sub-tetrahedron, and the mesher failed (split at the vertices' centroid now).
///
/// Two shells: a thicker one (ratio 3, 2 layers, at the standard
/// preset), and the default (ratio 2, size factor 1.15) at the standard preset, with 2 layers,
/// and at the coarse one, with 1 layer, which keeps its prisms' proportions at the coarse preset
/// where the first did not (55 and 55 of the 55 case files within the angles at the coarse and
/// standard presets, against 37 and 55; with 2 layers at the coarse preset 5 of 55). A6 guards
/// the offset tube kept off the swimmer's axis: at `rho` equal to its amplitude its coarse mesh
/// had elements of 4.28 degrees (`meshing::shell::AXIS_CLEARANCE`).
#[test]
fn tail_shell_meshes_are_valid_smaller_and_exact_on_the_filament() {
    let cases = [
        ("channel1-center", "A1", 0.0),
        ("channel1-center", "A6", 0.0),
        ("channel1-center", "B3", 0.0),
        ("channel1-center", "D3", 0.0),
        ("channel1-experiment", "D6", 0.0),
        ("channel1-offcenter", "B4", 270.0),
    ];
    let mut isotropic = std::collections::HashMap::new();
    // (preset, explicit shell settings or the default's).
    let shells =
        [(MeshPreset::Standard, Some((3.0, 2, 1.0))), (MeshPreset::Standard, None), (MeshPreset::Coarse, None)];
    for ((set, robot, phase), (preset, settings)) in
        shells.iter().flat_map(|&shell| cases.iter().map(move |&case| (case, shell)))
    {
        let mut c = load(set, robot);
        c.mesh.preset = preset;
        c.tail.phase_deg = phase;
        // The isotropic mesh of each robot and preset, once.
        let isotropic_tets = *isotropic.entry((set, robot, preset == MeshPreset::Coarse)).or_insert_with(|| {
            let mut iso = c.clone();
            iso.mesh.shell = Some(false);
            mesh(&iso).1.quality.tets
        });
        if let Some((ratio, layers, size)) = settings {
            c.mesh.shell_ratio = Some(ratio);
            c.mesh.shell_layers = Some(layers);
            c.mesh.shell_size = size;
        }
        let meshing::shell::Shell { ratio, layers, size } = mesh_sizes(&c).shell.expect("the helical tube's shell");
        let (m, r) = mesh(&c);
        let label = format!(
            "{robot} ({set}, phase {phase}, {preset:?}) with a shell of ratio {ratio}, {layers} layers, size {size}"
        );
        let misses = check(&label, &m, &r);
        let shell = r.shell.expect("a shell was asked for");
        assert!(shell.tets > 0 && shell.rho_kappa <= meshing::shell::MAX_RHO_KAPPA + 1e-9);
        assert!(r.quality.tets < isotropic_tets, "{label}: {} tets, isotropic {isotropic_tets}", r.quality.tets);
        assert_eq!(shell.rim_gap, 0.0, "{label}: the shell stops short of the rear face");
        // A6 9.11-162.9 degrees and B3 9.06-160.3 once the filament's vertices slide
        // after the sweep (6.95 and 7.55 before; B3 8.51 with the collar), D6 9.0-161.8 (7.85-165.4
        // before the offset tube's vertices slid along it).
        assert!(misses.is_empty(), "{label}: {misses:?}");
        if robot == "A6" && settings.is_some() {
            assert!(shell.filament_slides > 0, "{label}: the filament's slides made no move");
        }
        // The filament's vertices lie on the tube of radius 0.05 about the centre line.
        let d = domain(&c);
        let mut worst: f64 = 0.0;
        for f in m.faces.iter().filter(|f| f.marker == markers::TAIL) {
            for &n in &m.face_global_nodes(f)[..3] {
                worst = worst.max(d.tail_distance(m.points[n as usize]).abs());
            }
        }
        assert!(worst < 1e-9, "{label}: a filament vertex {worst:.2e} off the tube");
        // Every boundary vertex but the inlet's and outlet's lies on the domain's boundary: a
        // crack (faces inside the fluid left as boundary) would have vertices in the fluid.
        let mut inside: f64 = 0.0;
        for f in m.faces.iter().filter(|f| f.marker != markers::INLET && f.marker != markers::OUTLET) {
            for &n in &m.face_global_nodes(f)[..3] {
                inside = inside.max(d.fluid_distance(m.points[n as usize]).abs());
            }
        }
        assert!(inside < 1e-9, "{label}: a boundary vertex {inside:.2e} inside the fluid");
    }
}

/// A2 with `mesh.shell_size = 1.3` (an offset tube of 9.7 edges around): the offset tube's surface
/// flips, scored by how transverse the rays are to a triangle without its side, turned 14
/// triangles to face into the tube; the prisms over them folded back over their neighbours, the
/// filament surface covered spots twice (tail area +6.9e-3, flux lost 2.0e-3) though every element
/// was positive. Since the score is signed, such a triangle scores below zero and is never made.
#[test]
fn the_shell_does_not_fold_over_a_coarser_offset_tube() {
    let mut c = load("channel1-center", "A2");
    c.mesh.shell_size = 1.3;
    let (m, r) = mesh(&c);
    let label = "A2 with shell_size = 1.3";
    let misses = check(label, &m, &r);
    assert!(misses.is_empty(), "{label}: {misses:?}");
    let shell = r.shell.expect("the helical tube's shell");
    assert!(shell.surface_flips > 0 && shell.surface_slides > 0, "{label}: the surface passes made no move");
    let [_, tail, _] = r.errors();
    assert!(tail.abs() < 1e-3, "{label}: tail area error {tail:+.2e}");
}

/// A1's sheared tail root had two tetrahedra with all ten nodes on the body and tail: the pressure
/// of their common vertex had no unknown velocity, and the travelling-wave solve (whose wall
/// velocity is not divergence-free there) stopped at residual 2.6e-6.
#[test]
fn sheared_tail_root_leaves_no_pressure_without_unknowns() {
    let mut c = load("channel1-center", "A1");
    c.mesh.preset = MeshPreset::Coarse;
    c.solver.tail_model = helisim::case::TailModel::TravellingWave;
    let (m, r) = mesh(&c);
    assert!(r.closed_split > 0, "the A1 sheared mesh no longer has closed tetrahedra to split");
    assert_eq!(meshing::carving::closed_elements::vertices_without_interior_node(&m), Vec::<u32>::new());
    m.check_topology().unwrap();
    assert!(r.quality.min_jacobian_ratio > 0.0);
    // Not `check`: this mesh misses the tail-area target (-0.9 %, docs/methods/meshing.md), which is
    // another matter than the one guarded here.
    println!("A1 sheared: {} closed tetrahedra split, tail area error {:+.2e}", r.closed_split, r.errors()[1]);
}

#[test]
fn swimmer_mesh_is_deterministic() {
    let mut c = load("channel1-center", "B3");
    c.mesh.preset = MeshPreset::Coarse;
    let (a, _) = mesh(&c);
    let (b, _) = mesh(&c);
    assert_eq!(a.tets, b.tets);
    assert_eq!(a.points, b.points);
    assert_eq!(a.faces, b.faces);
    // The economy fill too (B3 coarse passes no preset's budget: this one makes it refill).
    c.mesh.refill_above = Some(10_000);
    let (a, r) = mesh(&c);
    assert!(r.refill.is_some(), "not refilled");
    let (b, _) = mesh(&c);
    assert_eq!((a.tets, a.points, a.faces), (b.tets, b.points, b.faces));
}

#[test]
fn boundary_nodes_lie_on_their_surfaces() {
    let mut c = load("channel1-center", "B3");
    c.mesh.preset = MeshPreset::Coarse;
    let d = domain(&c);
    let (m, _) = mesh(&c);
    let mut off = 0;
    let mut total = 0;
    for f in m.faces.iter().filter(|f| f.marker == markers::TAIL || f.marker == markers::WALL) {
        for v in m.face_global_nodes(f) {
            let p = m.points[v as usize];
            let dist = if f.marker == markers::TAIL {
                d.tail_distance(p)
            } else {
                p[1].hypot(p[2] - d.offset) - d.channel_radius
            };
            total += 1;
            if dist.abs() > 1e-8 {
                off += 1;
            }
        }
    }
    // Mid-nodes left on their chords (creases, elements kept valid) are the only exceptions.
    println!("{off} of {total} tail/wall face nodes off their surface");
    assert!((off as f64) < 0.01 * total as f64, "{off} of {total} nodes off the surface");
}

/// The full sweep; `HELISIM_SWEEP_FORMS` (comma-separated of `helix`, `isotropic`, `sheared`,
/// `straight`),
/// `HELISIM_SWEEP_PRESETS` (`coarse`, `standard`) and `HELISIM_SWEEP_SETS` (case-folder names)
/// restrict it, e.g. to re-measure one tail form after a change to its sizing.
#[test]
#[ignore = "every case file, coarse and standard, four meshes of three tail forms: 440 meshes, about 10 minutes"]
fn swimmer_mesh_full_sweep() {
    use helisim::case::{TailForm, TailModel};
    let wanted = |var: &str, name: &str| std::env::var(var).map_or(true, |v| v.split(',').any(|w| w.trim() == name));
    let cases = helisim::case::load_cases(&[crate::util::repo().join("cases")], helisim::case::Uses::ALL).unwrap();
    let (mut misses, mut reported) = (Vec::new(), Vec::new());
    for (_, mut c) in cases {
        if !wanted("HELISIM_SWEEP_SETS", c.case.set.as_str()) {
            continue;
        }
        for (preset, preset_name) in [(MeshPreset::Coarse, "coarse"), (MeshPreset::Standard, "standard")] {
            if !wanted("HELISIM_SWEEP_PRESETS", preset_name) {
                continue;
            }
            c.mesh.preset = preset;
            // `helix` is the helical tube's default mesh (with its shell), `isotropic` the same
            // tube meshed isotropically down to the filament (`mesh.shell = false`).
            for (form, model, shell, name) in [
                (TailForm::Helix, TailModel::RigidHelix, None, "helix"),
                (TailForm::Helix, TailModel::RigidHelix, Some(false), "isotropic"),
                (TailForm::Helix, TailModel::TravellingWave, None, "sheared"),
                (TailForm::Straight, TailModel::RigidHelix, None, "straight"),
            ] {
                if !wanted("HELISIM_SWEEP_FORMS", name) {
                    continue;
                }
                c.mesh.tail_form = form;
                c.solver.tail_model = model;
                c.mesh.shell = shell;
                let (m, r) = mesh(&c);
                let label = format!("{} {} {preset:?} {name}", c.case.set.as_str(), c.case.name);
                file_misses(&c, check(&label, &m, &r), &mut misses, &mut reported);
            }
        }
    }
    println!("sheared-cylinder meshes off the targets ({}):\n{}", reported.len(), reported.join("\n"));
    assert!(misses.is_empty(), "targets missed:\n{}", misses.join("\n"));
}

/// `swimmer::shell_on_carved` (public for the volume-fill experiments of `examples/volume_fill.rs`)
/// is the mesher's own second half: swept onto the mesher's own carved part of the offset tube's
/// domain, it gives the swimmer mesh node for node.
#[test]
fn the_shell_swept_onto_the_carved_part_is_the_swimmer_mesh() {
    let mut case = load("channel1-center", "B3");
    case.mesh.preset = MeshPreset::Coarse;
    let (d, sizes) = (domain(&case), mesh_sizes(&case));
    let (whole, _) = mesh(&case);
    let shell = sizes.shell.expect("the coarse preset has a shell");
    let offset = meshing::shell::offset_tube(&d, shell).unwrap();
    let outer = meshing::swimmer::carved_part_sizes(&offset, &sizes, d.filament_radius).unwrap();
    let (carved, _) = swimmer_mesh(&offset.domain, &outer).unwrap();
    let (swept, _) = meshing::swimmer::shell_on_carved(&carved, &offset, &d, shell.layers).unwrap();
    assert_eq!(swept.tets, whole.tets);
    assert_eq!(swept.points, whole.points);
    assert_eq!(swept.faces, whole.faces);
}
