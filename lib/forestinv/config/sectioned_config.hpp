#pragma once
// Machinery shared by every sectioned configuration (the pipeline's Config,
// the simulator's SimConfig): a struct with VisitSections(v) calling
// v("name", options) per section becomes strict JSON in/out, --set overrides
// and a key list with help text.
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "forestinv/config/option_visitor.hpp"
#include "forestinv/core/error.hpp"

namespace forestinv::config {

template <class ConfigT>
nlohmann::json SectionsToJson(const ConfigT& config) {
  nlohmann::json out = nlohmann::json::object();
  const_cast<ConfigT&>(config).VisitSections(
      [&](const char* name, const auto& options) { out[name] = ToJson(options); });
  return out;
}

// Strict: an unknown section or key, a wrong type or a failed Check() throws
// Error naming "section.key".
template <class ConfigT>
ConfigT SectionsFromJson(const nlohmann::json& json) {
  if (!json.is_object()) throw Error("config: expected a JSON object at the top level");
  ConfigT config;
  std::set<std::string> known;
  config.VisitSections([&](const char* name, auto& options) {
    known.insert(name);
    auto it = json.find(name);
    if (it != json.end()) FromJson(*it, std::string(name) + ".", &options);
  });
  for (auto it = json.begin(); it != json.end(); ++it) {
    if (known.count(it.key()) == 0) throw Error(it.key() + ": unknown config section");
  }
  return config;
}

template <class ConfigT>
std::vector<std::pair<std::string, std::string>> SectionsKeyHelp() {
  std::vector<std::pair<std::string, std::string>> out;
  ConfigT config;
  config.VisitSections([&](const char* name, auto& options) {
    using Options = std::decay_t<decltype(options)>;
    auto keys = KeyHelp<Options>(std::string(name) + ".");
    out.insert(out.end(), keys.begin(), keys.end());
  });
  return out;
}

// Applies "section.key=value" to `json`, checking the key against `defaults`
// (the JSON of a default-constructed config). The value is parsed as JSON when
// valid (numbers, true/false, arrays) and taken as a string otherwise.
void ApplyOverrideTo(const std::string& assignment, const nlohmann::json& defaults, nlohmann::json* json);

// Reads a JSON config file (comments allowed); throws Error naming the file.
nlohmann::json ReadConfigFile(const std::string& path);

// defaults < file (when not empty) < overrides, checked strictly; errors in the
// file name the file.
template <class ConfigT>
ConfigT ResolveSections(const std::string& config_path, const std::vector<std::string>& overrides) {
  nlohmann::json json = nlohmann::json::object();
  if (!config_path.empty()) {
    json = ReadConfigFile(config_path);
    try {
      (void)SectionsFromJson<ConfigT>(json);
    } catch (const Error& e) {
      throw Error(config_path + ": " + e.what());
    }
  }
  const nlohmann::json defaults = SectionsToJson(ConfigT());
  for (const std::string& assignment : overrides) ApplyOverrideTo(assignment, defaults, &json);
  return SectionsFromJson<ConfigT>(json);
}

}  // namespace forestinv::config
