#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include "infermod/base/error.h"
#include "infermod/eval/result_json.h"
#include "infermod/scan/scene_json.h"
#include "test_helpers.h"

namespace infermod {
namespace {

std::string message_of(const std::string& text) {
  try {
    parse_scene_json(text, "scene.json");
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(SceneJson, RoundTripKeepsEveryPoseExactly) {
  Scene s;
  s.templates = {{"box", "box.obj"}, {"bunny", "../data/bunny.obj"}};
  const Eigen::Matrix3d r = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  s.objects.push_back({"box", compose_pose(1.25, r, Eigen::Vector3d(0.1, -2.5, 3.0 / 7.0))});
  s.objects.push_back({"bunny", Pose::Identity()});
  s.ground_z = -0.5;
  const std::string path = test::temp_path("scene.json");
  write_scene(path, s);
  const Scene back = read_scene(path);
  ASSERT_EQ(back.templates.size(), 2u);
  EXPECT_EQ(back.templates[1].name, "bunny");
  EXPECT_EQ(back.templates[1].path, "../data/bunny.obj");
  ASSERT_EQ(back.objects.size(), 2u);
  EXPECT_EQ(back.objects[0].template_name, "box");
  EXPECT_EQ(back.objects[0].pose, s.objects[0].pose);  // bitwise: JSON keeps 17 significant digits
  EXPECT_TRUE(back.ground);
  EXPECT_EQ(back.ground_z, -0.5);
}

TEST(SceneJson, PoseIsRowMajor) {
  const Scene s = parse_scene_json(R"({"templates":[{"name":"a","path":"a.obj"}],
    "objects":[{"template":"a","pose":[1,0,0,5, 0,1,0,6, 0,0,1,7, 0,0,0,1]}]})");
  EXPECT_EQ(s.objects[0].pose(0, 3), 5.0);
  EXPECT_EQ(s.objects[0].pose(2, 3), 7.0);
  EXPECT_TRUE(s.ground);  // default: ground at z = 0
  const PoseParts p = decompose_pose(s.objects[0].pose);
  EXPECT_NEAR(p.scale, 1.0, 1e-12);
}

TEST(SceneJson, MalformedInputNamesTheKey) {
  EXPECT_NE(message_of(R"({"objects":[]})").find("missing key \"templates\""), std::string::npos);
  EXPECT_NE(message_of(R"({"templates":[{"name":"a"}],"objects":[]})").find("templates[0]: missing key \"path\""), std::string::npos);
  const std::string short_pose = message_of(R"({"templates":[{"name":"a","path":"a.obj"}],
    "objects":[{"template":"a","pose":[1,0,0]}]})");
  EXPECT_NE(short_pose.find("objects[0].pose"), std::string::npos) << short_pose;
  EXPECT_NE(short_pose.find("16 numbers"), std::string::npos) << short_pose;
  const std::string unknown = message_of(R"({"templates":[{"name":"a","path":"a.obj"}],
    "objects":[{"template":"b","pose":[1,0,0,0,0,1,0,0,0,0,1,0,0,0,0,1]}]})");
  EXPECT_NE(unknown.find("objects[0].template"), std::string::npos) << unknown;
  const std::string shear = message_of(R"({"templates":[{"name":"a","path":"a.obj"}],
    "objects":[{"template":"a","pose":[1,0.5,0,0,0,1,0,0,0,0,1,0,0,0,0,1]}]})");
  EXPECT_NE(shear.find("objects[0].pose"), std::string::npos) << shear;
  EXPECT_NE(message_of("{not json").find("not valid JSON"), std::string::npos);
  EXPECT_NE(message_of(R"({"templates":[{"name":"a","path":"a.obj"}],"objects":[{"pose":[]}]})").find("objects[0]: missing key \"template\""),
            std::string::npos);
}

TEST(SceneJson, ResultRoundTripWithOptionalFields) {
  RecognitionResult r;
  r.method = "test";
  r.objects.push_back({"a", compose_pose(2.0, Eigen::Matrix3d::Identity(), Eigen::Vector3d(1, 2, 3)), "a0.ply", 0.75});
  r.objects.push_back({"b", Pose::Identity(), "", std::nullopt});
  r.scene_mesh = "scene.ply";
  const RecognitionResult back = parse_result_json(result_to_json(r));
  ASSERT_EQ(back.objects.size(), 2u);
  EXPECT_EQ(back.objects[0].mesh, "a0.ply");
  ASSERT_TRUE(back.objects[0].score.has_value());
  EXPECT_EQ(*back.objects[0].score, 0.75);
  EXPECT_FALSE(back.objects[1].score.has_value());
  EXPECT_EQ(back.objects[0].pose, r.objects[0].pose);
  EXPECT_EQ(back.scene_mesh, "scene.ply");
  try {
    parse_result_json(R"({"objects":[{"template":"a","pose":[1,2]}]})", "r.json");
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("objects[0].pose"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace infermod
