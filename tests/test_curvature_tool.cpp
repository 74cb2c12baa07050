// The ar-curvature tool (tools/curvature_main.cpp), run as a separate process: exit codes,
// the written PLY (read back with an independent reader), and no output file on failure.

#include <gtest/gtest.h>

#include "support/sanitizer_check.hpp"

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <unistd.h>

#include "engine/mesh/curvature.hpp"
#include "engine/anim/gltf_animation.hpp"
#include "engine/mesh/mesh_io.hpp"
#include "tests/support/mesh_shapes.hpp"

using namespace ar;
namespace fs = std::filesystem;

namespace {

const std::string kTool = std::string(AR_TOOLS_DIR) + "/ar-curvature";

// Shell-quotes a path (appending, not "'" + s: GCC 12 warns falsely on that form, PR 105329).
std::string q(const std::string& s) {
  std::string r;
  r.reserve(s.size() + 2);
  r += '\'';
  r += s;
  r += '\'';
  return r;
}

struct ToolRun {
  int status = -1;
  std::string out, err;
};

ToolRun runTool(const std::string& args, const fs::path& dir) {
  std::string out = (dir / "stdout.txt").string(), err = (dir / "stderr.txt").string();
  std::string cmd = q(kTool);
  cmd += ' ';
  cmd += args;
  cmd += " >";
  cmd += q(out);
  cmd += " 2>";
  cmd += q(err);
  ToolRun r;
  int raw = std::system(cmd.c_str());
  r.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  auto slurp = [](const std::string& p) {
    std::ifstream f(p);
    std::stringstream ss;
    ss << f.rdbuf();
    return ss.str();
  };
  r.out = slurp(out);
  r.err = slurp(err);
  expectNoSanitizerReport(r.err, r.status);
  return r;
}

struct ToolTest : ::testing::Test {
  fs::path dir;
  void SetUp() override {
    ASSERT_TRUE(fs::exists(kTool)) << "tool not built: " << kTool;
    dir = fs::temp_directory_path() / ("ar_tool_" + std::to_string(::getpid()) + "_" +
                                       ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir);
    fs::create_directories(dir);
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(dir, ec);
  }
  std::string file(const std::string& n) const { return (dir / n).string(); }
  void write(const std::string& n, const std::string& content) const {
    std::ofstream f(file(n), std::ios::binary);
    f << content;
  }
};

std::string objOf(const Mesh& m) {
  std::ostringstream s;
  s.precision(9);
  for (auto& p : m.positions) s << "v " << p.x << " " << p.y << " " << p.z << "\n";
  for (size_t f = 0; f < m.triangleCount(); ++f)
    s << "f " << m.indices[3 * f] + 1 << " " << m.indices[3 * f + 1] + 1 << " " << m.indices[3 * f + 2] + 1 << "\n";
  return s.str();
}

} // namespace

TEST_F(ToolTest, WritesPlyMatchingTheLibrary) {
  write("torus.obj", objOf(test::torus(1.0, 0.4, 48, 24)));
  for (bool directions : {false, true}) {
    std::string out = file(directions ? "d.ply" : "k.ply");
    ToolRun r = runTool(q(file("torus.obj")) + " -o " + q(out) + (directions ? " --directions --threads 2" : ""), dir);
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_NE(r.out.find("auto alpha"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("p95"), std::string::npos) << r.out;
    test::PlyFile ply;
    std::string err;
    ASSERT_TRUE(test::readCurvaturePly(out, ply, err)) << err;
    auto m = loadMesh(file("torus.obj"));
    ASSERT_TRUE(m);
    ASSERT_TRUE(computeCurvatures(*m));
    ASSERT_EQ(ply.vertices.size(), m->vertexCount());
    ASSERT_EQ(ply.vertexProperties.size(), directions ? 14u : 8u);
    EXPECT_EQ(ply.indices, m->indices);
    for (size_t v = 0; v < m->vertexCount(); ++v) {
      ASSERT_EQ(ply.vertices[v][6], m->k1[v]) << v;  // bit-identical: same code, any thread count
      ASSERT_EQ(ply.vertices[v][7], m->k2[v]) << v;
      ASSERT_GE(ply.vertices[v][6], ply.vertices[v][7]);
    }
  }
}

// --estimator quadric: the jet-fit values of the library, bit-identical; refused where the
// per-frame estimators (Rusinkiewicz only) would run; an unknown estimator is a usage error.
TEST_F(ToolTest, QuadricEstimatorMatchesTheLibrary) {
  test::ShapeOptions irregular;
  irregular.jitter = 0.6;
  irregular.randomDiagonals = true;
  write("torus.obj", objOf(test::torus(1.0, 0.4, 48, 24, irregular)));
  ToolRun r = runTool(q(file("torus.obj")) + " -o " + q(file("k.ply")) + " --estimator quadric --directions", dir);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("estimator: quadric"), std::string::npos) << r.out;
  test::PlyFile ply;
  std::string err;
  ASSERT_TRUE(test::readCurvaturePly(file("k.ply"), ply, err)) << err;
  auto m = loadMesh(file("torus.obj"));
  ASSERT_TRUE(m);
  CurvatureOptions o;
  o.estimator = CurvatureEstimator::Quadric;
  ASSERT_TRUE(computeCurvatures(*m, o));
  ASSERT_EQ(ply.vertices.size(), m->vertexCount());
  for (size_t v = 0; v < m->vertexCount(); ++v) {
    ASSERT_EQ(ply.vertices[v][6], m->k1[v]) << v;
    ASSERT_EQ(ply.vertices[v][7], m->k2[v]) << v;
  }
  const std::string glb = std::string(AR_SHARED_DATA_DIR) + "/gltf/bulge_morph.glb";
  for (const std::string& bad : {q(glb) + " --time 0.5 --estimator quadric",
                                 q(file("torus.obj")) + " --device gpu --estimator quadric"}) {
    r = runTool(bad + " -o " + q(file("bad.ply")), dir);
    EXPECT_EQ(r.status, 1) << bad;
    EXPECT_NE(r.err.find("--estimator quadric"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(file("bad.ply"))) << bad;
  }
  r = runTool(q(file("torus.obj")) + " --estimator jet -o " + q(file("bad.ply")), dir);
  EXPECT_NE(r.status, 0);
  EXPECT_FALSE(fs::exists(file("bad.ply")));
}

TEST_F(ToolTest, BadInputFailsCleanlyWithoutOutput) {
  write("garbage.ply", "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nend_header\n1\n");
  write("flat.obj", "v 0 0 0\nv 1 0 0\nv 2 0 0\nf 1 2 3\n");
  write("truncated.off", "OFF\n4 2 0\n0 0 0\n");
  const std::string inputs[] = {file("missing.obj"), file("garbage.ply"), file("flat.obj"), file("truncated.off")};
  for (const auto& in : inputs) {
    std::string out = file("out.ply");
    ToolRun r = runTool(q(in) + " -o " + q(out), dir);
    EXPECT_NE(r.status, 0) << in;
    EXPECT_FALSE(fs::exists(out)) << in << " left an output file";
    EXPECT_FALSE(r.err.empty()) << in;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << "one line on stderr: " << r.err;
    for (auto& e : fs::directory_iterator(dir))  // no temporary left either
      EXPECT_EQ(e.path().string().find(".tmp-"), std::string::npos) << e.path();
  }
  // Missing the required -o: a usage error.
  ToolRun r = runTool(q(file("flat.obj")), dir);
  EXPECT_NE(r.status, 0);
  // An unwritable output folder.
  write("ok.obj", objOf(test::icosphere(1.0, 1)));
  r = runTool(q(file("ok.obj")) + " -o " + q(file("no/such/dir/out.ply")), dir);
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.err.find("IoError"), std::string::npos) << r.err;
}

// ar-curvature ANIM --time T: the deformed mesh in world space with its curvatures, the same
// from the CPU (double) and GPU (float) estimators within 1e-4 of max|k| on a smooth mesh.
TEST_F(ToolTest, AnimatedGltfAtATimeOnCpuAndGpu) {
  const std::string glb = std::string(AR_SHARED_DATA_DIR) + "/gltf/bulge_morph.glb";
  ToolRun r = runTool(q(glb) + " --time 0.5 -o " + q(file("cpu.ply")), dir);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("at t = 0.5 s"), std::string::npos) << r.out;
  r = runTool(q(glb) + " --time 0.5 --device gpu -o " + q(file("gpu.ply")), dir);
  ASSERT_EQ(r.status, 0) << r.err;
  test::PlyFile cpu, gpu;
  std::string err;
  ASSERT_TRUE(test::readCurvaturePly(file("cpu.ply"), cpu, err)) << err;
  ASSERT_TRUE(test::readCurvaturePly(file("gpu.ply"), gpu, err)) << err;
  ASSERT_EQ(cpu.vertices.size(), gpu.vertices.size());
  auto asset = loadAnimatedGltf(glb);
  ASSERT_TRUE(asset.ok());
  auto posed = asset->meshAt(0, 0.5);
  ASSERT_TRUE(posed.ok());
  ASSERT_EQ(cpu.vertices.size(), posed->positions.size());
  double maxK = 0.0, dk = 0.0;
  for (size_t v = 0; v < cpu.vertices.size(); ++v) {
    for (int c = 0; c < 3; ++c) ASSERT_EQ(cpu.vertices[v][c], posed->positions[v][c]) << "world-space positions at t";
    maxK = std::max({maxK, std::abs(double(cpu.vertices[v][6])), std::abs(double(cpu.vertices[v][7]))});
    for (int c = 6; c < 8; ++c) dk = std::max(dk, std::abs(double(cpu.vertices[v][c]) - double(gpu.vertices[v][c])));
  }
  EXPECT_LE(dk, 1e-4 * maxK);
  // At t = 0.5 the bulge is out: the mesh differs from its rest pose.
  auto rest = asset->meshAt(0, 0.0);
  ASSERT_TRUE(rest.ok());
  double moved = 0.0;
  for (size_t v = 0; v < rest->positions.size(); ++v) moved = std::max(moved, double(glm::distance(rest->positions[v], posed->positions[v])));
  EXPECT_GT(moved, 1e-2);
  // Bad input: --time on a file that is not glTF, an unknown animation: one line, exit 1, no file.
  write("tri.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
  for (const std::string& bad : {q(file("tri.obj")) + " --time 1", q(glb) + " --time 1 --animation nope",
                                 q(glb) + " --time 1 --device gpu --directions"}) {
    r = runTool(bad + " -o " + q(file("bad.ply")), dir);
    EXPECT_EQ(r.status, 1) << bad;
    EXPECT_FALSE(r.err.empty());
    EXPECT_FALSE(fs::exists(file("bad.ply"))) << bad;
  }
}
