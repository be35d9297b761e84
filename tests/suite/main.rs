//! The integration and validation tests, in one test binary: each module
//! was its own binary before, and linking 19 release binaries of the whole
//! crate took most of the CI's Rust test time. `late_reader_memory` (it
//! reads the process's peak memory) and `service_replies` (DDS timing)
//! stay binaries of their own.

#[path = "../common/mod.rs"]
mod common;

mod bag_repair;
mod bags_and_plots;
mod bench_cli;
mod curved_hole;
mod downhole;
mod drag;
mod drawworks;
mod fuzz;
mod incidents;
mod kpis;
mod messages;
mod modal;
mod params;
mod reference_stick_slip;
mod rock_law;
mod sections;
mod statics;
mod sweep;
mod textbook;
mod thesis_results;
mod top_drive;
mod wall_contact;
