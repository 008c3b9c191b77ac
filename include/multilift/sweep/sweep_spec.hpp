#pragma once
// A sweep file: a base scenario, fixed overrides, a full-factorial grid of axes and
// random axes drawn per case, the metrics to record and what to save (docs/sweeps.md).
// Read with file:line:key for anything rejected, as scenario files are.
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "multilift/io/scenario_error.hpp"

namespace multilift {

// The named perturbations of the initial state a sweep may vary. Angles in degrees,
// lengths in metres, speeds in m/s; the directions are drawn per case (and per vehicle)
// from the case seed.
//   initial_attitude_error  R_i(0) <- R_i(0) exp(α â_i^), â_i uniform on S²
//   initial_link_error      q_i(0) <- exp(β b̂_i^) q_i(0), b̂_i ⊥ q_i(0) uniform, ω_i rotated along
//   initial_load_offset     y(0) <- y(0) + d û
//   initial_load_velocity   ẏ(0) <- ẏ(0) + v û
enum class Perturbation { none, attitude, link, load_offset, load_velocity };
Perturbation perturbation_named(const std::string& name);

struct Distribution {
  enum class Kind { uniform, normal, loguniform, choice };
  Kind kind = Kind::uniform;
  double a = 0.0, b = 0.0;  // uniform and loguniform: [a, b]; normal: mean a, std b
  double min = -std::numeric_limits<double>::infinity();  // draws outside are drawn again
  double max = std::numeric_limits<double>::infinity();
  std::vector<std::string> choices;  // choice: each value as JSON
  std::string json;                  // as the file gave it, for sweep.json
};

struct SweepAxis {
  std::string path;  // a scenario key path (may hold "*" for every vehicle) or a perturbation
  int line = 0;      // of the axis in the sweep file
  Perturbation perturbation = Perturbation::none;
  bool random = false;
  std::vector<std::string> values;  // grid: each value as JSON, in grid order
  std::vector<std::string> labels;  // grid: each value as cases.csv writes it
  std::vector<double> sizes;        // grid of a perturbation: each size, as read
  Distribution distribution;        // random
  std::string unit;                 // "deg", "m", "m/s" for perturbations
};

struct SweepSpec {
  std::string name;       // default: the file name without its extension
  std::string file;       // the sweep file, as given
  std::string base;       // the base scenario, as resolved (relative to `file`)
  std::string base_text;  // its text
  std::vector<std::pair<std::string, std::string>> set;  // key path, value as JSON
  std::vector<int> set_lines;
  std::vector<SweepAxis> grid, random;
  std::size_t samples = 1;  // random draws per grid point
  std::uint64_t seed = 0;
  bool per_case_seeds = true;  // sensing.seed and environment.seed from the case seed
  std::vector<std::string> metrics;
  std::vector<int> metric_lines;
  enum class Save { none, summary, full } save = Save::summary;
  double settling_fraction = 0.01;   // of |e_y(0)|
  double settling_threshold = -1.0;  // [m]; >= 0 replaces the fraction
  double timeout = 0.0;              // [s] of wall time per case; 0: none
  std::string text;                  // the sweep file's text
  std::string json;                  // the resolved sweep, for sweep.json
};

// The most cases a sweep may have (docs/sweeps.md).
constexpr double max_sweep_cases = 1e8;
// The points of a grid, the product of its axes' sizes, in a double: it cannot wrap.
double grid_point_count(const std::vector<SweepAxis>& grid);

// Reads a sweep file (base relative to the file's folder). Throws ScenarioError.
SweepSpec load_sweep_file(const std::string& path);
// From text; `source` names it in messages and locates the base scenario. `base_text`,
// when given, is used instead of reading the base file (a worker elsewhere).
SweepSpec parse_sweep(const std::string& text, const std::string& source,
                      const std::string* base_text = nullptr);
// The JSON Schema of sweep files (`multilift schema --sweep`), and the table of their
// keys (`multilift schema --sweep --keys`, docs/sweeps.md), from the field list they are
// read with. The schema checks keys, forms and bounds; the reader checks the rest (key
// paths against the base scenario, distributions that can be drawn).
std::string sweep_schema();
std::string sweep_keys_markdown();

// 16 hex digits identifying the sweep file's text and the base scenario's text: a journal
// started under another hash belongs to another sweep.
std::string sweep_hash(const SweepSpec& s);

}  // namespace multilift
