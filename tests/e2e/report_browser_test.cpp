// report.html from a real run, opened in Debian's chromium (headless, kept off
// the network by a dead proxy and a resolver that resolves nothing): no script
// or console errors, every image decodes, nothing is fetched from outside; a
// screenshot is kept in <build>/test-artifacts/. A broken copy of the report is
// checked the same way to show that the check catches what it looks for.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "e2e/e2e_support.hpp"
#include "support/test_support.hpp"

namespace forestinv {
namespace {

namespace fs = std::filesystem;
using ::forestinv::testing::ReadFile;
using ::forestinv::testing::RunCommand;
using ::forestinv::testing::RunForestinv;
using ::forestinv::testing::ScratchDir;
using ::forestinv::testing::WriteFile;
using ::testing::Contains;
using ::testing::HasSubstr;

constexpr int kWidth = 1200, kHeight = 2600;

std::string Chromium() {
  for (const char* name : {"chromium", "chromium-browser"}) {
    const auto r = RunCommand(std::string("command -v ") + name);
    if (r.exit_code == 0) return r.output.substr(0, r.output.find('\n'));
  }
  return "";
}

// Headless, no sandbox (tests may run as root), no GPU, and no network: every
// request goes to a closed local port and no host name resolves.
std::string ChromiumCommand(const std::string& chromium, const std::string& profile, const std::string& action,
                            const std::string& page) {
  return "HOME=" + e2e::Quote(profile) + " timeout 60 " + e2e::Quote(chromium) +
         " --headless --no-sandbox --disable-gpu --disable-dev-shm-usage --no-first-run"
         " --no-default-browser-check --disable-extensions --disable-background-networking --disable-sync"
         " --disable-component-update --disable-default-apps --proxy-server=127.0.0.1:9"
         " '--proxy-bypass-list=<-loopback>' '--host-resolver-rules=MAP * ~NOTFOUND'"
         " --user-data-dir=" + e2e::Quote(profile + "/user-data") + " --window-size=" + std::to_string(kWidth) + "," +
         std::to_string(kHeight) + " " + action + " " + e2e::Quote("file://" + page) + " 2>/dev/null";
}

// The check script's findings for `html` (written next to the report, so
// relative paths would resolve as they do for the report).
nlohmann::json CheckInBrowser(const std::string& chromium, const std::string& profile, const std::string& html,
                              const std::string& page) {
  const std::string script = ReadFile(FORESTINV_SOURCE_DIR "/tests/e2e/report_check.js");
  std::string checked = html;
  const size_t head = checked.find("<head>");
  checked.insert(head == std::string::npos ? 0 : head + 6, "\n<script>\n" + script + "</script>\n");
  WriteFile(page, checked);
  const auto r = RunCommand(ChromiumCommand(chromium, profile, "--virtual-time-budget=5000 --dump-dom", page));
  // "{" tells the findings from the script's own text, which the DOM holds too.
  const size_t begin = r.output.find("FORESTINV_CHECK {");
  const size_t end = begin == std::string::npos ? begin : r.output.find(" END_CHECK", begin);
  if (begin == std::string::npos || end == std::string::npos) {
    ADD_FAILURE() << "no findings from chromium (exit " << r.exit_code << "): " << r.output.substr(0, 2000);
    return nlohmann::json::object();
  }
  const size_t from = begin + std::string("FORESTINV_CHECK ").size();
  return nlohmann::json::parse(r.output.substr(from, end - from));
}

TEST(ReportBrowserTest, ReportRendersWithoutErrorsAndEveryImageLoads) {
  const std::string chromium = Chromium();
  if (chromium.empty()) GTEST_SKIP() << "chromium is not installed (apt-get install chromium): browser test skipped";
  ScratchDir dir;
  ASSERT_EQ(e2e::SimulateTinySurvey(dir / "sim", 31, 3.0), "");
  const std::string work = dir / "work";
  const auto run = RunForestinv("--quiet " + e2e::RunArguments(dir / "sim/truth_map.pcd", work));
  ASSERT_EQ(run.exit_code, 0) << run.output;
  const std::string report = work + "/report/report.html";
  const std::string html = ReadFile(report);
  const std::string profile = dir / "chromium";

  const auto found = CheckInBrowser(chromium, profile, html, work + "/report/report.checked.html");
  ASSERT_TRUE(found.contains("images")) << found.dump();
  EXPECT_GE(found["images"].get<int>(), 3) << "stem map, DBH histogram, height over DBH";
  EXPECT_EQ(found["broken"], nlohmann::json::array()) << found.dump();
  EXPECT_EQ(found["problems"], nlohmann::json::array()) << found.dump();
  EXPECT_EQ(found["external"], nlohmann::json::array()) << "report.html is to be self-contained";
  for (const auto& size : found["sizes"]) EXPECT_GE(size[0].get<int>(), 200) << found.dump();
  EXPECT_GT(found["text"].get<int>(), 500);

  // The screenshot, kept with the report in the build tree for a person to look at.
  const fs::path artifacts = fs::path(FORESTINV_BINARY).parent_path() / "test-artifacts";
  fs::create_directories(artifacts);
  const std::string shot = (artifacts / "report.png").string();
  fs::remove(shot);
  fs::copy_file(report, artifacts / "report.html", fs::copy_options::overwrite_existing);
  RunCommand(ChromiumCommand(chromium, profile, "--screenshot=" + e2e::Quote(shot), report));
  const std::string png = ReadFile(shot);
  ASSERT_GT(png.size(), 24u) << "no screenshot at " << shot;
  EXPECT_EQ(png.substr(1, 3), "PNG");
  const auto be32 = [&](size_t at) {
    return (uint32_t(uint8_t(png[at])) << 24) | (uint32_t(uint8_t(png[at + 1])) << 16) |
           (uint32_t(uint8_t(png[at + 2])) << 8) | uint32_t(uint8_t(png[at + 3]));
  };
  EXPECT_EQ(be32(16), uint32_t(kWidth));  // IHDR
  EXPECT_EQ(be32(20), uint32_t(kHeight));
  EXPECT_GT(png.size(), 50000u) << "a blank page compresses to a few KiB";
  std::cout << "screenshot: " << shot << " (" << png.size() / 1024 << " KiB)\n";

  // A broken copy: a corrupt image, one from the network, a console error.
  std::string broken = html;
  const size_t data = broken.find("base64,");
  ASSERT_NE(data, std::string::npos);
  broken.replace(data + 7, 40, std::string(40, 'A'));
  const size_t body = broken.find("<body>");
  ASSERT_NE(body, std::string::npos);
  broken.insert(body + 6, "<img src=\"http://example.com/tree.png\" alt=\"remote\">"
                          "<script>console.error('boom')</script>");
  const auto bad = CheckInBrowser(chromium, profile, broken, work + "/report/report.broken.html");
  ASSERT_TRUE(bad.contains("broken")) << bad.dump();
  EXPECT_EQ(bad["broken"].size(), 2u) << bad.dump();
  EXPECT_THAT(bad["broken"], Contains("remote")) << "the network must be unreachable";
  EXPECT_THAT(bad["problems"], Contains("console.error: boom"));
  EXPECT_THAT(bad["external"], Contains("http://example.com/tree.png"));
}

}  // namespace
}  // namespace forestinv
