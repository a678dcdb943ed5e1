#include "forestinv/config/config.hpp"

#include <filesystem>
#include <fstream>

#include "forestinv/config/sectioned_config.hpp"

namespace forestinv::config {

nlohmann::json Config::ToJson() const { return SectionsToJson(*this); }

Config Config::FromJson(const nlohmann::json& json) { return SectionsFromJson<Config>(json); }

std::vector<std::pair<std::string, std::string>> ConfigKeyHelp() { return SectionsKeyHelp<Config>(); }

void ApplyOverride(const std::string& assignment, nlohmann::json* json) {
  ApplyOverrideTo(assignment, Config().ToJson(), json);
}

Config ResolveConfig(const std::string& config_path, const std::vector<std::string>& overrides) {
  return ResolveSections<Config>(config_path, overrides);
}

void ApplyOverrideTo(const std::string& assignment, const nlohmann::json& defaults, nlohmann::json* json) {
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
  if (!defaults.contains(section)) {
    throw Error(section + ": unknown config section (in --set " + assignment + ")");
  }
  if (!defaults[section].contains(key)) {
    throw Error(section + "." + key + ": unknown key (in --set " + assignment + ")");
  }
  nlohmann::json value = nlohmann::json::parse(text, nullptr, /*allow_exceptions=*/false);
  if (value.is_discarded()) value = text;
  // A string option given a bare number ("--set input.lidar_topic=1") stays a string.
  if (defaults[section][key].is_string() && !value.is_string()) value = text;
  (*json)[section][key] = value;
}

nlohmann::json ReadConfigFile(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw Error(path + ": cannot read config file: it is a directory");
  std::ifstream in(path);
  if (!in) throw Error(path + ": cannot open config file");
  try {
    return nlohmann::json::parse(in, nullptr, /*allow_exceptions=*/true, /*ignore_comments=*/true);
  } catch (const nlohmann::json::parse_error& e) {
    throw Error(path + ": not valid JSON (" + e.what() + ")");
  } catch (const nlohmann::json::out_of_range& e) {
    // A number too large for a double (config_fuzz: "3000.0…e0000210000").
    throw Error(path + ": not usable JSON: a number out of range (" + e.what() + ")");
  }
}

}  // namespace forestinv::config
