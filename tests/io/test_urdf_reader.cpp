// URDF reading (io/urdf_reader.hpp): every malformed input is an InputError that names the
// file, the element and, where there is one, the line; and the positive cases: fixed-joint
// merging, inertial origin rotation, package:// and relative mesh resolution, a missing mesh
// as a warning, massless leaves, floating versus fixed base, continuous joints.
#include <fmt/format.h>
#include <gtest/gtest.h>
#include <spdlog/sinks/ringbuffer_sink.h>
#include <spdlog/spdlog.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <memory>
#include <numbers>
#include <optional>
#include <string>
#include <vector>

#include "io/input_error.hpp"
#include "io/urdf_reader.hpp"

namespace trajopt {
namespace {

namespace fs = std::filesystem;

// 1-based line of the first occurrence of `needle` in `text`.
int line_of(const std::string& text, const std::string& needle) {
  const std::size_t pos = text.find(needle);
  EXPECT_NE(pos, std::string::npos) << needle;
  if (pos == std::string::npos) return 0;
  int line = 1;
  for (std::size_t i = 0; i < pos; ++i)
    if (text[i] == '\n') ++line;
  return line;
}

// `text` with the first occurrence of `from` replaced by `to` (which must be there).
std::string replaced(std::string text, const std::string& from, const std::string& to) {
  const std::size_t pos = text.find(from);
  EXPECT_NE(pos, std::string::npos) << from;
  if (pos != std::string::npos) text.replace(pos, from.size(), to);
  return text;
}

// Rotation of a URDF rpy: fixed axes x, y, z, i.e. R = Rz(yaw) Ry(pitch) Rx(roll).
Eigen::Matrix3d rpy(double r, double p, double y) {
  return (Eigen::AngleAxisd(y, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(p, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(r, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

// A tetrahedron as ASCII STL, bounds [0, 0.1] x [0, 0.2] x [0, 0.3].
const char* const kStl = R"(solid tet
facet normal 0 0 -1
 outer loop
  vertex 0 0 0
  vertex 0 0.2 0
  vertex 0.1 0 0
 endloop
endfacet
facet normal 0 -1 0
 outer loop
  vertex 0 0 0
  vertex 0.1 0 0
  vertex 0 0 0.3
 endloop
endfacet
facet normal -1 0 0
 outer loop
  vertex 0 0 0
  vertex 0 0 0.3
  vertex 0 0.2 0
 endloop
endfacet
facet normal 1 1 1
 outer loop
  vertex 0.1 0 0
  vertex 0 0.2 0
  vertex 0 0 0.3
 endloop
endfacet
endsolid tet
)";

// A robot with one mesh collision on its second link, the URI given.
std::string mesh_robot(const std::string& uri) {
  return fmt::format(R"(<?xml version="1.0"?>
<robot name="meshy">
  <link name="base">
    <inertial><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
  </link>
  <link name="arm">
    <inertial><mass value="0.5"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial>
    <collision><geometry><mesh filename="{}"/></geometry></collision>
  </link>
  <joint name="shoulder" type="revolute">
    <parent link="base"/><child link="arm"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1" upper="1" effort="10" velocity="5"/>
  </joint>
</robot>
)",
                     uri);
}

// Two moving joints (one revolute, one continuous) below a base: the baseline the error cases
// perturb.
const char* const kTwoJoints = R"(<?xml version="1.0"?>
<robot name="two">
  <link name="base">
    <inertial><mass value="2"/><inertia ixx="0.02" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.02"/></inertial>
  </link>
  <link name="upper">
    <inertial><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
  </link>
  <link name="wheel">
    <inertial><mass value="0.5"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial>
  </link>
  <joint name="hinge" type="revolute">
    <parent link="base"/><child link="upper"/>
    <origin xyz="0 0 0.1" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.5" upper="2.5" effort="20" velocity="4"/>
  </joint>
  <joint name="spin" type="continuous">
    <parent link="upper"/><child link="wheel"/>
    <origin xyz="0 0 0.3"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="5" velocity="30"/>
  </joint>
</robot>
)";

class UrdfReader : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    std::string name = fmt::format("trajopt_urdf_reader_{}_{}", info->test_suite_name(), info->name());
    for (char& c : name)
      if (c == '/') c = '_';
    dir_ = fs::path(::testing::TempDir()) / name;
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    if (const char* env = std::getenv("ROS_PACKAGE_PATH")) saved_ros_package_path_ = env;
    unsetenv("ROS_PACKAGE_PATH");
  }
  void TearDown() override {
    if (saved_ros_package_path_)
      setenv("ROS_PACKAGE_PATH", saved_ros_package_path_->c_str(), 1);
    else
      unsetenv("ROS_PACKAGE_PATH");
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }

  // Writes `text` to dir_/name (folders created) and returns the full path.
  std::string write(const std::string& name, const std::string& text) {
    const fs::path p = dir_ / name;
    fs::create_directories(p.parent_path());
    std::ofstream(p) << text;
    return p.string();
  }

  // Runs `f`, which must throw InputError; checks the file, the line (when > 0) and that the
  // message contains every fragment. Returns the message.
  std::string expect_input_error(const std::function<void()>& f, const std::string& file, int line,
                                 const std::vector<std::string>& fragments) {
    try {
      f();
    } catch (const InputError& e) {
      const std::string what = e.what();
      EXPECT_EQ(e.file(), file) << what;
      EXPECT_NE(what.find(file), std::string::npos) << "the message does not name the file: " << what;
      if (line > 0) {
        EXPECT_EQ(e.line(), line) << what;
        EXPECT_NE(what.find(fmt::format("{}:{}", file, line)), std::string::npos)
            << "the message does not give " << file << ":" << line << ": " << what;
      }
      for (const std::string& frag : fragments)
        EXPECT_NE(what.find(frag), std::string::npos) << "missing '" << frag << "' in: " << what;
      return what;
    } catch (const std::exception& e) {
      ADD_FAILURE() << "expected trajopt::InputError, got another exception: " << e.what();
      return "";
    }
    ADD_FAILURE() << "expected trajopt::InputError, nothing was thrown";
    return "";
  }

  // Expects both read_urdf and load_robot to fail with the same checks.
  void expect_bad_urdf(const std::string& path, int line, const std::vector<std::string>& fragments,
                       const UrdfOptions& options = {}) {
    SCOPED_TRACE(path);
    expect_input_error([&] { (void)read_urdf(path, options); }, path, line, fragments);
    expect_input_error([&] { (void)load_robot(path, BaseType::Floating, options); }, path, line, fragments);
  }

  fs::path dir_;
  std::optional<std::string> saved_ros_package_path_;
};

// Captures spdlog's default logger's messages while alive.
class LogCapture {
 public:
  LogCapture() : sink_(std::make_shared<spdlog::sinks::ringbuffer_sink_mt>(256)) {
    previous_ = spdlog::default_logger();
    auto logger = std::make_shared<spdlog::logger>("capture", sink_);
    logger->set_level(spdlog::level::trace);
    spdlog::set_default_logger(logger);
  }
  ~LogCapture() { spdlog::set_default_logger(previous_); }
  LogCapture(const LogCapture&) = delete;
  LogCapture& operator=(const LogCapture&) = delete;
  [[nodiscard]] std::string text() const {
    std::string out;
    for (const auto& m : sink_->last_formatted()) out += m;
    return out;
  }

 private:
  std::shared_ptr<spdlog::sinks::ringbuffer_sink_mt> sink_;
  std::shared_ptr<spdlog::logger> previous_;
};

// ---------------------------------------------------------------------------------------------
// Malformed input

TEST_F(UrdfReader, MalformedXmlNamesFileAndLine) {
  const std::string text = R"(<?xml version="1.0"?>
<robot name="broken">
  <link name="base"/>
  <link name=child/>
</robot>
)";
  const std::string path = write("broken.urdf", text);
  expect_bad_urdf(path, line_of(text, "<link name=child"), {"malformed XML"});
}

TEST_F(UrdfReader, MismatchedElementIsMalformedXml) {
  const std::string text = R"(<?xml version="1.0"?>
<robot name="broken">
  <link name="base">
    <inertial><mass value="1"/></inertial>
  </lnk>
</robot>
)";
  const std::string path = write("mismatched.urdf", text);
  // tinyxml2 reports the line where the unclosed element opened; either end of it will do.
  const std::string what = expect_input_error([&] { (void)read_urdf(path); }, path, 0, {"malformed XML", "link"});
  const bool at_open = what.find(fmt::format("{}:{}", path, line_of(text, "<link name=\"base\""))) != std::string::npos;
  const bool at_close = what.find(fmt::format("{}:{}", path, line_of(text, "</lnk>"))) != std::string::npos;
  EXPECT_TRUE(at_open || at_close) << what;
}

TEST_F(UrdfReader, UnclosedElementIsMalformedXml) {
  const std::string text = "<robot name=\"r\">\n  <link name=\"base\">\n";
  const std::string path = write("unclosed.urdf", text);
  expect_input_error([&] { (void)read_urdf(path); }, path, 0, {"XML"});
}

TEST_F(UrdfReader, MissingFile) {
  const std::string path = (dir_ / "nowhere.urdf").string();
  expect_bad_urdf(path, 0, {});
}

TEST_F(UrdfReader, RootElementMustBeRobot) {
  const std::string text = "<?xml version=\"1.0\"?>\n<model name=\"r\"/>\n";
  const std::string path = write("model.urdf", text);
  expect_bad_urdf(path, 2, {"robot"});
}

TEST_F(UrdfReader, LinkWithTwoParentJointsIsAKinematicLoop) {
  const std::string text = R"(<?xml version="1.0"?>
<robot name="loop">
  <link name="base"/>
  <link name="left"/>
  <link name="right"/>
  <link name="tip"/>
  <joint name="base_left" type="revolute">
    <parent link="base"/><child link="left"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/>
  </joint>
  <joint name="base_right" type="revolute">
    <parent link="base"/><child link="right"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/>
  </joint>
  <joint name="left_tip" type="revolute">
    <parent link="left"/><child link="tip"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/>
  </joint>
  <joint name="right_tip" type="revolute">
    <parent link="right"/><child link="tip"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/>
  </joint>
</robot>
)";
  const std::string path = write("loop.urdf", text);
  expect_bad_urdf(path, line_of(text, "<joint name=\"right_tip\""), {"joint 'right_tip'", "tip", "loop"});
}

TEST_F(UrdfReader, CycleWithoutRootIsAKinematicLoop) {
  // Every link has exactly one parent joint, so no link is the root.
  const std::string text = R"(<?xml version="1.0"?>
<robot name="cycle">
  <link name="loop_alpha"/>
  <link name="loop_beta"/>
  <joint name="alpha_to_beta" type="revolute">
    <parent link="loop_alpha"/><child link="loop_beta"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/>
  </joint>
  <joint name="beta_to_alpha" type="revolute">
    <parent link="loop_beta"/><child link="loop_alpha"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/>
  </joint>
</robot>
)";
  const std::string path = write("cycle.urdf", text);
  const std::string what = expect_input_error([&] { (void)load_robot(path, BaseType::Floating); }, path, 0, {});
  const bool names_element = what.find("loop_alpha") != std::string::npos ||
                             what.find("loop_beta") != std::string::npos ||
                             what.find("alpha_to_beta") != std::string::npos ||
                             what.find("beta_to_alpha") != std::string::npos;
  EXPECT_TRUE(names_element) << "the message names no link or joint of the cycle: " << what;
  EXPECT_NE(what.find("loop"), std::string::npos) << what;
}

TEST_F(UrdfReader, TwoSeparateTrees) {
  const std::string text = R"(<?xml version="1.0"?>
<robot name="two_trees">
  <link name="tree_one_root"/>
  <link name="tree_one_leaf"/>
  <link name="tree_two_root"/>
  <link name="tree_two_leaf"/>
  <joint name="one" type="revolute">
    <parent link="tree_one_root"/><child link="tree_one_leaf"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/>
  </joint>
  <joint name="two" type="revolute">
    <parent link="tree_two_root"/><child link="tree_two_leaf"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/>
  </joint>
</robot>
)";
  const std::string path = write("two_trees.urdf", text);
  const std::string what = expect_input_error([&] { (void)load_robot(path, BaseType::Floating); }, path, 0, {});
  const bool names_root = what.find("tree_one_root") != std::string::npos || what.find("tree_two_root") != std::string::npos;
  EXPECT_TRUE(names_root) << "the message names neither root link: " << what;
}

TEST_F(UrdfReader, NegativeMass) {
  const std::string text = replaced(kTwoJoints, "<mass value=\"1\"/>", "<mass value=\"-1\"/>");
  const std::string path = write("negative_mass.urdf", text);
  expect_bad_urdf(path, line_of(text, "<link name=\"upper\""), {"link 'upper'", "mass"});
}

TEST_F(UrdfReader, NanMass) {
  const std::string text = replaced(kTwoJoints, "<mass value=\"1\"/>", "<mass value=\"nan\"/>");
  const std::string path = write("nan_mass.urdf", text);
  expect_bad_urdf(path, line_of(text, "<link name=\"upper\""), {"upper", "mass"});
}

TEST_F(UrdfReader, NanInertia) {
  const std::string text = replaced(kTwoJoints, R"(<inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001")",
                                    R"(<inertia ixx="0.001" ixy="0" ixz="0" iyy="nan")");
  const std::string path = write("nan_inertia.urdf", text);
  expect_bad_urdf(path, line_of(text, "<link name=\"wheel\""), {"wheel", "inertia"});
}

TEST_F(UrdfReader, InfiniteMass) {
  const std::string text = replaced(kTwoJoints, "<mass value=\"2\"/>", "<mass value=\"inf\"/>");
  const std::string path = write("inf_mass.urdf", text);
  expect_bad_urdf(path, line_of(text, "<link name=\"base\""), {"base", "mass"});
}

const char* const kMimic = R"(<?xml version="1.0"?>
<robot name="gripper">
  <link name="palm">
    <inertial><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
  </link>
  <link name="finger_a">
    <inertial><mass value="0.1"/><inertia ixx="0.0001" ixy="0" ixz="0" iyy="0.0001" iyz="0" izz="0.0001"/></inertial>
  </link>
  <link name="finger_b">
    <inertial><mass value="0.1"/><inertia ixx="0.0001" ixy="0" ixz="0" iyy="0.0001" iyz="0" izz="0.0001"/></inertial>
  </link>
  <joint name="finger_a_joint" type="prismatic">
    <parent link="palm"/><child link="finger_a"/>
    <origin xyz="0 0.02 0.1"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="0.04" effort="20" velocity="0.1"/>
  </joint>
  <joint name="finger_b_joint" type="prismatic">
    <parent link="palm"/><child link="finger_b"/>
    <origin xyz="0 -0.02 0.1"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0" upper="0.04" effort="20" velocity="0.1"/>
    <mimic joint="finger_a_joint" multiplier="1" offset="0.01"/>
  </joint>
</robot>
)";

TEST_F(UrdfReader, MimicJointRejected) {
  const std::string path = write("mimic.urdf", kMimic);
  UrdfOptions options;
  options.mimic = MimicPolicy::Reject;
  expect_bad_urdf(path, line_of(kMimic, "<mimic"), {"joint 'finger_b_joint'", "mimic"}, options);
}

TEST_F(UrdfReader, MimicJointFrozenByDefault) {
  const std::string path = write("mimic.urdf", kMimic);
  LogCapture log;
  const RobotModel m = load_robot(path, BaseType::Fixed);
  EXPECT_NE(log.text().find("finger_b_joint"), std::string::npos) << "no warning about the frozen joint";
  ASSERT_EQ(m.num_coords(), 1);
  EXPECT_EQ(m.coord_names[0], "finger_a_joint");
  ASSERT_EQ(m.frozen_joints.size(), 1u);
  EXPECT_EQ(m.frozen_joints[0].first, "finger_b_joint");
  EXPECT_DOUBLE_EQ(m.frozen_joints[0].second, 0.01);
  // finger_b is merged into the palm at its offset: 0.01 m along its axis (0, -1, 0).
  const int f = m.find_frame("finger_b");
  ASSERT_GE(f, 0);
  EXPECT_EQ(m.frames[static_cast<size_t>(f)].link, 0);
  EXPECT_TRUE(m.frames[static_cast<size_t>(f)].t.isApprox(Eigen::Vector3d(0, -0.03, 0.1), 1e-12))
      << m.frames[static_cast<size_t>(f)].t.transpose();
  EXPECT_NEAR(m.links[0].moments.m, 1.1, 1e-12);
}

TEST_F(UrdfReader, UnsupportedJointTypes) {
  for (const std::string& type : std::vector<std::string>{"floating", "planar"}) {
    SCOPED_TRACE(type);
    const std::string text = replaced(kTwoJoints, "type=\"continuous\"", "type=\"" + type + "\"");
    const std::string path = write(type + ".urdf", text);
    expect_bad_urdf(path, line_of(text, "<joint name=\"spin\""), {"joint 'spin'", type});
  }
}

TEST_F(UrdfReader, ZeroAxis) {
  const std::string text = replaced(kTwoJoints, "<axis xyz=\"0 1 0\"/>", "<axis xyz=\"0 0 0\"/>");
  const std::string path = write("zero_axis.urdf", text);
  expect_bad_urdf(path, line_of(text, "<joint name=\"hinge\""), {"joint 'hinge'", "axis"});
}

// ---------------------------------------------------------------------------------------------
// Positive cases

TEST_F(UrdfReader, FixedJointsMerged) {
  // base --fixed(tool_fixed)--> tool --revolute(wrist)--> finger; tool is merged into base.
  const std::string text = R"(<?xml version="1.0"?>
<robot name="merge">
  <link name="base">
    <inertial><origin xyz="0 0 0"/><mass value="2"/>
      <inertia ixx="0.02" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.02"/></inertial>
    <collision><origin xyz="0 0 0"/><geometry><box size="0.2 0.1 0.05"/></geometry></collision>
  </link>
  <link name="tool">
    <inertial><origin xyz="0 0 0"/><mass value="1"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial>
    <collision><origin xyz="0 0.05 0"/><geometry><sphere radius="0.01"/></geometry></collision>
    <visual><origin xyz="0 0.05 0"/><geometry><sphere radius="0.01"/></geometry></visual>
  </link>
  <link name="finger">
    <inertial><mass value="0.25"/><inertia ixx="0.0001" ixy="0" ixz="0" iyy="0.0001" iyz="0" izz="0.0001"/></inertial>
  </link>
  <joint name="tool_fixed" type="fixed">
    <parent link="base"/><child link="tool"/>
    <origin xyz="0.1 0 0" rpy="0 0 1.5707963267948966"/>
  </joint>
  <joint name="wrist" type="revolute">
    <parent link="tool"/><child link="finger"/>
    <origin xyz="0 0 0.2"/>
    <axis xyz="1 0 0"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/>
  </joint>
</robot>
)";
  const std::string path = write("merge.urdf", text);
  const RobotModel m = load_robot(path, BaseType::Floating);
  ASSERT_EQ(m.num_links(), 2);
  EXPECT_EQ(m.links[0].name, "base");
  EXPECT_EQ(m.links[1].name, "finger");
  EXPECT_EQ(m.num_coords(), 7);

  // Masses add; the centre of mass moves to (2 * 0 + 1 * 0.1) / 3 along x.
  const Link& base = m.links[0];
  EXPECT_NEAR(base.moments.m, 3.0, 1e-12);
  EXPECT_TRUE(base.moments.com().isApprox(Eigen::Vector3d(0.1 / 3.0, 0, 0), 1e-12)) << base.moments.com().transpose();
  EXPECT_NEAR(m.total_mass(), 3.25, 1e-12);

  // Merged names recorded.
  ASSERT_EQ(base.merged.size(), 1u);
  EXPECT_EQ(base.merged[0], "tool");

  // Geometry moved into the parent frame: tool's sphere at R_z(90 deg) (0, 0.05, 0) + (0.1, 0, 0).
  ASSERT_EQ(base.collision.size(), 2u);
  const Geometry* sphere = nullptr;
  for (const Geometry& g : base.collision)
    if (g.kind == Geometry::Kind::Sphere) sphere = &g;
  ASSERT_NE(sphere, nullptr);
  EXPECT_EQ(sphere->owner, "tool");
  EXPECT_TRUE(sphere->t.isApprox(Eigen::Vector3d(0.05, 0, 0), 1e-12)) << sphere->t.transpose();
  EXPECT_TRUE(sphere->R.isApprox(rpy(0, 0, std::numbers::pi / 2), 1e-12));
  ASSERT_EQ(base.visual.size(), 1u);
  EXPECT_TRUE(base.visual[0].t.isApprox(Eigen::Vector3d(0.05, 0, 0), 1e-12));

  // Frames kept: every URDF link, the merged one on its body with its pose.
  EXPECT_EQ(m.frames.size(), 3u);
  const int tool = m.find_frame("tool");
  ASSERT_GE(tool, 0);
  const Frame& tf = m.frames[static_cast<size_t>(tool)];
  EXPECT_EQ(tf.link, 0);
  EXPECT_TRUE(tf.t.isApprox(Eigen::Vector3d(0.1, 0, 0), 1e-12));
  EXPECT_TRUE(tf.R.isApprox(rpy(0, 0, std::numbers::pi / 2), 1e-12));
  EXPECT_EQ(m.find_link("tool"), -1);
  EXPECT_GE(m.find_frame("finger"), 0);

  // The joint below the merged link is re-expressed in the body frame.
  const Link& finger = m.links[1];
  EXPECT_EQ(finger.parent, 0);
  EXPECT_EQ(finger.joint_name, "wrist");
  EXPECT_TRUE(finger.t_origin.isApprox(Eigen::Vector3d(0.1, 0, 0.2), 1e-12)) << finger.t_origin.transpose();
  EXPECT_TRUE(finger.R_origin.isApprox(rpy(0, 0, std::numbers::pi / 2), 1e-12));
}

TEST_F(UrdfReader, InertialOriginRotationApplied) {
  const double mass = 2.0;
  const Eigen::Vector3d c(0.1, -0.2, 0.3);
  const double r = 0.3, p = -0.2, y = 0.5;
  const double ixx = 0.1, iyy = 0.2, izz = 0.25, ixy = 0.01, ixz = -0.02, iyz = 0.015;
  const std::string text = fmt::format(R"(<?xml version="1.0"?>
<robot name="rotated">
  <link name="base">
    <inertial>
      <origin xyz="{} {} {}" rpy="{} {} {}"/>
      <mass value="{}"/>
      <inertia ixx="{}" ixy="{}" ixz="{}" iyy="{}" iyz="{}" izz="{}"/>
    </inertial>
  </link>
</robot>
)",
                                       c.x(), c.y(), c.z(), r, p, y, mass, ixx, ixy, ixz, iyy, iyz, izz);
  const std::string path = write("rotated.urdf", text);

  // By hand: the inertia in link axes is R I R^T with R = Rz(y) Ry(p) Rx(r); the second moment
  // about the COM is tr(I)/2 Id - I; moved to the link origin it gains m c c^T.
  Eigen::Matrix3d I;
  I << ixx, ixy, ixz, ixy, iyy, iyz, ixz, iyz, izz;
  const Eigen::Matrix3d R = rpy(r, p, y);
  const Eigen::Matrix3d I_link = R * I * R.transpose();
  const Eigen::Matrix3d M = 0.5 * I_link.trace() * Eigen::Matrix3d::Identity() - I_link + mass * c * c.transpose();

  const RobotDescription d = read_urdf(path);
  ASSERT_EQ(d.links.size(), 1u);
  const MassMoments& mm = d.links[0].moments;
  EXPECT_DOUBLE_EQ(mm.m, mass);
  EXPECT_TRUE(mm.s.isApprox(mass * c, 1e-12)) << mm.s.transpose();
  EXPECT_TRUE(mm.M.isApprox(M, 1e-12)) << "\n" << mm.M << "\nexpected\n" << M;
  EXPECT_TRUE(mm.inertia_about_com().isApprox(I_link, 1e-12));

  // And the model (a floating single body) keeps it.
  const RobotModel m = load_robot(path, BaseType::Floating);
  EXPECT_EQ(m.num_coords(), 6);
  EXPECT_TRUE(m.links[0].moments.M.isApprox(M, 1e-12));
}

TEST_F(UrdfReader, PackageUriThroughOptions) {
  write("pkgs/my_robot/meshes/part.stl", kStl);
  const std::string path = write("urdf/meshy.urdf", mesh_robot("package://my_robot/meshes/part.stl"));
  UrdfOptions options;
  options.package_path = {(dir_ / "pkgs").string()};
  const RobotDescription d = read_urdf(path, options);
  const LinkDescription* arm = nullptr;
  for (const auto& l : d.links)
    if (l.name == "arm") arm = &l;
  ASSERT_NE(arm, nullptr);
  ASSERT_EQ(arm->collision.size(), 1u);
  const Geometry& g = arm->collision[0];
  EXPECT_EQ(g.kind, Geometry::Kind::Mesh);
  EXPECT_EQ(g.mesh_uri, "package://my_robot/meshes/part.stl");
  ASSERT_FALSE(g.mesh_path.empty());
  EXPECT_TRUE(fs::path(g.mesh_path).is_absolute()) << g.mesh_path;
  EXPECT_TRUE(fs::equivalent(g.mesh_path, dir_ / "pkgs/my_robot/meshes/part.stl")) << g.mesh_path;
  // assimp read the bounds of the tetrahedron.
  EXPECT_TRUE(g.bounds_valid);
  if (g.bounds_valid) {
    EXPECT_LT(g.bounds_min.norm(), 1e-6) << g.bounds_min.transpose();
    EXPECT_TRUE(g.bounds_max.isApprox(Eigen::Vector3d(0.1, 0.2, 0.3), 1e-6)) << g.bounds_max.transpose();
  }

  // load_robot passes the options on.
  const RobotModel m = load_robot(path, BaseType::Floating, options);
  ASSERT_EQ(m.num_links(), 2);
  ASSERT_EQ(m.links[1].collision.size(), 1u);
  EXPECT_FALSE(m.links[1].collision[0].mesh_path.empty());
}

TEST_F(UrdfReader, PackageUriThroughRosPackagePath) {
  write("ros/my_robot/meshes/part.stl", kStl);
  const std::string path = write("urdf/meshy.urdf", mesh_robot("package://my_robot/meshes/part.stl"));
  // Not found without a package path...
  {
    LogCapture log;
    const RobotDescription d = read_urdf(path);
    for (const auto& l : d.links)
      if (l.name == "arm") {
        ASSERT_EQ(l.collision.size(), 1u);
        EXPECT_TRUE(l.collision[0].mesh_path.empty());
      }
  }
  // ...found through ROS_PACKAGE_PATH (an entry that does not exist first).
  setenv("ROS_PACKAGE_PATH", ((dir_ / "nonexistent").string() + ":" + (dir_ / "ros").string()).c_str(), 1);
  const RobotDescription d = read_urdf(path);
  bool checked = false;
  for (const auto& l : d.links)
    if (l.name == "arm") {
      ASSERT_EQ(l.collision.size(), 1u);
      ASSERT_FALSE(l.collision[0].mesh_path.empty());
      EXPECT_TRUE(fs::equivalent(l.collision[0].mesh_path, dir_ / "ros/my_robot/meshes/part.stl"));
      checked = true;
    }
  EXPECT_TRUE(checked);
}

TEST_F(UrdfReader, RelativeMeshPathResolvedAgainstTheUrdfFolder) {
  write("robot/meshes/part.stl", kStl);
  const std::string path = write("robot/urdf/meshy.urdf", mesh_robot("../meshes/part.stl"));
  UrdfOptions options;
  options.read_mesh_bounds = false;
  const RobotModel m = load_robot(path, BaseType::Floating, options);
  ASSERT_EQ(m.num_links(), 2);
  ASSERT_EQ(m.links[1].collision.size(), 1u);
  const Geometry& g = m.links[1].collision[0];
  ASSERT_FALSE(g.mesh_path.empty());
  EXPECT_TRUE(fs::equivalent(g.mesh_path, dir_ / "robot/meshes/part.stl")) << g.mesh_path;
  EXPECT_FALSE(g.bounds_valid);  // not read when read_mesh_bounds is off
}

TEST_F(UrdfReader, MissingMeshOnlyWarns) {
  const std::string path = write("meshy.urdf", mesh_robot("package://nowhere/meshes/missing.stl"));
  LogCapture log;
  const RobotModel m = load_robot(path, BaseType::Floating);
  ASSERT_EQ(m.num_links(), 2);
  ASSERT_EQ(m.links[1].collision.size(), 1u);
  const Geometry& g = m.links[1].collision[0];
  EXPECT_EQ(g.kind, Geometry::Kind::Mesh);
  EXPECT_TRUE(g.mesh_path.empty());
  EXPECT_EQ(g.mesh_uri, "package://nowhere/meshes/missing.stl");
  EXPECT_FALSE(g.bounds_valid);
  EXPECT_NE(log.text().find("missing.stl"), std::string::npos) << "no warning naming the mesh: " << log.text();
}

TEST_F(UrdfReader, MasslessLeafLinkLoads) {
  const std::string text = R"(<?xml version="1.0"?>
<robot name="leaf">
  <link name="base">
    <inertial><mass value="1"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial>
  </link>
  <link name="sensor"/>
  <link name="foot"><collision><geometry><sphere radius="0.02"/></geometry></collision></link>
  <joint name="pan" type="revolute">
    <parent link="base"/><child link="sensor"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/>
  </joint>
  <joint name="foot_fixed" type="fixed">
    <parent link="base"/><child link="foot"/><origin xyz="0 0 -0.1"/>
  </joint>
</robot>
)";
  const std::string path = write("leaf.urdf", text);
  const RobotModel m = load_robot(path, BaseType::Floating);
  ASSERT_EQ(m.num_links(), 2);
  EXPECT_EQ(m.links[1].name, "sensor");
  EXPECT_DOUBLE_EQ(m.links[1].moments.m, 0.0);
  EXPECT_TRUE(m.links[1].moments.M.isZero());
  EXPECT_DOUBLE_EQ(m.total_mass(), 1.0);
  EXPECT_EQ(m.num_coords(), 7);
  EXPECT_GE(m.find_frame("foot"), 0);
}

TEST_F(UrdfReader, FloatingVersusFixedBaseCoordinates) {
  const std::string path = write("two.urdf", kTwoJoints);
  const RobotModel floating = load_robot(path, BaseType::Floating);
  const RobotModel fixed = load_robot(path, BaseType::Fixed);
  EXPECT_EQ(floating.num_coords(), 6 + 2);
  EXPECT_EQ(floating.num_root(), 6);
  EXPECT_EQ(floating.num_actuated(), 2);
  EXPECT_EQ(fixed.num_coords(), 2);
  EXPECT_EQ(fixed.num_root(), 0);
  EXPECT_EQ(fixed.num_actuated(), 2);
  EXPECT_EQ(floating.coord_names[0], "root_x");
  EXPECT_EQ(floating.coord_names[6], "hinge");
  EXPECT_EQ(fixed.coord_names[0], "hinge");
  EXPECT_EQ(fixed.coord_names[1], "spin");
  EXPECT_EQ(floating.num_links(), fixed.num_links());
}

TEST_F(UrdfReader, ContinuousJointsUnlimited) {
  const std::string path = write("two.urdf", kTwoJoints);
  const RobotModel m = load_robot(path, BaseType::Fixed);
  const int hinge = m.find_coord("hinge"), spin = m.find_coord("spin");
  ASSERT_GE(hinge, 0);
  ASSERT_GE(spin, 0);
  const JointLimits& h = m.limits[static_cast<size_t>(hinge)];
  EXPECT_TRUE(h.limited);
  EXPECT_DOUBLE_EQ(h.lower, -1.5);
  EXPECT_DOUBLE_EQ(h.upper, 2.5);
  EXPECT_DOUBLE_EQ(h.effort, 20.0);
  EXPECT_DOUBLE_EQ(h.velocity, 4.0);
  // The continuous joint ignores the lower/upper it was given but keeps effort and velocity.
  const JointLimits& s = m.limits[static_cast<size_t>(spin)];
  EXPECT_FALSE(s.limited);
  EXPECT_DOUBLE_EQ(s.effort, 5.0);
  EXPECT_DOUBLE_EQ(s.velocity, 30.0);
  // A continuous joint with no <limit> at all loads too.
  const std::string text = replaced(kTwoJoints, R"(<limit lower="-1" upper="1" effort="5" velocity="30"/>)", "");
  const RobotModel m2 = load_robot(write("no_limit.urdf", text), BaseType::Fixed);
  EXPECT_FALSE(m2.limits[static_cast<size_t>(m2.find_coord("spin"))].limited);
}

TEST_F(UrdfReader, ProjectRobotsLoad) {
  const std::vector<std::pair<std::string, int>> robots = {
      {"spider", 18}, {"quadruped", 18}, {"biped", 18}, {"hexapod", 24}, {"humanoid", 35}};
  for (const auto& [name, dof] : robots) {
    SCOPED_TRACE(name);
    const RobotModel m = load_robot(std::string(TRAJOPT_SOURCE_DIR) + "/robots/" + name + ".urdf", BaseType::Floating);
    EXPECT_EQ(m.num_coords(), dof);
    EXPECT_TRUE(m.frozen_joints.empty());
  }
}

}  // namespace
}  // namespace trajopt
