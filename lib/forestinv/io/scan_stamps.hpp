#pragma once
// The stamps of a scan folder's scans (see scan_folder.hpp): times.txt or
// timestamps.txt, one stamp per line in scan order or "name stamp" per line,
// or else the scan names themselves. Stamps are parsed from text to integer
// nanoseconds without passing through a double.
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace forestinv::io {

// Seconds as text to nanoseconds ("0.103", "-1.5", "1.037359e-01"). False when
// the text is not a number of seconds.
bool ParseSecondsNs(const std::string& s, int64_t* ns);

// A stamp: seconds, or nanoseconds when it is an integer above 1e12.
bool ParseStampNs(const std::string& s, int64_t* ns);

struct ScanEntry {
  std::filesystem::path file;
  int64_t stamp_ns = 0;  // sensor clock, before input.lidar_time_offset_s
  std::string origin;    // where the stamp came from, for errors: "times.txt line 4"
};

// Fills the stamps from times.txt/timestamps.txt (in `root`, else in
// `scan_dir`), or from the scan names. Throws Error naming the stamps file and
// line, or the folder, when a stamp is missing, unreadable or matches no scan.
void AssignStamps(const std::filesystem::path& root, const std::filesystem::path& scan_dir,
                  std::vector<ScanEntry>& scans);

}  // namespace forestinv::io
