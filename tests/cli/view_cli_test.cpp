// tests/cli/view_cli_test: `rrr view` as a user meets it. It serves the `rrr demo` output; headless
// Chromium (Debian's, with SwiftShader for WebGL) loads the page: the screenshot's scene is not blank
// (pixel variance), the page reports no error, and its frame count is the folder's. The live test
// loads the page on a folder of a few frames, adds the rest once the page has asked for the frames,
// and the page's final DOM shows them all. Skipped, saying so, where chromium or three.js (tools/npm/,
// scripts/setup.sh) is missing.
#include <signal.h>

#include <gtest/gtest.h>

#include <filesystem>
#include <regex>
#include <thread>

#include "rrr/io/image_io.h"
#include "tests/cli/rrr_process.h"
#include "tests/cli/run_command.h"
#include "tests/common/temp_dir.h"

namespace rrr {
namespace {
namespace fs = std::filesystem;
using namespace testing;  // rrr::testing: the CLI test helpers (run_command.h, rrr_process.h)

std::string Missing() {
  if (RunShell("command -v chromium").exit_code != 0) return "chromium is not installed (scripts/setup.sh installs it)";
  if (!fs::exists(testing::SourceDir() + "/tools/npm/node_modules/three/build/three.module.js")) {
    return "three.js is not installed in tools/npm/ (scripts/setup.sh installs it with npm)";
  }
  return "";
}

// `rrr view DIR --port 0`, its log in `log`; returns the pid and sets `url` from the line it prints.
pid_t StartView(const fs::path& dir, const fs::path& log, std::string* url, const std::string& log_level = "info") {
  const pid_t pid = testing::SpawnRrr({"--log-level", log_level, "view", dir.string(), "--port", "0"}, log, log);
  const std::regex printed(R"(at (http://127\.0\.0\.1:\d+/))");
  testing::WaitUntil(pid, [&] {
    std::smatch m;
    const std::string text = ReadWholeFile(log);
    if (!std::regex_search(text, m, printed)) return false;
    *url = m[1];
    return true;
  });
  return pid;
}

std::string Chromium(const std::string& arguments) {
  return "chromium --headless --no-sandbox --disable-gpu-sandbox --use-gl=swiftshader --enable-unsafe-swiftshader "
         "--disable-dev-shm-usage --window-size=1280,800 " +
         arguments;
}

int DomFrameCount(const std::string& dom) {
  std::smatch m;
  if (std::regex_search(dom, m, std::regex(R"re(id="frame-count" data-count="(\d+)")re"))) return std::stoi(m[1]);
  return -1;
}

TEST(CliView, DemoPageRendersTheSceneWithoutErrors) {
  const std::string missing = Missing();
  if (!missing.empty()) GTEST_SKIP() << missing;
  TempDir dir("rrr_cli_view");
  ASSERT_EQ(RunRrr("demo --out '" + dir.path().string() + "'").exit_code, 0);
  const fs::path out = dir.path() / "reconstruction";
  std::string url;
  const pid_t view = StartView(out, dir.path() / "view.log", &url);
  ASSERT_FALSE(url.empty()) << ReadWholeFile(dir.path() / "view.log");
  const fs::path shot = dir.path() / "page.png";
  const auto screenshot =
      RunShell(Chromium("--virtual-time-budget=8000 --screenshot='" + shot.string() + "' '" + url + "'"));
  const auto dom =
      RunShell(Chromium("--virtual-time-budget=8000 --enable-logging=stderr --v=0 --dump-dom '" + url + "'"));
  kill(view, SIGTERM);
  testing::ExitCodeOf(view);
  ASSERT_TRUE(fs::exists(shot)) << screenshot.err;
  // The scene (left of the 340 px side panel, above the 64 px controls) is not one colour.
  const Image8 image = ReadImageRgb8(shot.string());
  double sum = 0, sum2 = 0;
  int64_t n = 0;
  for (int v = 0; v < image.height - 64; ++v) {
    for (int u = 0; u < image.width - 340; ++u) {
      const double grey = (image.Row(v)[u * 3] + image.Row(v)[u * 3 + 1] + image.Row(v)[u * 3 + 2]) / 3.0;
      sum += grey;
      sum2 += grey * grey;
      ++n;
    }
  }
  const double variance = sum2 / n - (sum / n) * (sum / n);
  EXPECT_GT(variance, 20.0) << "a blank scene";
  RecordProperty("scene_pixel_variance", std::to_string(variance));
  // The page's frame count is the folder's; no error on the page or its console.
  int frames = 0;
  for (const auto& e : fs::directory_iterator(out / "camera")) frames += e.path().extension() == ".npz";
  EXPECT_EQ(DomFrameCount(dom.out), frames) << dom.out.substr(0, 2000);
  EXPECT_NE(dom.out.find("<div id=\"errors\"></div>"), std::string::npos) << "errors on the page";
  EXPECT_EQ(dom.err.find("Uncaught"), std::string::npos) << dom.err;
  EXPECT_EQ(dom.err.find(":ERROR:CONSOLE"), std::string::npos) << dom.err;
  // RRR_VIEW_SCREENSHOT=FILE keeps the screenshot (docs/images/rrr_view_demo.png was made so).
  if (const char* keep = std::getenv("RRR_VIEW_SCREENSHOT"))
    fs::copy_file(shot, keep, fs::copy_options::overwrite_existing);
}

TEST(CliView, APageFollowsAFolderThatIsStillBeingWritten) {
  const std::string missing = Missing();
  if (!missing.empty()) GTEST_SKIP() << missing;
  TempDir dir("rrr_cli_view_live");
  ASSERT_EQ(RunRrr("demo --out '" + dir.path().string() + "' --frames 12").exit_code, 0);
  const fs::path done = dir.path() / "reconstruction", growing = dir.path() / "growing";
  // The first 3 frames' per-frame files only, as a run that is still going has them.
  const std::vector<std::pair<std::string, std::string>> kinds = {{"color", ".png"},    {"depth", ".npy"},
                                                                  {"conf", ".npy"},     {"depth_vis", ".png"},
                                                                  {"conf_vis", ".png"}, {"camera", ".npz"}};
  auto copy_frame = [&](int k) {
    char stem[16];
    std::snprintf(stem, sizeof(stem), "%06d", k);
    for (const auto& [sub, ext] : kinds) {
      fs::create_directories(growing / sub);
      fs::copy_file(done / sub / (stem + ext), growing / sub / (stem + ext));  // camera last: the frame is complete
    }
  };
  for (int k = 0; k < 3; ++k) copy_frame(k);
  std::string url;
  const fs::path log = dir.path() / "view.log";
  const pid_t view = StartView(growing, log, &url, "debug");  // it logs each request: the test sees the page load
  ASSERT_FALSE(url.empty()) << ReadWholeFile(log);
  // Headless Chromium dumps the DOM when its virtual time budget is spent: 300 s of page time, so
  // about 300 polls, each waiting for the server's real answer (a few seconds in all).
  const fs::path dom_file = dir.path() / "dom.html";
  const pid_t browser = fork();
  if (browser == 0) {
    const std::string command =
        Chromium("--virtual-time-budget=300000 --dump-dom '" + url + "' > '" + dom_file.string() + "' 2>/dev/null");
    execl("/bin/sh", "sh", "-c", command.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  // Once the page has loaded and polled the frames, the other frames arrive.
  const bool polled = testing::WaitUntil(view, [&] {
    const std::string text = ReadWholeFile(log);
    size_t count = 0;
    for (size_t at = text.find("GET /api/frames"); at != std::string::npos; at = text.find("GET /api/frames", at + 1))
      ++count;
    return count >= 2;  // the options probe and the first poll
  });
  ASSERT_TRUE(polled) << ReadWholeFile(log);
  for (int k = 3; k < 12; ++k) copy_frame(k);
  int status = 0;
  waitpid(browser, &status, 0);
  kill(view, SIGTERM);
  testing::ExitCodeOf(view);
  const std::string dom = ReadWholeFile(dom_file);
  EXPECT_EQ(DomFrameCount(dom), 12) << dom.substr(0, 2000);
  EXPECT_NE(dom.find("data-first-count=\"3\""), std::string::npos) << "the page did not load on the 3 first frames";
}

}  // namespace
}  // namespace rrr
