#include "run_command.h"

#include <algorithm>
#include <atomic>
#include <filesystem>
#include <iostream>
#include <map>
#include <mutex>
#include <set>
#include <sstream>
#include <thread>

#include "fitbench/core/parameter_table.h"
#include "fitbench/core/truth_check.h"
#include "fitbench/errors.h"
#include "fitbench/io/card.h"
#include "fitbench/io/data_next_to_card.h"
#include "fitbench/io/files.h"
#include "fitbench/models/row_threads.h"
#include "fitbench/report/plot.h"
#include "fitbench/schema.h"
#include "fitbench/version.h"
#include "command_support.h"
#include "fit_command.h"
#include "option_checks.h"
#include "refine_command.h"

namespace fs = std::filesystem;
using nlohmann::json;

namespace fitbench::cli {
namespace {

// One dataset's line of the summary.
struct Row {
  std::string name, model, status, headline, rmse, truth = "-", refine = "-";
  int exit_code = kExitSuccess;
};

// What a run does besides fitting, and so what its summary says.
struct RunSettings {
  bool refine = true, plots = true;
};

std::string summary_table(const std::vector<Row>& rows, const RunSettings& settings) {
  std::ostringstream table;
  std::size_t wn = 7, wm = 5, ws = 6, wr = 4, wt = 5, wf = 6;
  for (const auto& r : rows) {
    wn = std::max(wn, r.name.size());
    wm = std::max(wm, r.model.size());
    ws = std::max(ws, r.status.size());
    wr = std::max(wr, r.rmse.size());
    wt = std::max(wt, r.truth.size());
    wf = std::max(wf, r.refine.size());
  }
  auto cell = [](const std::string& s, std::size_t w) { return s + std::string(w + 2 - std::min(w, s.size()), ' '); };
  table << cell("dataset", wn) << cell("model", wm) << cell("status", ws) << cell("rmse", wr) << cell("truth", wt)
        << cell("refine", wf) << "parameters (SI, ± standard error)\n";
  table << std::string(wn + wm + ws + wr + wt + wf + 12 + 34, '-') << "\n";
  for (const auto& r : rows) {
    table << cell(r.name, wn) << cell(r.model, wm) << cell(r.status, ws) << cell(r.rmse, wr) << cell(r.truth, wt)
          << cell(r.refine, wf) << r.headline << "\n";
  }
  table << "\ntruth: for synthetic datasets, whether the 95% intervals of the identified parameters and combinations cover\n"
           "       the parameters the data were generated with (MISSED names what does not)\n";
  if (settings.refine) {
    table << "refine: the verdict of fitbench refine (white: nothing to explain; explained +effect: the effect added and the\n"
             "        residual is white; unexplained: structure remains that no known effect explains); see <name>.refine.md\n";
  }
  return table.str();
}

// Prints the summary and writes OUT/summary.txt; returns the run's exit code.
int finish(const std::vector<Row>& rows, const RunSettings& settings, const std::string& out_dir) {
  const std::string table = summary_table(rows, settings);
  std::cout << table;
  io::write_output((fs::path(out_dir) / "summary.txt").string(), table);
  std::cout << "\nwrote " << out_dir << "/ (per dataset: .json parameter set, .txt report"
            << (settings.plots ? ", .svg plot" : "") << "; summary.txt)\n";
  int exit_code = kExitSuccess;
  for (const auto& r : rows) exit_code = std::max(exit_code, r.exit_code);
  return exit_code;
}

// The normal absolute form of a path (symbolic links followed where they exist).
fs::path normal_path(const std::string& p) {
  std::error_code ec;
  const fs::path absolute = fs::absolute(p, ec);
  fs::path n = fs::weakly_canonical(absolute, ec);
  n = (ec ? absolute : n).lexically_normal();
  return n.filename().empty() ? n.parent_path() : n;
}

bool inside(const fs::path& folder, const fs::path& path) {
  return std::mismatch(folder.begin(), folder.end(), path.begin(), path.end()).first == folder.end();
}

// The cards under `dir`, sorted: every *.json except *.truth.json (which records how synthetic data
// were generated; no fit reads it).
std::vector<fs::path> find_cards(const std::string& dir) {
  std::vector<fs::path> cards;
  for (const auto& entry : fs::recursive_directory_iterator(dir)) {
    const std::string name = entry.path().filename().string();
    const bool truth_file = name.size() > 11 && name.compare(name.size() - 11, 11, ".truth.json") == 0;
    if (entry.is_regular_file() && entry.path().extension() == ".json" && !truth_file) cards.push_back(entry.path());
  }
  std::sort(cards.begin(), cards.end());
  if (cards.empty()) throw InputError(dir, "no dataset cards (*.json) found");
  return cards;
}

// One dataset of the run.
struct Item {
  std::size_t position = 0;  // in the sorted list of every card under DIR
  fs::path card;
  std::string rel;        // its path relative to DIR, without extension
  std::string data_path;  // the data file next to the card, empty if the card names it
};

// The parameters a synthetic dataset was generated with: its card's provenance.true_parameters, or the
// "true_parameters" of the truth file its provenance.truth names (relative to the card). Empty when
// neither gives them (a truth file of another layout, or none on this machine). Only this summary
// reads the truth file; no fit does.
json true_parameters(const io::Card& card) {
  json truth = card.provenance.is_object() ? card.provenance.value("true_parameters", json::object()) : json::object();
  if (!truth.empty() || !card.provenance.is_object() || !card.provenance.contains("truth") ||
      !card.provenance["truth"].is_string()) {
    return truth;
  }
  const fs::path file = fs::path(card.path).parent_path() / card.provenance["truth"].get<std::string>();
  if (!fs::is_regular_file(file)) return truth;
  const auto bytes = io::read_input_file(file.string(), "truth file", io::kMaxJsonFileBytes);
  const json doc = io::parse_json(bytes.bytes, file.string());
  return doc.is_object() && doc.contains("true_parameters") && doc["true_parameters"].is_object() ? doc["true_parameters"]
                                                                                                  : truth;
}

// Fits (and refines) one dataset and writes its outputs; the row says how it went.
Row process(const Item& item, const std::string& out_dir, const core::FitOptions& options,
            const RunSettings& settings) {
  Row row{printable(item.rel), "", "", "", ""};
  try {
    const auto card = io::read_card(item.card.string(), item.data_path);
    if (item.data_path.empty() && !fs::exists(card.data_path)) {
      row.status = "skipped";
      row.headline = "data absent: " + printable(card.data_path);
      std::cerr << "fitbench run: SKIPPED " << printable(item.rel) << ": its data file " << printable(card.data_path)
                << " is not on this machine\n";
      return row;
    }
    const fs::path base = fs::path(out_dir) / item.rel;
    const core::CardFit out = core::fit_card(card, options);
    const auto& r = out.result;
    row.model = r.model;
    row.status = core::to_string(r.status);
    std::string headline;
    const auto record_property = [&](const std::string& name) {
      for (const auto& p : out.model->spec.parameters) {
        if (p.name == name) return p.record_property;
      }
      return false;
    };
    for (const auto& e : r.parameters) {
      // The headline names the physics, not the record's own state (models::ParameterSpec::record_property).
      if (e.parameter.fixed || record_property(e.parameter.name)) continue;
      headline += (headline.empty() ? "" : ", ") + e.parameter.name + " = " + fmt(e.parameter.value) +
                  (e.stderr_value ? " ± " + fmt(*e.stderr_value, 2) : "") +
                  (e.parameter.unit == "1" ? "" : " " + e.parameter.unit) +
                  (e.identified == false ? " (not identified)" : "");
    }
    for (const auto& d : r.derived) {
      if (d.headline) headline += ", " + d.name + " = " + fmt(d.value) + " " + d.unit;
    }
    row.headline = headline;
    // Synthetic data record the parameters they were generated with: say whether the 95% intervals
    // of what the data identify (parameters, and combinations of them) cover them (core/truth_check.h).
    const json truth = true_parameters(card);
    if (!truth.empty()) {
      std::map<std::string, double> at;
      for (const auto& [name, q] : truth.items()) {
        if (q.is_object() && q.contains("value") && q["value"].is_number()) at[name] = q["value"].get<double>();
      }
      row.truth = core::check_truth(*out.model, out.dataset, r, at).verdict();
    }
    row.rmse = fmt(r.metrics.rmse, 3) + " " + r.output_unit;
    if (r.output_unit.empty() && !r.metrics.channels.empty()) {  // mixed units: each channel's own
      row.rmse.clear();
      for (const auto& c : r.metrics.channels) row.rmse += (row.rmse.empty() ? "" : ", ") + c.name + " " + fmt(c.rmse, 3) + " " + c.unit;
    }
    io::OutputSet written;
    written.add(base.string() + ".json", out.document.dump(2) + "\n");
    written.add(base.string() + ".txt", r.report());
    if (settings.plots) render_plot(out, base.string() + ".svg", written);
    if (!r.converged()) row.exit_code = kExitFitFailed;
    if (settings.refine && r.converged()) {
      // Close the loop: <name>.refine.json, .refine.md and the refine plots next to the fit.
      refine::RefineOptions ro;
      ro.fit = options;
      core::Dataset dataset_copy = out.dataset;
      core::ParameterTable table = core::make_parameter_table(*out.model, dataset_copy);
      // After the card's global stage, refine starts where the fit's polish did (refine::refine_start).
      if (out.global) table.start_at(out.result.values(), "global");
      const std::string md_path = base.string() + ".refine.md";
      // Refine's plots draw one input variable; the fit's own plot shows a model with several.
      const bool refine_plots = settings.plots && out.model->spec.inputs.size() == 1;
      const RefineOutputs ref = refine_outputs(*out.model, out.dataset, table, ro,
                                               refine_plots ? base.parent_path().string() : "", md_path, written);
      written.add(base.string() + ".refine.json", ref.json_text);
      written.add(md_path, ref.markdown);
      row.refine = ref.result.verdict;
      for (const auto& e : ref.result.effects_added) row.refine += " +" + e;
    }
    written.commit_all();
  } catch (const InputError& e) {
    row.status = "bad input";
    row.headline = printable(e.what());
    row.exit_code = kExitBadInput;
    std::cerr << "fitbench run: " << printable(item.rel) << ": " << printable(e.what()) << "\n";
  }
  return row;
}

struct Shard {
  std::size_t index = 0, count = 1;
};

// "I/N" with 0 ≤ I < N, digits only.
Shard parse_shard(const std::string& text) {
  const auto slash = text.find('/');
  const auto digits = [](const std::string& s) {
    return !s.empty() && s.size() <= 9 && std::all_of(s.begin(), s.end(), [](char c) { return c >= '0' && c <= '9'; });
  };
  const std::string i = slash == std::string::npos ? "" : text.substr(0, slash);
  const std::string n = slash == std::string::npos ? "" : text.substr(slash + 1);
  if (!digits(i) || !digits(n) || std::stoul(n) == 0 || std::stoul(i) >= std::stoul(n)) {
    throw InputError("--shard " + text,
                     "expected I/N with whole numbers 0 <= I < N, e.g. 0/3 (a Slurm array task: --shard "
                     "\"$SLURM_ARRAY_TASK_ID/$SLURM_ARRAY_TASK_COUNT\" with --array=0-(N-1))");
  }
  return {std::stoul(i), std::stoul(n)};
}

std::string manifest_name(const Shard& s) {
  return "shard-" + std::to_string(s.index) + "-of-" + std::to_string(s.count) + ".json";
}

json row_json(std::size_t position, const Row& r) {
  return {{"position", position}, {"name", r.name},     {"model", r.model},   {"status", r.status},
          {"headline", r.headline}, {"rmse", r.rmse}, {"truth", r.truth}, {"refine", r.refine},
          {"exit_code", r.exit_code}};
}

struct RunOptions {
  std::string dir = "datasets", out = "fits", shard;
  bool no_refine = false;
  int jobs = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
};

RunOptions& run_options() {
  static RunOptions o;
  return o;
}

}  // namespace

CLI::App* add_run_command(CLI::App& app) {
  RunOptions& o = run_options();
  auto* run = app.add_subcommand("run", "fit and refine every dataset card under a folder; write the JSON, reports and plots");
  run->add_flag("--no-refine", o.no_refine, "fit only: no refine (no .refine.json/.refine.md)");
  run->add_option("DIR", o.dir, "folder of datasets")->capture_default_str();
  run->add_option("-o,--output", o.out, "output folder")->capture_default_str();
  run->add_option("--jobs", o.jobs, "datasets processed at once (default: all cores); the outputs do not depend on it")
      ->capture_default_str()
      ->check(whole_number(1, 1024));
  run->add_option("--shard", o.shard,
                  "I/N: only the datasets at sorted positions k with k mod N = I, and a manifest for fitbench merge "
                  "instead of summary.txt (Slurm: \"$SLURM_ARRAY_TASK_ID/$SLURM_ARRAY_TASK_COUNT\")");
  add_solver_options(run);
  return run;
}

int run_run_command() {
  const RunOptions& o = run_options();
  const std::string& dir = o.dir;
  const std::string& out_dir = o.out;
  const std::optional<Shard> shard = o.shard.empty() ? std::nullopt : std::optional<Shard>(parse_shard(o.shard));
  if (!fs::is_directory(dir)) throw InputError(dir, "not a folder of datasets");
  {
    // The outputs must stay out of the datasets folder: their .json files would be read as cards by
    // the next run, and a fit JSON would replace the card it came from.
    const fs::path in = normal_path(dir), out = normal_path(out_dir);
    if (inside(in, out)) {
      throw InputError(out_dir, std::string(out == in ? "-o is the datasets folder " : "-o is inside the datasets folder ") +
                                    dir + ": the fit JSONs would replace the cards or be read as cards by the next run; "
                                    "choose an output folder outside it");
    }
  }
  const std::vector<fs::path> cards = find_cards(dir);
  RunSettings settings;
  settings.refine = !o.no_refine;
  settings.plots = report::gnuplot_available();
  if (!settings.plots) std::cerr << "fitbench run: gnuplot not found: no plots (Debian: apt-get install gnuplot-nox)\n";

  // Where each dataset's data are and what the run will write, checked for every dataset at once before
  // anything is written: no output may replace an input, or another dataset's output (two cards naming
  // one data file would share refine plots; a card "x.refine.json" would get card x's refine JSON).
  // The data file sits next to the card, or the card names it with "data" (for example measurements
  // under ../shared/realdata); the latter is skipped, visibly, when absent.
  std::vector<Item> items;
  std::vector<std::string> every_rel;
  std::vector<io::RolePath> inputs, outputs;
  for (std::size_t k = 0; k < cards.size(); ++k) {
    const fs::path& card_file = cards[k];
    const std::string rel = fs::relative(card_file, dir).replace_extension("").string();
    every_rel.push_back(rel);
    if (shard && k % shard->count != shard->index) continue;
    const std::string data_path = io::data_next_to_card(card_file.string());
    items.push_back({k, card_file, rel, data_path});
    std::string named_data = data_path;
    if (named_data.empty()) {
      try {
        named_data = io::read_card(card_file.string(), "").data_path;
      } catch (const InputError&) {
        // reported on its row
      }
    }
    const std::string base = (fs::path(out_dir) / rel).string();
    inputs.push_back({"the card", card_file.string()});
    if (!named_data.empty()) inputs.push_back({"the data file", named_data});
    const std::pair<const char*, const char*> written[] = {{".json", "the fit JSON"},        {".txt", "the report"},
                                                           {".svg", "the plot"},             {".refine.json", "the refine JSON"},
                                                           {".refine.md", "the refine report"}};
    for (const auto& [ext, role] : written) outputs.push_back({role + std::string(" of ") + rel, base + ext});
    if (settings.refine && settings.plots && !named_data.empty()) {
      for (const auto& p : refine_plot_paths(named_data, fs::path(base).parent_path().string())) {
        outputs.push_back({"a refine plot of " + rel, p});
      }
    }
  }
  const std::string last = shard ? manifest_name(*shard) : "summary.txt";
  outputs.push_back({shard ? "the shard's manifest" : "the summary", (fs::path(out_dir) / last).string()});
  io::check_outputs(inputs, outputs);

  // The datasets on `jobs` threads, each taking the next one not yet started; the rows keep the
  // sorted order. Each dataset's rows are evaluated on its share of the --threads.
  const std::size_t jobs = std::min<std::size_t>(static_cast<std::size_t>(o.jobs), std::max<std::size_t>(1, items.size()));
  models::set_row_threads(std::max(1, models::row_threads() / static_cast<int>(jobs)));
  const core::FitOptions options = solver_options();
  std::vector<Row> rows(items.size());
  std::atomic<std::size_t> next{0};
  std::mutex progress;
  std::size_t started = 0;
  const auto work = [&] {
    for (std::size_t k; (k = next.fetch_add(1)) < items.size();) {
      {
        std::lock_guard<std::mutex> lock(progress);
        std::cerr << "[" << ++started << "/" << items.size() << "] " << printable(items[k].rel) << "\n";
      }
      rows[k] = process(items[k], out_dir, options, settings);
    }
  };
  std::vector<std::thread> workers;
  for (std::size_t j = 1; j < jobs; ++j) workers.emplace_back(work);
  work();
  for (auto& w : workers) w.join();

  if (!shard) return finish(rows, settings, out_dir);
  json manifest;
  stamp_schema(manifest, kRunShardSchema);
  manifest["fitbench_version"] = kVersion;
  manifest["shard"] = {{"index", shard->index}, {"count", shard->count}};
  manifest["datasets"] = every_rel;
  manifest["settings"] = {{"refine", settings.refine}, {"plots", settings.plots}};
  manifest["rows"] = json::array();
  int exit_code = kExitSuccess;
  for (std::size_t k = 0; k < items.size(); ++k) {
    manifest["rows"].push_back(row_json(items[k].position, rows[k]));
    exit_code = std::max(exit_code, rows[k].exit_code);
  }
  const std::string manifest_path = (fs::path(out_dir) / last).string();
  io::write_output(manifest_path, manifest.dump(2) + "\n");
  std::cout << "shard " << shard->index << "/" << shard->count << ": " << items.size() << " of " << cards.size()
            << " datasets; wrote " << out_dir << "/ and " << manifest_path << " (join the shards with fitbench merge)\n";
  return exit_code;
}

namespace {

struct MergeOptions {
  std::vector<std::string> shards;
  std::string out = "fits";
};

MergeOptions& merge_options() {
  static MergeOptions o;
  return o;
}

// A shard's manifest, read and checked.
struct Manifest {
  std::string folder, path;
  Shard shard;
  std::vector<std::string> datasets;
  RunSettings settings;
  std::vector<std::pair<std::size_t, Row>> rows;
};

Manifest read_manifest(const std::string& folder) {
  if (!fs::is_directory(folder)) throw InputError(folder, "not a folder (give the -o folders of fitbench run --shard)");
  std::vector<fs::path> found;
  for (const auto& e : fs::directory_iterator(folder)) {
    const std::string name = e.path().filename().string();
    if (e.is_regular_file() && name.rfind("shard-", 0) == 0 && e.path().extension() == ".json") found.push_back(e.path());
  }
  if (found.size() != 1) {
    throw InputError(folder, found.empty() ? "no shard manifest (shard-I-of-N.json): not the output of fitbench run --shard"
                                           : "more than one shard manifest: give each shard its own -o folder");
  }
  Manifest m;
  m.folder = folder;
  m.path = found.front().string();
  const json j = io::parse_json(io::read_input_file(m.path, "shard manifest", io::kMaxJsonFileBytes).bytes, m.path);
  const auto field = [&](const json& object, const char* key) -> const json& {
    if (!object.is_object() || !object.contains(key)) {
      throw InputError(m.path + ": " + key, "missing: the manifest is not one fitbench run --shard wrote");
    }
    return object.at(key);
  };
  if (field(j, "schema") != kRunShardSchema || field(j, "schema_version") != kSchemaVersion) {
    throw InputError(m.path + ": schema", "expected \"" + std::string(kRunShardSchema) + "\" version " +
                                              std::to_string(kSchemaVersion) + ": written by another fitbench");
  }
  try {
    m.shard = {field(field(j, "shard"), "index").get<std::size_t>(), field(field(j, "shard"), "count").get<std::size_t>()};
    m.datasets = field(j, "datasets").get<std::vector<std::string>>();
    m.settings = {field(field(j, "settings"), "refine").get<bool>(), field(field(j, "settings"), "plots").get<bool>()};
    for (const auto& r : field(j, "rows")) {
      Row row{field(r, "name").get<std::string>(),     field(r, "model").get<std::string>(),
              field(r, "status").get<std::string>(),   field(r, "headline").get<std::string>(),
              field(r, "rmse").get<std::string>(),     field(r, "truth").get<std::string>(),
              field(r, "refine").get<std::string>(),   field(r, "exit_code").get<int>()};
      m.rows.emplace_back(field(r, "position").get<std::size_t>(), row);
    }
  } catch (const json::exception& e) {
    throw InputError(m.path, std::string("a field has the wrong type (") + e.what() + ")");
  }
  if (fs::path(m.path).filename().string() != manifest_name(m.shard) || m.shard.index >= m.shard.count) {
    throw InputError(m.path, "its name does not match the shard it records (" + manifest_name(m.shard) + ")");
  }
  for (const auto& [position, row] : m.rows) {
    if (position >= m.datasets.size() || position % m.shard.count != m.shard.index) {
      throw InputError(m.path, "row " + row.name + " is at position " + std::to_string(position) +
                                   ", which is not in this shard");
    }
  }
  return m;
}

}  // namespace

CLI::App* add_merge_command(CLI::App& app) {
  MergeOptions& o = merge_options();
  auto* merge = app.add_subcommand("merge", "join the output folders of fitbench run --shard I/N into one, as a single run");
  merge->add_option("SHARD_DIR", o.shards, "the -o folders of the N shards (each once)")->required()->expected(1, -1);
  merge->add_option("-o,--output", o.out, "output folder")->capture_default_str();
  return merge;
}

int run_merge_command() {
  const MergeOptions& o = merge_options();
  std::vector<Manifest> manifests;
  for (const auto& folder : o.shards) manifests.push_back(read_manifest(folder));
  const Manifest& first = manifests.front();
  std::set<std::size_t> seen;
  for (const auto& m : manifests) {
    if (m.shard.count != first.shard.count || m.datasets != first.datasets || m.settings.refine != first.settings.refine ||
        m.settings.plots != first.settings.plots) {
      throw InputError(m.folder, "shard " + std::to_string(m.shard.index) + "/" + std::to_string(m.shard.count) +
                                     " is not of the same run as " + first.folder +
                                     " (shard count, dataset list or settings differ)");
    }
    if (!seen.insert(m.shard.index).second) {
      throw InputError(m.folder, "shard " + std::to_string(m.shard.index) + " is given twice");
    }
  }
  if (seen.size() != first.shard.count) {
    std::string missing;
    for (std::size_t i = 0; i < first.shard.count; ++i) {
      if (!seen.count(i)) missing += (missing.empty() ? "" : ", ") + std::to_string(i);
    }
    throw InputError("merge", "shard " + missing + " (of " + std::to_string(first.shard.count) +
                                  ") is not among the folders given: give every shard's folder once");
  }
  const fs::path out = normal_path(o.out);
  for (const auto& m : manifests) {
    const fs::path folder = normal_path(m.folder);
    if (inside(folder, out) || inside(out, folder)) {
      throw InputError(o.out, "-o and the shard folder " + m.folder + " overlap: merge into a folder of its own");
    }
  }
  std::vector<Row> rows(first.datasets.size());
  std::vector<bool> filled(first.datasets.size(), false);
  for (const auto& m : manifests) {
    for (const auto& [position, row] : m.rows) {
      rows[position] = row;
      filled[position] = true;
    }
  }
  for (std::size_t k = 0; k < rows.size(); ++k) {
    if (!filled[k]) throw InputError("merge", "no shard has a row for dataset " + first.datasets[k]);
  }
  // Every file of every shard but its manifest, at the same relative path; two shards may not hold one.
  std::map<std::string, std::string> sources;  // relative path -> file
  std::vector<io::RolePath> inputs, outputs;
  for (const auto& m : manifests) {
    for (const auto& e : fs::recursive_directory_iterator(m.folder)) {
      if (!e.is_regular_file() || e.path() == fs::path(m.path)) continue;
      const std::string rel = fs::relative(e.path(), m.folder).generic_string();
      const auto [at, inserted] = sources.emplace(rel, e.path().string());
      if (!inserted) throw InputError(e.path().string(), "also in " + at->second + ": two shards wrote one file");
      inputs.push_back({"a shard's file", e.path().string()});
      outputs.push_back({"the merged " + rel, (fs::path(o.out) / rel).string()});
    }
  }
  outputs.push_back({"the summary", (fs::path(o.out) / "summary.txt").string()});
  io::check_outputs(inputs, outputs);
  for (const auto& [rel, source] : sources) {
    const fs::path target = fs::path(o.out) / rel;
    fs::create_directories(target.parent_path());
    io::write_output(target.string(), io::read_input_file(source, "shard output", io::kMaxDataFileBytes).bytes);
  }
  std::cerr << "fitbench merge: " << manifests.size() << " shards, " << rows.size() << " datasets, " << sources.size()
            << " files\n";
  return finish(rows, first.settings, o.out);
}

}  // namespace fitbench::cli
