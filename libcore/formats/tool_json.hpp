// The envelope every JSON output of the toolkit shares: an object with "schema" ("tool/N"),
// "provenance" (data-model.md), "parameters" and "results". One reader for it, so every typed
// reader refuses foreign files with the same words.
#pragma once
#include <nlohmann/json.hpp>

#include <string>

namespace gran::tool_json {

// Reads `path` ("-" = stdin) and returns the object; throws gran::DataError(path, ...) when it is
// not a JSON object ("not a JSON object") or its schema does not start with `tool` + "/"
// ("not a TOOL output (schema ...)").
nlohmann::json read(const std::string& path, const std::string& tool);

// The document as written: dump(1) and a final newline, atomically (io::write_text_atomic).
void write(const std::string& path, const nlohmann::json& doc);

}  // namespace gran::tool_json
