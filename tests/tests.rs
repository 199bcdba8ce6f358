//! helisim's integration tests: one binary, topical modules, shared helpers in `util`.

mod util;

mod ale_swimmer;
mod ale_verification;
mod benchmark;
mod case_files;
mod cli;
mod fem_mobility;
mod fem_verification;
mod free_swimming;
mod mesh_io;
mod outputs;
mod reliability;
mod rft_physics;
mod rft_thesis;
mod setup;
mod swimmer_mesh;
mod trajectory;
