#pragma once
// The scenario format described from its field list (Scenario::describe()): a JSON
// Schema (draft 2020-12) that editors use to complete and check scenario files
// (yaml-language-server), and the key reference of docs/scenarios.md.
#include <string>
#include <vector>

#include "multilift/spec/archive.hpp"

namespace multilift {

// The JSON Schema of a file whose fields `describe` lists (the scenario's, a sweep's),
// as JSON text ending in a newline; `also_required` are keys the reader requires in
// words of its own.
std::string file_schema(const Describe& describe, const std::string& id, const std::string& title,
                        const std::string& description,
                        const std::vector<std::string>& also_required = {});
// A Markdown table of every key `describe` lists: type and unit, default, meaning.
std::string keys_markdown(const Describe& describe);

// The JSON Schema of a scenario file, as JSON text ending in a newline. It checks the
// keys, types and simple bounds; the loader checks everything else (unit vectors,
// one entry per vehicle, the formation conditions).
std::string scenario_schema();

// A Markdown table of every key: type and unit, default, meaning.
std::string scenario_keys_markdown();
// The unit of a scenario key as that table gives it ("kg" for payload.mass; a vehicle's
// by number or '*': vehicles.2.mass, vehicles.*.mass), or "" for a key without one.
std::string scenario_key_unit(const std::string& path);

// A Markdown table of the columns of trajectory.csv: the core ones (the output
// contract) and those of the controllers, with their Python names, units and meaning.
std::string log_columns_markdown();

}  // namespace multilift
