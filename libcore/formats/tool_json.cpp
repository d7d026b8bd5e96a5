#include "formats/tool_json.hpp"

#include "base/errors.hpp"
#include "io/atomic_file.hpp"

namespace gran::tool_json {

nlohmann::json read(const std::string& path, const std::string& tool) {
  nlohmann::json j = nlohmann::json::parse(io::read_text(path), nullptr, false);
  if (j.is_discarded() || !j.is_object()) throw DataError(path, "not a JSON object");
  if (!j.contains("schema") || !j["schema"].is_string() || j["schema"].get<std::string>().rfind(tool + "/", 0) != 0)
    throw DataError(path, "not " + std::string(tool.find_first_of("aeiou") == 0 ? "an " : "a ") + tool + " output (schema " +
                              (j.contains("schema") ? j["schema"].dump() : std::string("missing")) + ")");
  return j;
}

void write(const std::string& path, const nlohmann::json& doc) { io::write_text_atomic(path, doc.dump(1) + "\n"); }

}  // namespace gran::tool_json
