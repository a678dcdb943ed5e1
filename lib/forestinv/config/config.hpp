#pragma once
// The resolved configuration: one Options struct per section. Precedence is
// defaults < --config FILE < --set key=value; every key is checked strictly.
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "forestinv/config/cluster_options.hpp"
#include "forestinv/config/dem_options.hpp"
#include "forestinv/config/fit_dbh_options.hpp"
#include "forestinv/config/general_options.hpp"
#include "forestinv/config/input_options.hpp"
#include "forestinv/config/odometry_options.hpp"
#include "forestinv/config/report_options.hpp"
#include "forestinv/config/segment_options.hpp"

namespace forestinv::config {

struct Config {
  GeneralOptions general;
  InputOptions input;
  OdometryOptions odometry;
  SegmentOptions segment;
  DemOptions dem;
  ClusterOptions cluster;
  FitDbhOptions fit_dbh;
  ReportOptions report;

  // Calls v(section_name, options) for every section, in a fixed order. Stage
  // issues add their section here.
  template <class V>
  void VisitSections(V&& v) {
    v("general", general);
    v("input", input);
    v("odometry", odometry);
    v("segment", segment);
    v("dem", dem);
    v("cluster", cluster);
    v("fit_dbh", fit_dbh);
    v("report", report);
  }
  template <class V>
  void VisitSections(V&& v) const {
    const_cast<Config*>(this)->VisitSections(std::forward<V>(v));
  }

  nlohmann::json ToJson() const;
  // Strict: an unknown section or key, a wrong type or a failed Check() throws
  // Error naming "section.key".
  static Config FromJson(const nlohmann::json& json);
};

// Every key as "section.key" with its help text, for --print-config and --help.
std::vector<std::pair<std::string, std::string>> ConfigKeyHelp();

// Applies one "section.key=value" override to `json`. The value is parsed as
// JSON when it is valid JSON (numbers, true/false, arrays) and taken as a
// string otherwise. Throws Error on a malformed assignment or unknown key.
void ApplyOverride(const std::string& assignment, nlohmann::json* json);

// defaults < the JSON file at `config_path` (when not empty) < `overrides`.
// Throws Error naming the file or the key.
Config ResolveConfig(const std::string& config_path, const std::vector<std::string>& overrides);

}  // namespace forestinv::config
