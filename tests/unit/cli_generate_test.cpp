// `memdem generate` through the program: every kind writes a model that validates, with the published counts;
// bad options are bad input (exit 2) and write nothing (issue 2).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "unit/cli_test_util.h"

namespace fs = std::filesystem;
using memdem::testing::run_memdem;
using memdem::testing::scratch_dir;

namespace {

nlohmann::json load_json(const fs::path& p) {
  std::ifstream in(p);
  return nlohmann::json::parse(in);
}

std::size_t count_supported(const nlohmann::json& model) { return model.at("supports").size(); }

}  // namespace

TEST(CliGenerate, K6DomeHasThePaperCountsAndValidates) {
  const fs::path dir = scratch_dir("gen_dome");
  const auto r = run_memdem("generate k6-dome --span 30 --rise 15 --rings 7 -o dome.json", dir);
  ASSERT_EQ(r.status, 0) << r.err;
  const nlohmann::json m = load_json(dir / "dome.json");
  EXPECT_EQ(m.at("nodes").size(), 169u);
  EXPECT_EQ(m.at("members").size(), 462u);
  EXPECT_EQ(count_supported(m), 42u);
  EXPECT_EQ(run_memdem("validate dome.json", dir).status, 0);
}

TEST(CliGenerate, FrameHas63NodesAnd9SupportedAndValidates) {
  const fs::path dir = scratch_dir("gen_frame");
  const auto r = run_memdem("generate frame -o frame.json", dir);
  ASSERT_EQ(r.status, 0) << r.err;
  const nlohmann::json m = load_json(dir / "frame.json");
  EXPECT_EQ(m.at("nodes").size(), 63u);
  EXPECT_EQ(m.at("members").size(), 126u);
  EXPECT_EQ(count_supported(m), 9u);
  EXPECT_EQ(run_memdem("validate frame.json", dir).status, 0);
}

TEST(CliGenerate, Bend45PresetMatchesTheDataModel) {
  const fs::path dir = scratch_dir("gen_bend");
  ASSERT_EQ(run_memdem("generate arc --preset bend45 --name bend45_static -o bend.json", dir).status, 0);
  const nlohmann::json generated = load_json(dir / "bend.json");
  const nlohmann::json committed = load_json(fs::path(MEMDEM_SOURCE_DIR) / "data/models/bend45_static.json");
  EXPECT_EQ(generated, committed) << "data/models/bend45_static.json no longer matches the generator preset";
}

TEST(CliGenerate, CantileverInAnyDirectionValidates) {
  const fs::path dir = scratch_dir("gen_cant");
  const auto r = run_memdem("generate cantilever --direction 1,2,3 --tip-force 0,0,-1 -o c.json", dir);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(run_memdem("validate c.json", dir).status, 0);
}

TEST(CliGenerate, BadOptionsAreBadInputAndWriteNothing) {
  const fs::path dir = scratch_dir("gen_bad");
  const auto neg = run_memdem("generate cantilever --length -1 -o c.json", dir);
  EXPECT_EQ(neg.status, 2) << neg.err;
  EXPECT_NE(neg.err.find("length"), std::string::npos) << neg.err;
  EXPECT_FALSE(fs::exists(dir / "c.json"));
  EXPECT_EQ(run_memdem("generate cantilever --length abc -o c.json", dir).status, 2);
  EXPECT_EQ(run_memdem("generate frame", dir).status, 2) << "-o is required";
  EXPECT_EQ(run_memdem("generate no-such-kind -o x.json", dir).status, 2);
  EXPECT_FALSE(fs::exists(dir / "x.json"));
}

TEST(CliGenerate, GravityOptionWritesThePermanentWeight) {
  const fs::path dir = scratch_dir("gen_gravity");
  const auto r = run_memdem("generate frame --gravity 9.81 -o frame.json", dir);
  ASSERT_EQ(r.status, 0) << r.err;
  const nlohmann::json m = load_json(dir / "frame.json");
  ASSERT_TRUE(m.contains("gravity"));
  EXPECT_EQ(m.at("gravity"), nlohmann::json({0.0, 0.0, -9.81}));
  EXPECT_EQ(run_memdem("validate frame.json", dir).status, 0);
  // without the option there is no gravity key (the paper's "mass only" setting)
  ASSERT_EQ(run_memdem("generate frame -o plain.json", dir).status, 0);
  EXPECT_FALSE(load_json(dir / "plain.json").contains("gravity"));
}
