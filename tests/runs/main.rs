//! Whole runs of the life-cycle study: the physics study's closed forms and quick study, shards,
//! resume and merge, the convergence stop rule, bit-identity for any thread count, and the
//! output folder under faults (kill -9, Ctrl-C, refused and concurrent runs).

#[path = "../common/mod.rs"]
mod common;

mod annual_output;
mod climate_scenario;
mod column_types;
mod corrosion_strength;
mod faults;
mod library_error;
mod library_fill;
mod library_first;
mod life_horizon;
mod panel_cache;
mod pf_system;
mod physics_closed_form;
mod physics_quick;
mod physics_shards;
mod presence_stream;
mod progress_log;
mod report;
mod run_folder_safety;
mod shards_resume_merge;
mod sn_tail;
mod stop_rule;
mod thread_count_determinism;
