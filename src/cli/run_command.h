#pragma once
// `fitbench run [DIR] [-o OUT] [--no-refine] [--jobs J] [--shard I/N]` and
// `fitbench merge SHARD_DIR... [-o OUT]`: the batch of every dataset card under a folder.
//
// run: every *.json under DIR except *.truth.json is a card; they are taken in sorted path order and
// each is fitted (and refined, unless --no-refine), writing OUT/<relative name>.json, .txt, .svg,
// .refine.json, .refine.md and the refine plots, then OUT/summary.txt (the table it prints). Every
// output is checked against every input before anything is written. A bad card is reported on its
// row (exit 2 at the end), a fit that fails on its row (exit 1); the others still run.
//   --jobs J   datasets processed on J threads at once (default: all cores); the outputs are the same
//              bytes whatever J (each dataset is fitted alone; rows are evaluated on --threads / J
//              threads each).
//   --shard I/N  only the datasets whose position k in the sorted list has k mod N = I (0 ≤ I < N),
//              for a job array (Slurm: --shard "$SLURM_ARRAY_TASK_ID/$SLURM_ARRAY_TASK_COUNT" with
//              --array=0-(N-1); a Kubernetes Indexed Job: --shard "$JOB_COMPLETION_INDEX/N"). Instead of
//              summary.txt it writes OUT/shard-I-of-N.json, the manifest merge reads: its rows, the
//              whole dataset list and the run's settings (schema/run-shard.schema.json).
// merge: reads the manifest of each SHARD_DIR (one per folder, all N shards of one run exactly once:
// same N, same dataset list, same settings, else InputError naming the folder), copies every other
// file of the shard folders into OUT (two shards holding one file is an error) and writes
// OUT/summary.txt, so that OUT holds the same bytes as `fitbench run` without --shard would have
// written. Its exit code is the one that run would have returned.
#include <CLI/CLI.hpp>

namespace fitbench::cli {

// Register the subcommands on `app`; the options live until the program ends.
CLI::App* add_run_command(CLI::App& app);
CLI::App* add_merge_command(CLI::App& app);

// Run them after app.parse(); return the exit code. Throw InputError.
int run_run_command();
int run_merge_command();

}  // namespace fitbench::cli
