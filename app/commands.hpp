#pragma once
// Every register function the livgo executable calls, one per command, grouped by the module
// that owns the command.
#include "app/cli.hpp"

namespace livgo::cli {

// app (the composition root owns the whole-program configuration)
void register_config_command(CLI::App& app);

// core
void register_time_command(CLI::App& app);
// core/rtklib: `livgo gnss summary` (the `gnss` group grows with the GNSS engine)
void register_gnss_summary_command(CLI::App& app);
// estimator/gnss: `livgo gnss solve` (GNSS-only SPP or filter solution)
void register_gnss_solve_command(CLI::App& app);

// ingest
void register_inspect_command(CLI::App& app);

// sim
void register_simulate_command(CLI::App& app);

// pipeline: `livgo map`, `livgo lidar register`
void register_map_command(CLI::App& app);
void register_lidar_command(CLI::App& app);

// server: `livgo serve`
void register_serve_command(CLI::App& app);

// eval
void register_eval_command(CLI::App& app);
void register_eval_suite_command(CLI::App& app);  // after register_eval_command

}  // namespace livgo::cli
