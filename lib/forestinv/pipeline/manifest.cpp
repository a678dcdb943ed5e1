#include "forestinv/pipeline/manifest.hpp"

#include <chrono>
#include <ctime>
#include <filesystem>
#include <fstream>

#include "forestinv/core/error.hpp"
#include "forestinv/pipeline/work_dir.hpp"

namespace forestinv::pipeline {
namespace {

constexpr int kManifestFormat = 1;

nlohmann::json FingerprintMap(const std::map<std::string, Fingerprint>& m) {
  nlohmann::json out = nlohmann::json::object();
  for (const auto& [k, v] : m) out[k] = ToJson(v);
  return out;
}

std::map<std::string, Fingerprint> FingerprintMapFromJson(const nlohmann::json& j) {
  std::map<std::string, Fingerprint> out;
  for (auto it = j.begin(); it != j.end(); ++it) out[it.key()] = FingerprintFromJson(it.value());
  return out;
}

}  // namespace

nlohmann::json ToJson(const Fingerprint& fp) {
  return {{"size_bytes", fp.size_bytes}, {"mtime_ns", fp.mtime_ns}, {"hash", fp.head_tail_hash}};
}

Fingerprint FingerprintFromJson(const nlohmann::json& json) {
  Fingerprint fp;
  fp.size_bytes = json.at("size_bytes").get<uint64_t>();
  fp.mtime_ns = json.at("mtime_ns").get<int64_t>();
  fp.head_tail_hash = json.at("hash").get<std::string>();
  return fp;
}

std::string ParamsHash(const nlohmann::json& params) { return HashHex(HashString(params.dump())); }

std::string NowIso8601() {
  const std::time_t t = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof(buf), "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

Manifest Manifest::Load(const std::string& path) {
  Manifest m;
  if (!std::filesystem::exists(path)) return m;
  std::ifstream in(path);
  try {
    const nlohmann::json j = nlohmann::json::parse(in);
    if (j.value("format", 0) != kManifestFormat) {
      throw Error("unsupported manifest format " + std::to_string(j.value("format", 0)));
    }
    if (j.contains("log")) {
      m.log_path = j["log"].at("path").get<std::string>();
      m.log_fingerprint = FingerprintFromJson(j["log"].at("fingerprint"));
    }
    for (auto it = j.at("stages").begin(); it != j.at("stages").end(); ++it) {
      const nlohmann::json& s = it.value();
      StageRecord r;
      r.status = s.at("status").get<std::string>();
      r.version = s.at("version").get<int>();
      r.params = s.at("params");
      r.params_hash = s.at("params_hash").get<std::string>();
      r.inputs = FingerprintMapFromJson(s.at("inputs"));
      r.outputs = FingerprintMapFromJson(s.at("outputs"));
      r.started_at = s.value("started_at", "");
      r.duration_s = s.value("duration_s", 0.0);
      r.threads = s.value("threads", 0);
      r.metrics = s.value("metrics", nlohmann::json::object());
      r.error = s.value("error", "");
      m.stages[it.key()] = r;
    }
  } catch (const std::exception& e) {
    throw Error(path + ": corrupt manifest (" + e.what() + "); delete it to start this work folder afresh");
  }
  return m;
}

void Manifest::Save(const std::string& path) const {
  nlohmann::json j;
  j["format"] = kManifestFormat;
  if (!log_path.empty()) j["log"] = {{"path", log_path}, {"fingerprint", ToJson(log_fingerprint)}};
  j["stages"] = nlohmann::json::object();
  for (const auto& [name, r] : stages) {
    j["stages"][name] = {{"status", r.status},
                         {"version", r.version},
                         {"params", r.params},
                         {"params_hash", r.params_hash},
                         {"inputs", FingerprintMap(r.inputs)},
                         {"outputs", FingerprintMap(r.outputs)},
                         {"started_at", r.started_at},
                         {"duration_s", r.duration_s},
                         {"threads", r.threads},
                         {"metrics", r.metrics},
                         {"error", r.error}};
  }
  WriteFileAtomic(path, j.dump(2) + "\n");
}

}  // namespace forestinv::pipeline
