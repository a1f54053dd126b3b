// rrr/viewer: the server on an output folder of the plane fixture (tests/export/plane_folder.h),
// asked over real HTTP: the API's frames and points, a folder that grows while it is served, and
// the safety rules -- path traversal ("..", %2e%2e, absolute paths, a symlink out of the folder),
// directories, other methods, oversized requests and a taken port.
#include "rrr/viewer/viewer_server.h"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <filesystem>
#include <thread>

#include <nlohmann/json.hpp>

#include "rrr/core/error.h"
#include "rrr/core/file_util.h"
#include "tests/common/temp_dir.h"
#include "tests/export/plane_folder.h"

namespace rrr {
namespace {
namespace fs = std::filesystem;

// One HTTP/1.0 exchange with 127.0.0.1:port: the status code and the body.
std::pair<int, std::string> Exchange(int port, const std::string& request) {
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_port = htons(static_cast<uint16_t>(port));
  address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (connect(fd, reinterpret_cast<sockaddr*>(&address), sizeof(address)) != 0) {
    close(fd);
    return {-1, ""};
  }
  size_t sent = 0;
  while (sent < request.size()) {
    const ssize_t n = send(fd, request.data() + sent, request.size() - sent, MSG_NOSIGNAL);
    if (n <= 0) break;
    sent += static_cast<size_t>(n);
  }
  std::string response;
  char buffer[65536];
  for (ssize_t n; (n = recv(fd, buffer, sizeof(buffer), 0)) > 0;) response.append(buffer, static_cast<size_t>(n));
  close(fd);
  int status = -1;
  if (response.rfind("HTTP/1.", 0) == 0 && response.size() > 12) status = std::stoi(response.substr(9, 3));
  const size_t body = response.find("\r\n\r\n");
  return {status, body == std::string::npos ? "" : response.substr(body + 4)};
}

std::pair<int, std::string> Get(int port, const std::string& target) {
  return Exchange(port, "GET " + target + " HTTP/1.0\r\nHost: 127.0.0.1\r\n\r\n");
}

// The server on `dir` in a thread, stopped and joined at the end of the scope.
struct Running {
  ViewerServer server;
  std::thread thread;
  Running(const std::string& dir, ViewerOptions o) : server(dir, (o.port = 0, o)), thread([this] { server.Serve(); }) {
    for (int i = 0; i < 200 && Get(server.port(), "/api/options").first != 200; ++i) {
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
  }
  ~Running() {
    server.Stop();
    thread.join();
  }
};

// three.js's package as the server expects it (tests do not need the real one).
std::string FakeThree(const fs::path& dir) {
  fs::create_directories(dir / "build");
  WriteFileAtomic((dir / "build" / "three.module.js").string(), "export const REVISION = 'test';\n");
  return dir.string();
}

TEST(ViewerServer, ServesThePageTheFramesAndTheirPoints) {
  testing::TempDir dir("rrr_viewer");
  const fs::path out = dir.path() / "out";
  test::WriteFolder(out, test::PlaneScene(4));
  ViewerOptions o;
  o.three_dir = FakeThree(dir.path() / "three");
  Running r(out.string(), o);
  const int port = r.server.port();
  EXPECT_EQ(r.server.url(), "http://127.0.0.1:" + std::to_string(port) + "/");
  const auto page = Get(port, "/");
  EXPECT_EQ(page.first, 200);
  EXPECT_NE(page.second.find("frame-count"), std::string::npos);
  EXPECT_EQ(Get(port, "/viewer.js").first, 200);
  EXPECT_EQ(Get(port, "/three/build/three.module.js").second, "export const REVISION = 'test';\n");
  const auto frames = Get(port, "/api/frames");
  ASSERT_EQ(frames.first, 200);
  const nlohmann::json j = nlohmann::json::parse(frames.second);
  EXPECT_EQ(j["count"], 4);
  EXPECT_EQ(j["frames"][2]["stem"], "000002");
  EXPECT_DOUBLE_EQ(j["frames"][2]["pose"][3].get<double>(), 0.16);  // tx of frame 2 (trajectory.tum)
  EXPECT_EQ(j["frames"][2]["width"], 64);
  EXPECT_FALSE(j["finished"]);
  // Frame 1's points: at most 500 of its 64 x 48 pixels (stride 3: 22 x 16), x y z r g b rank.
  const auto points = Get(port, "/api/points/1?max=500");
  ASSERT_EQ(points.first, 200);
  ASSERT_EQ(points.second.size(), 22u * 16u * 7u * sizeof(float));
  float first[7];
  std::memcpy(first, points.second.data(), sizeof(first));
  EXPECT_NEAR(first[2], 4.0f, 1e-5);                         // on the plane z = 4
  EXPECT_NEAR(first[0], 0.08 + (0 - 32) / 100.0 * 4, 1e-5);  // pixel (0, 0) of frame 1
  EXPECT_EQ(Get(port, "/api/points/9").first, 404);
  EXPECT_EQ(Get(port, "/api/ground_truth").second, "[]");
  // The folder grows while it is served: a fifth frame appears on the next request.
  test::PlaneScene more(5);
  test::WriteFolder(dir.path() / "more", more);
  for (const char* sub : {"depth", "conf", "color", "camera"}) {
    const std::string ext = std::string(sub) == "camera" ? ".npz" : std::string(sub) == "color" ? ".png" : ".npy";
    fs::copy_file(dir.path() / "more" / sub / ("000004" + ext), out / sub / ("000004" + ext));
  }
  EXPECT_EQ(nlohmann::json::parse(Get(port, "/api/frames").second)["count"], 5);
}

// --gt: the ground truth's camera centres, Sim(3)-aligned to trajectory.tum (here the estimate
// scaled by 3 and shifted, so they align back onto it).
TEST(ViewerServer, GroundTruthIsAlignedToTheTrajectory) {
  testing::TempDir dir("rrr_viewer_gt");
  const fs::path out = dir.path() / "out";
  test::PlaneScene scene(6);
  for (size_t k = 0; k < scene.world_from_cam.size(); ++k) {
    scene.world_from_cam[k].translation() += Eigen::Vector3d(0, 0.05 * k * k, 0.02 * k);  // not collinear
  }
  test::WriteFolder(out, scene);
  Trajectory gt = ReadTumTrajectory((out / "trajectory.tum").string());
  for (Rigid3& pose : gt.world_from_cam) pose.translation() = 3.0 * pose.translation() + Eigen::Vector3d(1, 2, 3);
  WriteTumTrajectory((dir.path() / "gt.tum").string(), gt);
  ViewerOptions o;
  o.three_dir = FakeThree(dir.path() / "three");
  o.ground_truth = (dir.path() / "gt.tum").string();
  Running r(out.string(), o);
  const nlohmann::json aligned = nlohmann::json::parse(Get(r.server.port(), "/api/ground_truth").second);
  ASSERT_EQ(aligned.size(), 6u);
  for (size_t k = 0; k < 6; ++k) {
    for (int c = 0; c < 3; ++c) {
      EXPECT_NEAR(aligned[k][c].get<double>(), scene.world_from_cam[k].translation()[c], 1e-9) << k << " " << c;
    }
  }
}

TEST(ViewerServer, ServesNothingOutsideTheFolder) {
  testing::TempDir dir("rrr_viewer_safe");
  const fs::path out = dir.path() / "out";
  test::WriteFolder(out, test::PlaneScene(2));
  WriteFileAtomic((dir.path() / "secret.txt").string(), "outside\n");
  fs::create_symlink(dir.path() / "secret.txt", out / "link_out.txt");
  fs::create_symlink(dir.path(), out / "parent_link");
  ViewerOptions o;
  o.three_dir = FakeThree(dir.path() / "three");
  Running r(out.string(), o);
  const int port = r.server.port();
  EXPECT_EQ(Get(port, "/files/trajectory.tum").first, 200);
  for (const std::string target :
       {"/files/../secret.txt", "/files/%2e%2e/secret.txt", "/files/%2E%2E%2Fsecret.txt", "/files/..%2fsecret.txt",
        "/files//etc/passwd", "/files/%2fetc%2fpasswd", "/files/link_out.txt", "/files/parent_link/secret.txt",
        "/files/color", "/files/", "/../secret.txt", "/three/build/../../secret.txt", "/three/package.json"}) {
    const auto answer = Get(port, target);
    EXPECT_TRUE(answer.first == 403 || answer.first == 404 || answer.first == 400) << target << ": " << answer.first;
    EXPECT_EQ(answer.second.find("outside"), std::string::npos) << target;
    EXPECT_EQ(answer.second.find("root:"), std::string::npos) << target;
  }
  // Read-only: other methods are not answered with content.
  const auto post = Exchange(port, "POST /files/trajectory.tum HTTP/1.0\r\nContent-Length: 2\r\n\r\nhi");
  EXPECT_NE(post.first, 200);
  const auto put = Exchange(port, "PUT /files/x.txt HTTP/1.0\r\nContent-Length: 2\r\n\r\nhi");
  EXPECT_NE(put.first, 200);
  EXPECT_FALSE(fs::exists(out / "x.txt"));
  // A request body past the bound is refused.
  const auto big = Exchange(port, "POST / HTTP/1.0\r\nContent-Length: 1000000\r\n\r\n" + std::string(1000000, 'x'));
  EXPECT_NE(big.first, 200);
  EXPECT_EQ(SafeFileBelow(out.string(), "../secret.txt"), "");
  EXPECT_EQ(SafeFileBelow(out.string(), (dir.path() / "secret.txt").string()), "");
  EXPECT_NE(SafeFileBelow(out.string(), "color/000001.png"), "");
}

TEST(ViewerServer, ATakenPortAndAMissingThreeJsAreClearErrors) {
  testing::TempDir dir("rrr_viewer_errors");
  const fs::path out = dir.path() / "out";
  test::WriteFolder(out, test::PlaneScene(1));
  ViewerOptions o;
  o.three_dir = FakeThree(dir.path() / "three");
  Running r(out.string(), o);
  ViewerOptions same = o;
  same.port = r.server.port();
  try {
    ViewerServer second(out.string(), same);
    FAIL() << "a second server bound the same port";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("the port is taken"), std::string::npos) << e.what();
  }
  ViewerOptions no_three;
  no_three.port = 0;
  no_three.three_dir = (dir.path() / "nothing").string();
  try {
    ViewerServer server(out.string(), no_three);
    FAIL() << "served without three.js";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("scripts/setup.sh"), std::string::npos) << e.what();
  }
  EXPECT_THROW(ViewerServer((dir.path() / "absent").string(), o), InputError);
}

}  // namespace
}  // namespace rrr
