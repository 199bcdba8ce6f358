//! Reading and writing meshes of other programs: gmsh MSH 4.1 ([`gmsh`]). (VTK output, for
//! ParaView, is the `helisim` crate's.)

pub mod gmsh;
