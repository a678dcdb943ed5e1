#include "forestinv/config/config.hpp"

#include <fstream>
#include <set>

#include "forestinv/config/option_visitor.hpp"
#include "forestinv/core/error.hpp"

namespace forestinv::config {

nlohmann::json Config::ToJson() const {
  nlohmann::json out = nlohmann::json::object();
  VisitSections([&](const char* name, const auto& options) { out[name] = config::ToJson(options); });
  return out;
}

Config Config::FromJson(const nlohmann::json& json) {
  if (!json.is_object()) throw Error("config: expected a JSON object at the top level");
  Config config;
  std::set<std::string> known;
  config.VisitSections([&](const char* name, auto& options) {
    known.insert(name);
    auto it = json.find(name);
    if (it != json.end()) config::FromJson(*it, std::string(name) + ".", &options);
  });
  for (auto it = json.begin(); it != json.end(); ++it) {
    if (known.count(it.key()) == 0) throw Error(it.key() + ": unknown config section");
  }
  return config;
}

std::vector<std::pair<std::string, std::string>> ConfigKeyHelp() {
  std::vector<std::pair<std::string, std::string>> out;
  Config config;
  config.VisitSections([&](const char* name, auto& options) {
    using Options = std::decay_t<decltype(options)>;
    auto keys = KeyHelp<Options>(std::string(name) + ".");
    out.insert(out.end(), keys.begin(), keys.end());
  });
  return out;
}

void ApplyOverride(const std::string& assignment, nlohmann::json* json) {
  const size_t eq = assignment.find('=');
  const size_t dot = assignment.find('.');
  if (eq == std::string::npos || dot == std::string::npos || dot > eq || dot == 0 ||
      dot + 1 == eq) {
    throw Error("--set " + assignment + ": expected section.key=value");
  }
  const std::string section = assignment.substr(0, dot);
  const std::string key = assignment.substr(dot + 1, eq - dot - 1);
  const std::string text = assignment.substr(eq + 1);
  // Only keys that exist may be set, so a typo fails here, before any stage.
  const nlohmann::json defaults = Config().ToJson();
  if (!defaults.contains(section)) throw Error(section + ": unknown config section (in --set " + assignment + ")");
  if (!defaults[section].contains(key)) throw Error(section + "." + key + ": unknown key (in --set " + assignment + ")");
  nlohmann::json value = nlohmann::json::parse(text, nullptr, /*allow_exceptions=*/false);
  if (value.is_discarded()) value = text;
  // A string option given a bare number ("--set input.lidar_topic=1") stays a string.
  if (defaults[section][key].is_string() && !value.is_string()) value = text;
  (*json)[section][key] = value;
}

Config ResolveConfig(const std::string& config_path, const std::vector<std::string>& overrides) {
  nlohmann::json json = nlohmann::json::object();
  if (!config_path.empty()) {
    std::ifstream in(config_path);
    if (!in) throw Error(config_path + ": cannot open config file");
    try {
      json = nlohmann::json::parse(in, nullptr, /*allow_exceptions=*/true, /*ignore_comments=*/true);
    } catch (const nlohmann::json::parse_error& e) {
      throw Error(config_path + ": not valid JSON (" + e.what() + ")");
    }
    try {
      (void)Config::FromJson(json);
    } catch (const Error& e) {
      throw Error(config_path + ": " + e.what());
    }
  }
  for (const std::string& assignment : overrides) ApplyOverride(assignment, &json);
  return Config::FromJson(json);
}

}  // namespace forestinv::config
