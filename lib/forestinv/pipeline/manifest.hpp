#pragma once
// manifest.json: what each stage did, with what, and whether it is complete.
// A stage's record is `ok` only after its outputs are in place; while it runs
// the record says `running`, so a crash or kill never looks complete.
#include <nlohmann/json.hpp>
#include <map>
#include <string>

#include "forestinv/core/hashing.hpp"

namespace forestinv::pipeline {

struct StageRecord {
  std::string status;  // "ok", "running", "failed"
  int version = 0;
  nlohmann::json params = nlohmann::json::object();
  std::string params_hash;
  std::map<std::string, Fingerprint> inputs;   // as read when the stage ran
  std::map<std::string, Fingerprint> outputs;  // as written
  std::string started_at;                      // ISO 8601 UTC
  double duration_s = 0;
  int threads = 0;
  nlohmann::json metrics = nlohmann::json::object();
  std::string error;
};

struct Manifest {
  std::string log_path;  // absolute path of the survey log
  Fingerprint log_fingerprint;
  std::map<std::string, StageRecord> stages;

  // A missing file gives an empty manifest; a corrupt one throws Error naming it.
  static Manifest Load(const std::string& path);
  void Save(const std::string& path) const;  // atomic
};

nlohmann::json ToJson(const Fingerprint& fp);
Fingerprint FingerprintFromJson(const nlohmann::json& json);
std::string ParamsHash(const nlohmann::json& params);
std::string NowIso8601();

}  // namespace forestinv::pipeline
