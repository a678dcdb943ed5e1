#include "forestinv/pipeline/runner.hpp"

#include <malloc.h>

#include <tbb/global_control.h>

#include <chrono>
#include <filesystem>
#include <memory>
#include <set>
#include <thread>

#include "forestinv/core/error.hpp"
#include "forestinv/core/logging.hpp"
#include "forestinv/pipeline/manifest.hpp"
#include "forestinv/pipeline/work_dir.hpp"

namespace fs = std::filesystem;

namespace forestinv::pipeline {
namespace {

// "cluster.eps_m 0.3 → 0.25" for every key whose value differs.
std::string ChangedParams(const nlohmann::json& before, const nlohmann::json& after) {
  const nlohmann::json patch = nlohmann::json::diff(before, after);
  std::vector<std::string> keys;
  for (const auto& op : patch) {
    std::string path = op.value("path", "");
    if (!path.empty() && path[0] == '/') path.erase(0, 1);
    for (char& c : path) {
      if (c == '/') c = '.';
    }
    if (std::find(keys.begin(), keys.end(), path) == keys.end()) keys.push_back(path);
  }
  std::string out;
  for (const auto& k : keys) out += (out.empty() ? "" : ", ") + k;
  return out;
}

// Below this much free space after a stage, its outputs are not trusted.
constexpr uint64_t kMinFreeBytesAfterStage = 64 * 1024;

double SecondsSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

const Stage* ProducerOf(const StageList& stages, const std::string& output) {
  for (const auto& s : stages) {
    for (const auto& o : s->Outputs()) {
      if (o == output) return s.get();
    }
  }
  return nullptr;
}

size_t IndexOf(const StageList& stages, const std::string& name, const char* what) {
  for (size_t i = 0; i < stages.size(); ++i) {
    if (stages[i]->Name() == name) return i;
  }
  std::string known;
  for (const auto& s : stages) known += (known.empty() ? "" : ", ") + std::string(s->Name());
  throw Error(std::string(what) + " " + name + ": no such stage (stages: " +
              (known.empty() ? "none" : known) + ")");
}

class RunState {
 public:
  RunState(const StageList& stages, const config::Config& config, const RunRequest& request)
      : stages_(stages),
        config_(config),
        request_(request),
        work_(request.work_dir),
        control_(request.control != nullptr ? request.control : &own_control_) {
    control_->SetStopHandler([this](const std::string& why) { return RecordStop(why); });
  }
  ~RunState() { control_->SetStopHandler(nullptr); }
  RunState(const RunState&) = delete;
  RunState& operator=(const RunState&) = delete;

  RunReport Execute();

 private:
  std::string StaleReason(const Stage& stage, const std::string& log_path) const;
  void RunOne(const Stage& stage, const std::string& log_path);
  Fingerprint InputFingerprint(const std::string& input, const std::string& log_path) const;
  std::string RecordStop(const std::string& why);

  const StageList& stages_;
  const config::Config& config_;
  const RunRequest& request_;
  WorkDir work_;
  Manifest manifest_;
  std::set<std::string> regenerated_;  // outputs that this run (re)writes
  InputKind kind_ = InputKind::kSurveyLog;
  RunControl own_control_;
  RunControl* control_;
  std::unique_ptr<WorkDirLock> lock_;
  // Guarded by control_'s lock: the stage running now, the next one to consider.
  std::string current_, next_;
  std::chrono::steady_clock::time_point started_;
};

Fingerprint RunState::InputFingerprint(const std::string& input, const std::string& log_path) const {
  return FingerprintPath(input == kLogInput ? log_path : work_.Path(input));
}

std::string RunState::StaleReason(const Stage& stage, const std::string& log_path) const {
  const std::string name(stage.Name());
  const auto it = manifest_.stages.find(name);
  if (request_.force) return "forced";
  if (it == manifest_.stages.end()) return "never run";
  const StageRecord& r = it->second;
  if (r.status != "ok") return "previous run " + r.status + (r.error.empty() ? "" : ": " + r.error);
  if (r.version != stage.Version()) {
    return "stage version " + std::to_string(r.version) + " → " + std::to_string(stage.Version());
  }
  const nlohmann::json params = stage.Params(config_);
  if (ParamsHash(params) != r.params_hash) return "params changed: " + ChangedParams(r.params, params);
  for (const auto& input : stage.Inputs(kind_)) {
    if (regenerated_.count(input) != 0) return "input " + input + " regenerated";
    const auto rec = r.inputs.find(input);
    const std::string shown = input == kLogInput ? "survey log" : "input " + input;
    if (input == kLogInput ? log_path.empty() : !fs::exists(work_.Path(input))) return shown + " missing";
    if (rec == r.inputs.end() || rec->second != InputFingerprint(input, log_path)) {
      return shown + " changed";
    }
  }
  for (const auto& output : stage.Outputs()) {
    const auto rec = r.outputs.find(output);
    if (!fs::exists(work_.Path(output))) return "output " + output + " missing";
    if (rec == r.outputs.end() || rec->second != FingerprintPath(work_.Path(output))) {
      return "output " + output + " changed since it was written";
    }
  }
  return "";
}

void RunState::RunOne(const Stage& stage, const std::string& log_path) {
  const std::string name(stage.Name());
  // Inputs must exist before anything is touched; a missing one names its producer.
  for (const auto& input : stage.Inputs(kind_)) {
    if (input == kLogInput) {
      if (log_path.empty()) {
        throw Error(name + ": no survey log; give one (forestinv run LOG --work " + work_.root() + ")");
      }
      continue;
    }
    if (!fs::exists(work_.Path(input))) {
      const Stage* producer = ProducerOf(stages_, input);
      throw Error(name + ": missing input " + work_.Path(input) +
                  (producer ? "; run `forestinv " + std::string(producer->Name()) + " --work " +
                                  work_.root() + "` first (or `forestinv run`)"
                            : ""));
    }
  }
  const int threads = ResolveThreads(config_.general.threads);
  StageRecord record;
  record.status = "running";
  record.version = stage.Version();
  record.params = stage.Params(config_);
  record.params_hash = ParamsHash(record.params);
  record.started_at = NowIso8601();
  record.threads = threads;
  for (const auto& input : stage.Inputs(kind_)) record.inputs[input] = InputFingerprint(input, log_path);
  StageContext context;
  {
    const auto hold = control_->Hold();
    // Keep the previous record's outputs: they are still the ones on disk.
    if (auto prev = manifest_.stages.find(name); prev != manifest_.stages.end()) {
      record.outputs = prev->second.outputs;
    }
    manifest_.stages[name] = record;
    try {
      manifest_.Save(work_.ManifestPath());
      context.out_dir = work_.PrepareTempStageDir(name);
    } catch (const std::exception& e) {
      throw Error(name + ": " + e.what());
    }
    current_ = name;
    started_ = std::chrono::steady_clock::now();
  }

  ScopedFileLog file_log(work_.LogPath(name));
  spdlog::info("{}: running", name);
  context.config = &config_;
  context.work_dir = work_.root();
  context.log_path = log_path;
  context.input_kind = kind_;
  context.threads = threads;
  StageResult result;
  try {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism,
                              static_cast<size_t>(threads));
    result = stage.Run(context);
    const std::string prefix = name + "/";
    for (const auto& output : stage.Outputs()) {
      const std::string in_tmp = (fs::path(context.out_dir) / output.substr(prefix.size())).string();
      if (!fs::exists(in_tmp)) throw Error("did not write its output " + output);
    }
    // A writer that lost its last buffer to ENOSPC may not have noticed; a disk
    // that is full now means the outputs cannot be trusted.
    const uint64_t free_bytes = work_.FreeBytes();
    if (free_bytes < kMinFreeBytesAfterStage) {
      throw Error("disk full: " + std::to_string(free_bytes / 1024) + " KiB left on " + work_.root() +
                  " after writing the outputs; they were discarded");
    }
    KillPointForTests(name, "before-commit");
    const auto hold = control_->Hold();
    work_.CommitStageDir(name);
    KillPointForTests(name, "after-commit");
    StageRecord& done = manifest_.stages[name];
    done.status = "ok";
    done.duration_s = SecondsSince(started_);
    done.metrics = result.metrics;
    done.outputs.clear();
    for (const auto& output : stage.Outputs()) {
      done.outputs[output] = FingerprintPath(work_.Path(output));
      regenerated_.insert(output);
    }
    manifest_.Save(work_.ManifestPath());
    current_.clear();
  } catch (const std::exception& e) {
    const auto hold = control_->Hold();
    current_.clear();
    // Free what the stage wrote first: on a full disk the record needs the room.
    work_.DiscardTempStageDir(name);
    StageRecord& failed = manifest_.stages[name];
    failed.status = "failed";
    failed.error = e.what();
    failed.duration_s = SecondsSince(started_);
    std::string unrecorded;
    try {
      manifest_.Save(work_.ManifestPath());
    } catch (const std::exception& save_error) {
      // The record on disk still says `running`, which is never taken for done.
      unrecorded = " (not recorded in the manifest: " + std::string(save_error.what()) + ")";
    }
    // Into the stage's log only: main prints the error once on the terminal.
    spdlog::debug("{}: failed: {}", name, e.what());
    throw Error(name + ": " + e.what() + unrecorded);
  }
  // What the stage freed goes back to the system before the next stage runs:
  // malloc keeps freed heap (and each worker thread's arena) for reuse, and
  // the odometry's maps left ~0.2 GB of it under the next stage's own peak.
  ::malloc_trim(0);
  const StageRecord& done = manifest_.stages[name];
  for (const auto& w : result.warnings) spdlog::warn("{}: {}", name, w);
  spdlog::info("{}: done in {:.2f} s", name, done.duration_s);
}

// Called by RunControl::Stop() under its lock: no commit is in progress.
std::string RunState::RecordStop(const std::string& why) {
  std::string done;
  for (const auto& s : stages_) {
    const auto it = manifest_.stages.find(std::string(s->Name()));
    if (it != manifest_.stages.end() && it->second.status == "ok" && it->first != current_) {
      done += (done.empty() ? "" : ", ") + it->first;
    }
  }
  done = " (done: " + (done.empty() ? std::string("none") : done) + ")";
  if (current_.empty()) return (next_.empty() ? std::string("after the run") : "before stage " + next_) + done;
  StageRecord& r = manifest_.stages[current_];
  r.status = "interrupted";
  r.error = why;
  r.duration_s = SecondsSince(started_);
  try {
    manifest_.Save(work_.ManifestPath());
  } catch (const std::exception&) {
    // Still `running` on disk: just as safe, only less telling.
  }
  return "during stage " + current_ + done;
}

RunReport RunState::Execute() {
  if (stages_.empty()) throw Error("no pipeline stages are available in this build yet");
  for (const auto& s : stages_) {
    const std::string prefix = std::string(s->Name()) + "/";
    for (const auto& o : s->Outputs()) {
      if (o.rfind(prefix, 0) != 0) throw Error(std::string(s->Name()) + ": output " + o + " outside its folder");
    }
  }
  const size_t first = request_.from.empty() ? 0 : IndexOf(stages_, request_.from, "--from");
  const size_t last = request_.to.empty() ? stages_.size() - 1 : IndexOf(stages_, request_.to, "--to");
  if (first > last) throw Error("--from " + request_.from + " comes after --to " + request_.to);

  // A missing log is refused before the work directory exists: a typo leaves nothing behind.
  if (!request_.log_path.empty() && !fs::exists(request_.log_path)) {
    throw Error(request_.log_path + ": no such file or folder");
  }
  if (!request_.dry_run) {
    work_.Create();
    lock_ = std::make_unique<WorkDirLock>(work_);
    for (const auto& s : stages_) work_.RecoverInterruptedCommit(std::string(s->Name()));
  }
  manifest_ = Manifest::Load(work_.ManifestPath());
  std::string log_path = manifest_.log_path;
  if (!request_.log_path.empty()) {
    log_path = fs::absolute(request_.log_path).lexically_normal().string();
  }
  if (!request_.dry_run) {
    const auto hold = control_->Hold();
    if (!log_path.empty()) {
      manifest_.log_path = log_path;
      manifest_.log_fingerprint = FingerprintPath(log_path);
    }
    WriteFileAtomic(work_.ResolvedConfigPath(), config_.ToJson().dump(2) + "\n");
    manifest_.Save(work_.ManifestPath());
  }

  kind_ = log_path.empty() ? InputKind::kSurveyLog : InputKindOf(log_path);
  RunReport report;
  for (size_t i = first; i <= last; ++i) {
    const Stage& stage = *stages_[i];
    {
      const auto hold = control_->Hold();
      next_ = std::string(stage.Name());
    }
    StagePlan plan{std::string(stage.Name()), false, ""};
    if (!stage.AppliesTo(kind_)) {
      plan.reason = std::string("not needed for a ") + InputKindName(kind_);
      report.plan.push_back(plan);
      spdlog::info("{}: {}, skipped", plan.name, plan.reason);
      continue;
    }
    plan.reason = StaleReason(stage, log_path);
    plan.will_run = !plan.reason.empty();
    if (!plan.will_run) plan.reason = "up to date";
    report.plan.push_back(plan);
    if (!plan.will_run) {
      spdlog::info("{}: up to date, skipped", plan.name);
      continue;
    }
    if (request_.dry_run) {
      spdlog::info("{}: would run ({})", plan.name, plan.reason);
      for (const auto& o : stage.Outputs()) regenerated_.insert(o);
      continue;
    }
    spdlog::info("{}: {}", plan.name, plan.reason);
    RunOne(stage, log_path);
    report.ran.push_back(plan.name);
  }
  const auto hold = control_->Hold();
  next_.clear();
  return report;
}

}  // namespace

std::string RunControl::Stop(const std::string& why) {
  std::unique_lock<std::mutex> lock(mutex_);
  stopped_ = true;
  return handler_ ? handler_(why) : "after the run";
}

std::unique_lock<std::mutex> RunControl::Hold() {
  std::unique_lock<std::mutex> lock(mutex_);
  stopped_cv_.wait(lock, [this] { return !stopped_; });  // once stopped, for good
  return lock;
}

void RunControl::SetStopHandler(std::function<std::string(const std::string& why)> handler) {
  const std::unique_lock<std::mutex> lock(mutex_);
  handler_ = std::move(handler);
}

int ResolveThreads(int threads_option) {
  if (threads_option > 0) return threads_option;
  return std::max(1u, std::thread::hardware_concurrency());
}

Runner::Runner(const StageList& stages, const config::Config& config) : stages_(stages), config_(config) {}

RunReport Runner::Run(const RunRequest& request) const {
  RunState state(stages_, config_, request);
  return state.Execute();
}

}  // namespace forestinv::pipeline
