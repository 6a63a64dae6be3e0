// A mixed pile's truth on disk: written and read back, and a wrong file named with its line.
#include "mixed/pile.h"

#include <filesystem>
#include <fstream>

#include <unistd.h>

#include <gtest/gtest.h>

namespace graspflow::mixed {
namespace {

namespace fs = std::filesystem;

fs::path scratch(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("graspflow_mixed_" + std::to_string(::getpid()) + "_" + name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

TEST(PileTruth, IsWrittenAndReadBack) {
  PileTruth t;
  t.towels = 2;
  t.table_distance_m = 0.7512;
  PileObject o;
  o.kind = ObjectKind::bottle;
  o.box = {320.25, 200.5, 130.75, 50.25, 30 * CV_PI / 180};
  o.pixels = 5000;
  o.visible_pixels = 2500;
  o.hidden = 0.5;
  o.in_view = true;
  o.position = {0.01, -0.02, 0.70};
  o.quaternion = {0, 0, 0.6, 0.8};
  o.size_m = {0.2, 0.06, 0.06};
  o.colour = {10, 20, 30};
  o.towel_coloured = true;
  t.objects = {o};
  const fs::path file = scratch("roundtrip") / "truth.yml";
  ASSERT_TRUE(write_truth(file.string(), t).is_ok());
  Result<PileTruth> back = read_truth(file.string());
  ASSERT_TRUE(back.is_ok()) << back.status().message();
  ASSERT_EQ(back->objects.size(), 1u);
  const PileObject& b = back->objects[0];
  EXPECT_EQ(b.kind, ObjectKind::bottle);
  EXPECT_NEAR(b.box.x, 320.25, 1e-9);
  EXPECT_NEAR(b.box.theta, 30 * CV_PI / 180, 1e-6);
  EXPECT_EQ(b.visible_pixels, 2500);
  EXPECT_TRUE(b.towel_coloured);
  EXPECT_EQ(b.colour, cv::Vec3b(10, 20, 30));
  EXPECT_EQ(back->towels, 2);
  EXPECT_TRUE(b.detectable(kMaxHidden));
  PileObject under = b;
  under.hidden = 0.9;
  EXPECT_FALSE(under.detectable(kMaxHidden));
}

TEST(PileTruth, AnUnknownKindAndABadBoxAreNamedWithTheirLine) {
  const fs::path dir = scratch("bad");
  std::ofstream(dir / "kind.yml") << "towels: 1\ntable_distance_m: 0.75\nobjects:\n  - kind: teapot\n    box: {x: 1, y: 1, w: 2, h: 1, angle_deg: 0}\n";
  Result<PileTruth> kind = read_truth((dir / "kind.yml").string());
  ASSERT_FALSE(kind.is_ok());
  EXPECT_NE(kind.status().message().find("kind.yml:4: kind 'teapot' is none of box, can, bottle, cup"), std::string::npos)
      << kind.status().message();
  std::ofstream(dir / "box.yml") << "towels: 1\ntable_distance_m: 0.75\nobjects:\n  - kind: can\n    box: {x: 1, y: 1, w: 0, h: 1, angle_deg: 0}\n";
  Result<PileTruth> box = read_truth((dir / "box.yml").string());
  ASSERT_FALSE(box.is_ok());
  EXPECT_NE(box.status().message().find("box.yml:5: a box's sides must be positive"), std::string::npos)
      << box.status().message();
}

TEST(PileDataset, AColourImageWithoutItsTruthIsNamed) {
  const fs::path dir = scratch("split");
  fs::create_directories(dir / "test" / "color");
  fs::create_directories(dir / "test" / "depth");
  std::ofstream(dir / "test" / "color" / "000000.png") << "x";
  std::ofstream(dir / "test" / "depth" / "000000.png") << "x";
  Result<std::vector<PileSample>> s = read_split(dir.string(), "test");
  ASSERT_FALSE(s.is_ok());
  EXPECT_NE(s.status().message().find("truth/000000.yml: missing"), std::string::npos) << s.status().message();
  Result<std::vector<PileSample>> none = read_split(dir.string(), "val");
  ASSERT_FALSE(none.is_ok());
  EXPECT_NE(none.status().message().find("no color/ folder"), std::string::npos);
}

}  // namespace
}  // namespace graspflow::mixed
