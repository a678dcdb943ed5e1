// Peak memory (and time) of every stage of `forestinv run`, each stage run as
// its own process of the real binary so that one stage's peak does not hide
// another's: the maximum resident set size the kernel reports for the child
// (wait4's ru_maxrss). On a simulated demo survey by default, or on a survey
// given as the first argument. With --huge-scan it also writes a bag holding
// one 10-million-point scan and shows what reading it costs: it is refused
// before it is decoded (input.max_points_per_scan), in bounded memory.
//
//   build/bench/stage_memory_bench [SURVEY] [--huge-scan] [--keep DIR]
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <string>
#include <vector>

#include "forestinv/core/error.hpp"
#include "forestinv/io/pointcloud2_encode.hpp"
#include "forestinv/io/rosbag_writer.hpp"
#include "forestinv/pipeline/stages.hpp"

namespace {

namespace fs = std::filesystem;

// The forestinv binary next to this bench's folder (build/bench/.. = build/).
std::string Binary() { return (fs::read_symlink("/proc/self/exe").parent_path().parent_path() / "forestinv").string(); }

struct ChildResult {
  int exit_code = -1;
  double peak_mb = 0, seconds = 0;
  std::string output;
};

// Runs forestinv with `args`; output to `log`.
ChildResult Run(const std::vector<std::string>& args, const std::string& log) {
  const auto start = std::chrono::steady_clock::now();
  std::cout.flush();  // else the child's freopen writes our buffered lines again
  std::fflush(stdout);
  const pid_t pid = fork();
  if (pid == 0) {
    std::vector<char*> argv;
    const std::string binary = Binary();
    argv.push_back(const_cast<char*>(binary.c_str()));
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    if (!freopen(log.c_str(), "w", stdout) || !freopen(log.c_str(), "a", stderr)) _exit(126);
    execv(binary.c_str(), argv.data());
    _exit(127);
  }
  int status = 0;
  rusage usage{};
  wait4(pid, &status, 0, &usage);
  ChildResult r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  r.peak_mb = usage.ru_maxrss / 1024.0;  // kB on Linux
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  FILE* f = fopen(log.c_str(), "r");
  char buf[4096];
  while (f && fgets(buf, sizeof buf, f)) r.output += buf;
  if (f) fclose(f);
  return r;
}

// A bag with one scan of `points` points (Ouster layout, 48 bytes a point)
// among a second of 200 Hz IMU.
void WriteHugeScanBag(const std::string& path, size_t points) {
  forestinv::io::ScanPoints scan;
  const int64_t t0 = 1'700'000'000'000'000'000;
  scan.stamp_ns = t0 + 500'000'000;
  scan.frame_id = "os_lidar";
  scan.xyz_m.reserve(points);
  for (size_t i = 0; i < points; ++i) {
    const double a = 2e-6 * double(i);
    scan.xyz_m.emplace_back(float(10 * std::cos(a)), float(10 * std::sin(a)), float(i % 64) * 0.05f);
  }
  const forestinv::io::EncodedCloud cloud = forestinv::io::EncodeScan(scan, forestinv::io::DriverLayout::kOuster);
  forestinv::io::RosbagWriter bag(path, forestinv::io::BagCompression::kNone);
  for (int k = 0; k <= 200; ++k) {
    forestinv::ImuSample imu;
    imu.stamp_ns = t0 + k * 5'000'000;
    imu.accel_m_s2 = {0, 0, 9.81};
    bag.WriteImu("/imu", imu.stamp_ns, imu, 1.0, "imu");
    if (k == 100) bag.WritePointCloud2("/points", scan.stamp_ns, cloud, scan.stamp_ns, "os_lidar");
  }
  bag.Close();
}

}  // namespace

int main(int argc, char** argv) {
  std::string survey, keep;
  bool huge = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--huge-scan") huge = true;
    else if (a == "--keep" && i + 1 < argc) keep = argv[++i];
    else survey = a;
  }
  const fs::path dir = keep.empty() ? fs::temp_directory_path() / ("forestinv-memory-" + std::to_string(getpid()))
                                    : fs::path(keep);
  fs::create_directories(dir);
  const std::string log = (dir / "child.log").string();
  std::vector<std::string> extra;
  if (survey.empty()) {
    std::cout << "simulating the demo survey (demo-small, 30 s) ...\n";
    const ChildResult sim = Run({"--quiet", "simulate", "--preset", "demo-small", "--seed", "1", "--set",
                                 "platform.duration_s=30", "--overwrite", "--out", (dir / "sim").string()},
                                log);
    if (sim.exit_code != 0) {
      std::cerr << sim.output;
      return 1;
    }
    survey = (dir / "sim/survey.bag").string();
    extra = {"--set", "input.imu_from_lidar_xyz_qxyzw=[0,0,0.1,0,0,0,1]"};
  }
  const std::string work = (dir / "work").string();
  std::printf("survey: %s\n%-14s %10s %9s\n", survey.c_str(), "stage", "peak MiB", "seconds");
  bool first = true;
  for (const auto& stage : forestinv::pipeline::Stages()) {
    std::vector<std::string> args = {"--quiet", std::string(stage->Name())};
    if (first) args.push_back(survey);
    args.insert(args.end(), {"--work", work});
    args.insert(args.end(), extra.begin(), extra.end());
    first = false;
    const ChildResult r = Run(args, log);
    std::printf("%-14s %10.1f %9.2f  %s\n", std::string(stage->Name()).c_str(), r.peak_mb, r.seconds,
                r.exit_code == 0 ? "ok" : ("exit " + std::to_string(r.exit_code) + ": " + r.output).c_str());
    if (r.exit_code != 0) break;
  }
  if (huge) {
    const std::string bag = (dir / "huge_scan.bag").string();
    std::cout << "\nwriting a bag with one 10,000,000-point scan ...\n";
    WriteHugeScanBag(bag, 10'000'000);
    std::printf("bag: %.0f MiB\n", double(fs::file_size(bag)) / (1 << 20));
    for (const std::vector<std::string>& args :
         {std::vector<std::string>{"--quiet", "info", bag},
          std::vector<std::string>{"--quiet", "odometry", bag, "--work", (dir / "huge_work").string()}}) {
      const ChildResult r = Run(args, log);
      std::printf("%-14s %10.1f %9.2f  exit %d: %s", args[1].c_str(), r.peak_mb, r.seconds, r.exit_code,
                  r.output.empty() ? "\n" : r.output.c_str());
    }
  }
  if (keep.empty()) fs::remove_all(dir);
  return 0;
}
