//! Rules that involve several fields of a case: the swimmer must fit in the channel with room
//! for the mesh, the mesh must resolve the filament, the ALE settings must fit the geometry.
//!
//! Each [`Rule`] states what it requires (the case-file reference page lists them), which
//! commands it concerns, and checks it. Single-field ranges are in [`super::schema`].

use super::schema::{fmt_num, Uses};
use super::{Case, CaseError, Nose, TailForm};

/// The smallest gap between the swimmer and the channel wall that the mesher resolves, in length
/// units ([`meshing::swimmer::MIN_WALL_GAP`]). `check` refuses smaller gaps with this number.
pub const MIN_WALL_GAP: f64 = meshing::swimmer::MIN_WALL_GAP;

/// The largest mesh size at the tail over the filament radius: a coarser tail is not meshed as
/// a tube at all (at 4 the isotropic mesh still has about two edges around the filament).
pub const TAIL_SIZE_OVER_RADIUS: f64 = 4.0;

/// Neighbouring turns of the tail must be this many filament radii apart (centre to centre,
/// normal to the wire): a gap of one radius between the wires leaves room for elements.
pub const TURN_SPACING_OVER_RADIUS: f64 = 3.0;

/// The largest filament radius times the centre line's curvature: the tube is not folded on its
/// inner side, with room for the mesher.
pub const RADIUS_TIMES_CURVATURE: f64 = 0.5;

/// The largest Reynolds number of the ALE solver (its Stokes-preconditioned GMRES solve is
/// verified at the thesis' Re of 0.005-0.13 and converges at 10 times more).
pub const MAX_ALE_REYNOLDS: f64 = 2.0;

/// A rule across fields.
pub struct Rule {
    /// What it requires, in words.
    pub text: &'static str,
    /// The commands it concerns.
    pub uses: Uses,
    check: fn(&Case, Uses) -> Result<(), CaseError>,
}

/// The rules, in the order they are checked.
pub const RULES: &[Rule] = &[
    Rule {
        text: "the body clears the channel wall: `body.radius + placement.offset < channel.radius`, and in the \
               finite-element commands by at least the smallest gap the mesher resolves",
        uses: Uses::ALL,
        check: body_fits,
    },
    Rule {
        text: "the tail clears the channel wall: `tail.amplitude + tail.filament_radius + placement.offset < \
               channel.radius`, and in the finite-element commands by at least the smallest gap the mesher resolves",
        uses: Uses::ALL,
        check: tail_fits,
    },
    Rule {
        text: "`tail.filament_radius < body.radius` (the tail is attached to the body's rear face)",
        uses: Uses::ALL,
        check: filament_on_body,
    },
    Rule {
        text: "neighbouring turns of the tail are at least 3 filament radii apart normal to the wire \
               (`lambda cos(alpha) >= 3 r`, `tan(alpha) = 2 pi B / lambda`), and the tube is not folded: \
               `r kappa <= 0.5` with `kappa = B / (B^2 + (lambda / 2 pi)^2)`",
        uses: Uses::ALL,
        check: tail_turns_clear,
    },
    Rule {
        text: "the swimmer fits in the channel: `channel.length > body length + tail length + 2 |placement.axial|`",
        uses: Uses::CFD,
        check: swimmer_in_channel,
    },
    Rule { text: "`mesh.file`, if set, names a file that can be read", uses: Uses::CFD, check: mesh_file_readable },
    Rule {
        text: "the mesh resolves the filament: tail element size (`mesh.tail_size` or the preset's) at most 4 \
               filament radii",
        uses: Uses::CFD,
        check: filament_resolved,
    },
    Rule {
        text: "`mesh.rim_fillet` at most half the body radius and half the cylinder length",
        uses: Uses::CFD,
        check: rim_fillet_fits,
    },
    Rule {
        text: "mesh sizes consistent: tail, body and wall sizes at most the far-field size; the tail shell's \
               offset tube resolved (`mesh.shell_size` times the tail size at most 1.5 filament radii); \
               `mesh.shell`, `mesh.shell_ratio` only with `mesh.tail_form = \"helix\"`",
        uses: Uses::CFD,
        check: mesh_sizes_consistent,
    },
    Rule {
        text: "the tail shell's offset tube fits the tail's bends: `rho kappa <= 0.6` along the centre line for a \
               radius ratio of at least 1.5 (`mesh.shell = false` meshes such tails without the shell)",
        uses: Uses::CFD,
        check: shell_fits_the_bends,
    },
    Rule {
        text: "the rigid-helix tail model (`solver.tail_model`) turns the helical tube: `mesh.tail_form = \"helix\"` \
               (the straight cylinder is the travelling wave's)",
        uses: Uses::RUN,
        check: tail_form_fits_the_model,
    },
    Rule {
        text:
            "the six-DOF balance (`solver.motion = \"free\"`) turns a rigid tail: `solver.tail_model = \"rigid-helix\"`",
        uses: Uses::RUN,
        check: six_dof_needs_a_rigid_tail,
    },
    Rule {
        text: "Lauga's coefficients need a wall distance above half the filament radius on the whole turn: \
               `channel.radius - rft.lauga.helix_axis_offset - tail.amplitude > tail.filament_radius / 2`",
        uses: Uses::RFT,
        check: lauga_wall_distance,
    },
    Rule {
        text: "the ALE deformation fits: `tail.amplitude + tail.filament_radius < ale.outer_radius <= \
               channel.radius - placement.offset`, and `ale.tip_box` shorter than the channel behind the tail",
        uses: Uses::ALE,
        check: ale_geometry,
    },
    Rule {
        text: "the ALE solver has open channel ends and the tail at the lab-frame rate: `channel.ends = \"open\"`, \
               `solver.tail_rate = \"lab\"`",
        uses: Uses::ALE,
        check: ale_setup,
    },
    Rule {
        text: "the ALE Reynolds number `Re = fluid.density fluid.frequency D^2 / fluid.viscosity` at most 2",
        uses: Uses::ALE,
        check: ale_reynolds,
    },
];

/// Check every rule that concerns `uses` (the commands about to run).
pub fn check(case: &Case, uses: Uses) -> Result<(), CaseError> {
    RULES.iter().filter(|r| r.uses.meets(uses)).try_for_each(|r| (r.check)(case, uses))
}

fn body_fits(c: &Case, uses: Uses) -> Result<(), CaseError> {
    let room = c.channel.radius - c.placement.offset;
    let gap = room - c.body.radius;
    if gap <= 0.0 {
        return Err(CaseError::range(
            "body.radius",
            fmt_num(c.body.radius),
            format!(
                "< channel.radius - placement.offset = {} (the body would touch or cross the channel wall)",
                fmt_num(room)
            ),
        ));
    }
    if uses.meets(Uses::CFD) && gap < MIN_WALL_GAP {
        return Err(CaseError::range(
            "placement.offset",
            fmt_num(c.placement.offset),
            format!(
                "<= {} (the body is {} from the wall; helisim meshes gaps down to {})",
                fmt_num((c.channel.radius - c.body.radius - MIN_WALL_GAP).max(0.0)),
                fmt_num(gap),
                fmt_num(MIN_WALL_GAP)
            ),
        ));
    }
    Ok(())
}

fn tail_fits(c: &Case, uses: Uses) -> Result<(), CaseError> {
    let t = &c.tail;
    let limit = c.channel.radius - c.placement.offset - t.filament_radius;
    if t.amplitude >= limit {
        return Err(CaseError::range(
            "tail.amplitude",
            fmt_num(t.amplitude),
            format!(
                "< channel.radius - placement.offset - tail.filament_radius = {} (the tail would reach the channel wall)",
                fmt_num(limit)
            ),
        ));
    }
    if uses.meets(Uses::CFD) && limit - t.amplitude < MIN_WALL_GAP {
        return Err(CaseError::range(
            "tail.amplitude",
            fmt_num(t.amplitude),
            format!(
                "<= {} (the tail is {} from the wall; helisim meshes gaps down to {})",
                fmt_num(limit - MIN_WALL_GAP),
                fmt_num(limit - t.amplitude),
                fmt_num(MIN_WALL_GAP)
            ),
        ));
    }
    Ok(())
}

fn filament_on_body(c: &Case, _: Uses) -> Result<(), CaseError> {
    if c.tail.filament_radius >= c.body.radius {
        return Err(CaseError::range(
            "tail.filament_radius",
            fmt_num(c.tail.filament_radius),
            format!("< body.radius = {} (the tail is attached to the body's rear face)", fmt_num(c.body.radius)),
        ));
    }
    Ok(())
}

fn tail_turns_clear(c: &Case, _: Uses) -> Result<(), CaseError> {
    let t = &c.tail;
    let (b, lambda, r) = (t.amplitude, t.wavelength, t.filament_radius);
    let spacing = lambda * lambda / (lambda * lambda + (2.0 * std::f64::consts::PI * b).powi(2)).sqrt();
    if spacing < TURN_SPACING_OVER_RADIUS * r {
        return Err(CaseError::range(
            "tail.wavelength",
            fmt_num(lambda),
            format!(
                "with neighbouring turns at least {TURN_SPACING_OVER_RADIUS} filament radii ({}) apart; they are {} \
                 (lambda cos(alpha) at amplitude {}): the turns would touch",
                fmt_num(TURN_SPACING_OVER_RADIUS * r),
                fmt_num(spacing),
                fmt_num(b)
            ),
        ));
    }
    let c2 = (lambda / (2.0 * std::f64::consts::PI)).powi(2);
    let kappa = if b > 0.0 { b / (b * b + c2) } else { 0.0 };
    if r * kappa > RADIUS_TIMES_CURVATURE {
        return Err(CaseError::range(
            "tail.filament_radius",
            fmt_num(r),
            format!(
                "<= {} (filament radius times the helix curvature {} at most {RADIUS_TIMES_CURVATURE}: the tube would fold)",
                fmt_num(RADIUS_TIMES_CURVATURE / kappa),
                fmt_num(kappa)
            ),
        ));
    }
    Ok(())
}

fn swimmer_in_channel(c: &Case, _: Uses) -> Result<(), CaseError> {
    let length = c.tail.apparent_length() + c.body.total_length() + c.placement.axial.abs() * 2.0;
    if length >= c.channel.length {
        return Err(CaseError::range(
            "channel.length",
            fmt_num(c.channel.length),
            format!(
                "> body length + tail length + 2 |placement.axial| = {} (the swimmer must fit in the channel)",
                fmt_num(length)
            ),
        ));
    }
    Ok(())
}

fn tail_form_fits_the_model(c: &Case, _: Uses) -> Result<(), CaseError> {
    if c.solver.tail_model == super::TailModel::RigidHelix
        && c.mesh.tail_form != TailForm::Helix
        && c.mesh.file.is_none()
    {
        return Err(CaseError::range(
            "mesh.tail_form",
            "\"straight\"",
            "\"helix\" with solver.tail_model = \"rigid-helix\" (a straight cylinder turned rigidly is not a helical tail; \
             the travelling-wave model takes either)",
        ));
    }
    Ok(())
}

fn mesh_file_readable(c: &Case, _: Uses) -> Result<(), CaseError> {
    if let Some(f) = &c.mesh.file {
        if let Err(e) = std::fs::File::open(f) {
            return Err(CaseError::range(
                "mesh.file",
                format!("\"{f}\""),
                format!("a readable gmsh MSH 4.1 file ({e})"),
            ));
        }
    }
    Ok(())
}

fn filament_resolved(c: &Case, _: Uses) -> Result<(), CaseError> {
    if c.mesh.file.is_some() {
        return Ok(());
    }
    let tail = c.mesh.sizes(meshing::geometry::TailShape::Helical).tail;
    let least = tail / TAIL_SIZE_OVER_RADIUS;
    if c.tail.filament_radius < least {
        return Err(CaseError::range(
            "tail.filament_radius",
            fmt_num(c.tail.filament_radius),
            format!(
                ">= {} (a quarter of the tail element size {}; set a smaller mesh.tail_size to mesh a thinner wire)",
                fmt_num(least),
                fmt_num(tail)
            ),
        ));
    }
    Ok(())
}

fn rim_fillet_fits(c: &Case, _: Uses) -> Result<(), CaseError> {
    let max_fillet = 0.5 * c.body.radius.min(c.body.cylinder_length);
    if c.mesh.rim_fillet > max_fillet {
        return Err(CaseError::range(
            "mesh.rim_fillet",
            fmt_num(c.mesh.rim_fillet),
            format!("0 to {} (half the body radius or cylinder length)", fmt_num(max_fillet)),
        ));
    }
    Ok(())
}

fn mesh_sizes_consistent(c: &Case, _: Uses) -> Result<(), CaseError> {
    let m = &c.mesh;
    if let Some(v) = m.shell_ratio {
        if m.tail_form != TailForm::Helix {
            return Err(CaseError::range(
                "mesh.shell_ratio",
                fmt_num(v),
                "unset with mesh.tail_form = \"straight\" (the shell is for the helical tube)",
            ));
        }
        if m.shell == Some(false) {
            return Err(CaseError::range("mesh.shell_ratio", fmt_num(v), "unset with mesh.shell = false (no shell)"));
        }
    }
    if m.shell == Some(true) && m.tail_form != TailForm::Helix {
        return Err(CaseError::range(
            "mesh.shell",
            true,
            "false or unset with mesh.tail_form = \"straight\" (the shell is for the helical tube)",
        ));
    }
    // Body, wall and far sizes do not depend on the tail form.
    let sizes = m.sizes(meshing::geometry::TailShape::Helical);
    if sizes.shell.is_some() {
        let most = meshing::shell::largest_size_factor(sizes.tail, c.tail.filament_radius);
        if m.shell_size > most {
            let (lo, hi) = super::SHELL_SIZE_RANGE;
            let bound = meshing::shell::MAX_SIZE_OVER_RADIUS;
            let why = format!(
                "the shell's offset tube needs elements of at most {bound} times its radius: shell_size x tail \
                 size <= {bound} x tail.filament_radius"
            );
            let allowed = if most >= lo {
                format!("{lo} to {:.3} at the tail size {} ({why}; or mesh.shell = false)", most.min(hi), sizes.tail)
            } else {
                format!(
                    "none at the tail size {}: at most {most:.3}, below the smallest {lo} ({why}); set mesh.shell \
                     = false, or a tail size of at most {:.4}",
                    sizes.tail,
                    bound * c.tail.filament_radius / m.shell_size,
                )
            };
            return Err(CaseError::range("mesh.shell_size", fmt_num(m.shell_size), allowed));
        }
    }
    for (field, v) in [("mesh.tail_size", sizes.tail), ("mesh.body_size", sizes.body), ("mesh.wall_size", sizes.wall)] {
        if v > sizes.far {
            return Err(CaseError::range(
                field,
                fmt_num(v),
                format!("<= the far-field size {} (mesh.far_size or the preset's)", fmt_num(sizes.far)),
            ));
        }
    }
    Ok(())
}

fn shell_fits_the_bends(c: &Case, _: Uses) -> Result<(), CaseError> {
    if c.mesh.file.is_some() || c.mesh.tail_form != TailForm::Helix {
        return Ok(());
    }
    let domain = crate::swimming::domain(c);
    // The travelling wave's sheared cylinder takes no shell.
    if domain.tail != meshing::geometry::TailShape::Helical {
        return Ok(());
    }
    let Some(shell) = c.mesh.sizes(domain.tail).shell else { return Ok(()) };
    match meshing::shell::offset_tube(&domain, shell) {
        Ok(_) => Ok(()),
        // The tail's own numbers are in range (the earlier rules): it is the shell that does not fit.
        Err(e) => Err(CaseError::range(
            "mesh.shell",
            if c.mesh.shell == Some(true) { "true" } else { "unset (on)" },
            format!("false for this tail ({e})"),
        )),
    }
}

fn six_dof_needs_a_rigid_tail(c: &Case, _: Uses) -> Result<(), CaseError> {
    if c.solver.motion == super::Motion::Free && c.solver.tail_model != super::TailModel::RigidHelix {
        return Err(CaseError::range(
            "solver.motion",
            "\"free\"",
            "\"axial\" with solver.tail_model = \"travelling-wave\" (the six-DOF balance moves the tail rigidly with the swimmer)",
        ));
    }
    Ok(())
}

fn lauga_wall_distance(c: &Case, _: Uses) -> Result<(), CaseError> {
    let offset = c.rft.lauga.helix_axis_offset;
    let min_wall_distance = c.channel.radius - offset - c.tail.amplitude;
    if min_wall_distance <= 0.5 * c.tail.filament_radius {
        return Err(CaseError::range(
            "rft.lauga.helix_axis_offset",
            fmt_num(offset),
            format!(
                "< channel.radius - tail.amplitude - tail.filament_radius/2 = {} (Lauga's ln(2d/r) needs a wall distance d > r/2)",
                fmt_num(c.channel.radius - c.tail.amplitude - 0.5 * c.tail.filament_radius)
            ),
        ));
    }
    Ok(())
}

fn ale_geometry(c: &Case, _: Uses) -> Result<(), CaseError> {
    let ale = &c.ale;
    let wall = c.channel.radius - c.placement.offset;
    let inner = c.tail.filament_radius + c.tail.amplitude;
    let r = ale.outer_radius_of(c);
    if !(r > inner && r <= wall) {
        return Err(CaseError::range(
            "ale.outer_radius",
            fmt_num(r),
            format!(
                "> tail.amplitude + tail.filament_radius = {} and <= channel.radius - placement.offset = {}",
                fmt_num(inner),
                fmt_num(wall)
            ),
        ));
    }
    let nose = if c.body.nose == Nose::Hemisphere { c.body.radius } else { 0.0 };
    let behind = 0.5 * c.channel.length - 0.5 * (c.body.cylinder_length + nose + c.tail.apparent_length());
    if ale.tip_box >= behind {
        return Err(CaseError::range(
            "ale.tip_box",
            fmt_num(ale.tip_box),
            format!("> 0 and < {behind:.3} (the channel behind the tail)"),
        ));
    }
    Ok(())
}

fn ale_setup(c: &Case, _: Uses) -> Result<(), CaseError> {
    if c.channel.ends != super::Ends::Open {
        return Err(CaseError::range(
            "channel.ends",
            "\"closed\"",
            "\"open\" for `helisim ale` (its solver keeps open ends)",
        ));
    }
    if c.solver.tail_rate != super::TailRate::Lab {
        return Err(CaseError::range(
            "solver.tail_rate",
            "\"relative\"",
            "\"lab\" for `helisim ale` (its mesh motion turns the tail at the lab rate)",
        ));
    }
    Ok(())
}

fn ale_reynolds(c: &Case, _: Uses) -> Result<(), CaseError> {
    let re = c.reynolds_number();
    if re > MAX_ALE_REYNOLDS {
        return Err(CaseError::range(
            "fluid.density",
            fmt_num(c.fluid.density),
            format!(
                "<= {} at this viscosity, frequency and length unit (Re = {} above the ALE solver's {MAX_ALE_REYNOLDS})",
                fmt_num(MAX_ALE_REYNOLDS * c.fluid.viscosity / (c.fluid.frequency * c.fluid.length_unit.powi(2))),
                fmt_num(re)
            ),
        ));
    }
    Ok(())
}
