#pragma once
// The scenario format described from its field list (Scenario::describe()): a JSON
// Schema (draft 2020-12) that editors use to complete and check scenario files
// (yaml-language-server), and the key reference of docs/scenarios.md.
#include <string>

namespace multilift {

// The JSON Schema of a scenario file, as JSON text ending in a newline. It checks the
// keys, types and simple bounds; the loader checks everything else (unit vectors,
// one entry per vehicle, the formation conditions).
std::string scenario_schema();

// A Markdown table of every key: type and unit, default, meaning.
std::string scenario_keys_markdown();

// A Markdown table of the columns of trajectory.csv: the core ones (the output
// contract) and those of the controllers, with their Python names, units and meaning.
std::string log_columns_markdown();

}  // namespace multilift
