#include "core/config.hpp"

#include <gtest/gtest.h>

#include <fstream>

namespace livgo {
namespace {

enum class Rejection { dual, chi2, none };

struct GateOptions {
  double chi2_probability = 0.99;
  void bind(ConfigSection& s) { s.field("chi2_probability", chi2_probability); }
};

struct TestOptions {
  double noise = 0.1;
  float scale = 1.0f;
  int rate_hz = 200;
  long long big = 0;
  bool enable = true;
  std::string name = "imu";
  std::vector<double> weights{1.0, 2.0};
  std::vector<std::string> topics;
  Eigen::Vector3d lever_arm = Eigen::Vector3d::Zero();
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  Eigen::Matrix4d extrinsic = Eigen::Matrix4d::Identity();
  Rejection rejection = Rejection::dual;
  GateOptions gate;

  void bind(ConfigSection& s) {
    s.field("noise", noise);
    s.field("scale", scale);
    s.field("rate_hz", rate_hz);
    s.field("big", big);
    s.field("enable", enable);
    s.field("name", name);
    s.field("weights", weights);
    s.field("topics", topics);
    s.field("lever_arm", lever_arm);
    s.field("rotation", rotation);
    s.field("extrinsic", extrinsic);
    s.field("rejection", rejection,
            EnumNames<Rejection>{{"dual", Rejection::dual}, {"chi2", Rejection::chi2},
                                 {"none", Rejection::none}});
    s.section("gate", gate);
  }
};

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(Config, AbsentSectionKeepsDefaults) {
  const Config config = Config::from_string("other: {}\n", "test.yaml");
  const auto o = config.get<TestOptions>("imu");
  EXPECT_EQ(o.rate_hz, 200);
  EXPECT_EQ(o.name, "imu");
  EXPECT_EQ(o.rejection, Rejection::dual);
}

TEST(Config, ReadsEveryType) {
  const Config config = Config::from_string(R"(
imu:
  noise: 2.5e-4
  scale: 0.5
  rate_hz: 400
  big: 12345678901
  enable: false
  name: avia
  weights: [3, 4, 5]
  topics: [/a, /b]
  lever_arm: [0.1, -0.2, 0.3]
  rotation: [[0, -1, 0], [1, 0, 0], [0, 0, 1]]
  extrinsic: [1, 0, 0, 0.04,  0, 1, 0, 0.02,  0, 0, 1, -0.03,  0, 0, 0, 1]
  rejection: chi2
  gate:
    chi2_probability: 0.95
)",
                                            "test.yaml");
  const auto o = config.get<TestOptions>("imu");
  EXPECT_DOUBLE_EQ(o.noise, 2.5e-4);
  EXPECT_FLOAT_EQ(o.scale, 0.5f);
  EXPECT_EQ(o.rate_hz, 400);
  EXPECT_EQ(o.big, 12345678901LL);
  EXPECT_FALSE(o.enable);
  EXPECT_EQ(o.name, "avia");
  EXPECT_EQ(o.weights, (std::vector<double>{3, 4, 5}));
  EXPECT_EQ(o.topics, (std::vector<std::string>{"/a", "/b"}));
  EXPECT_TRUE(o.lever_arm.isApprox(Eigen::Vector3d(0.1, -0.2, 0.3)));
  EXPECT_DOUBLE_EQ(o.rotation(0, 1), -1.0);
  EXPECT_DOUBLE_EQ(o.rotation(1, 0), 1.0);
  EXPECT_DOUBLE_EQ(o.extrinsic(0, 3), 0.04);
  EXPECT_DOUBLE_EQ(o.extrinsic(2, 3), -0.03);
  EXPECT_EQ(o.rejection, Rejection::chi2);
  EXPECT_DOUBLE_EQ(o.gate.chi2_probability, 0.95);
}

TEST(Config, MisspeltKeyNamesFileKeyAndLine) {
  const Config config =
      Config::from_string("imu:\n  noise: 0.2\n  rate_hx: 100\n", "configs/rig.yaml");
  const std::string message = error_of([&] { config.get<TestOptions>("imu"); });
  EXPECT_NE(message.find("configs/rig.yaml:3"), std::string::npos) << message;
  EXPECT_NE(message.find("imu.rate_hx"), std::string::npos) << message;
  EXPECT_NE(message.find("unknown key"), std::string::npos) << message;
}

TEST(Config, MisspeltNestedKey) {
  const Config config =
      Config::from_string("imu:\n  gate:\n    chi2_prob: 0.9\n", "rig.yaml");
  const std::string message = error_of([&] { config.get<TestOptions>("imu"); });
  EXPECT_NE(message.find("rig.yaml:3"), std::string::npos) << message;
  EXPECT_NE(message.find("imu.gate.chi2_prob"), std::string::npos) << message;
}

TEST(Config, WrongTypesNameKeyAndLine) {
  const struct {
    const char* yaml;
    const char* expect;
  } cases[] = {
      {"imu:\n  rate_hz: fast\n", "rig.yaml:2: key 'imu.rate_hz': expected an integer, got 'fast'"},
      {"imu:\n  rate_hz: 1.5\n", "expected an integer"},
      {"imu:\n\n  noise: [1]\n", "rig.yaml:3: key 'imu.noise': expected a number, got a list"},
      {"imu:\n  enable: maybe\n", "expected true or false"},
      {"imu:\n  lever_arm: [1, 2]\n", "expected 3 numbers, got 2"},
      {"imu:\n  lever_arm: [1, x, 2]\n", "expected a number, got 'x'"},
      {"imu:\n  rejection: strict\n", "unknown value 'strict' (expected one of: dual, chi2, none)"},
      {"imu:\n  name: {a: 1}\n", "expected a string, got a mapping"},
      {"imu:\n  gate: 3\n", "expected a mapping"},
      {"imu: 5\n", "section 'imu': expected a mapping"},
      {"imu:\n  noise:\n", "expected a number, got no value"},
  };
  for (const auto& c : cases) {
    const Config config = Config::from_string(c.yaml, "rig.yaml");
    const std::string message = error_of([&] { config.get<TestOptions>("imu"); });
    EXPECT_NE(message.find(c.expect), std::string::npos) << c.yaml << " -> " << message;
  }
}

TEST(Config, UnknownSectionIsReported) {
  const Config config = Config::from_string("imu: {}\nimuu:\n  noise: 1\n", "rig.yaml");
  config.get<TestOptions>("imu");
  const std::string message = error_of([&] { config.check_all_sections_read(); });
  EXPECT_NE(message.find("rig.yaml:2: key 'imuu': unknown section"), std::string::npos)
      << message;
}

TEST(Config, SyntaxErrorNamesLine) {
  const std::string message =
      error_of([] { Config::from_string("imu:\n  noise: [1, 2\n  rate: 3\n", "bad.yaml"); });
  EXPECT_NE(message.find("bad.yaml:"), std::string::npos) << message;
  EXPECT_NE(message.find("YAML syntax error"), std::string::npos) << message;
}

TEST(Config, TopLevelMustBeMapping) {
  const std::string message = error_of([] { Config::from_string("- a\n- b\n", "list.yaml"); });
  EXPECT_NE(message.find("list.yaml: expected a mapping"), std::string::npos) << message;
}

TEST(Config, MissingFileIsNamed) {
  const std::string message = error_of([] { Config::load_file("/nonexistent/rig.yaml"); });
  EXPECT_EQ(message, "/nonexistent/rig.yaml: cannot open config file");
}

TEST(Config, EmptyFileIsAllDefaults) {
  const Config config = Config::from_string("", "empty.yaml");
  EXPECT_EQ(config.get<TestOptions>("imu").rate_hz, 200);
  EXPECT_NO_THROW(config.check_all_sections_read());
}

TEST(Config, OverridesReplaceFileValues) {
  Config config = Config::from_string("imu:\n  rate_hz: 100\n", "rig.yaml");
  config.apply_override("imu.rate_hz=250");
  config.apply_override("imu.gate.chi2_probability=0.5");
  config.apply_override("imu.lever_arm=[1, 2, 3]");
  config.apply_override("imu.name=mid360");
  const auto o = config.get<TestOptions>("imu");
  EXPECT_EQ(o.rate_hz, 250);
  EXPECT_DOUBLE_EQ(o.gate.chi2_probability, 0.5);
  EXPECT_TRUE(o.lever_arm.isApprox(Eigen::Vector3d(1, 2, 3)));
  EXPECT_EQ(o.name, "mid360");
}

TEST(Config, OverrideErrorsNameTheOverride) {
  Config config;
  config.apply_override("imu.rate_hx=5");
  std::string message = error_of([&] { config.get<TestOptions>("imu"); });
  EXPECT_NE(message.find("--set imu.rate_hx=5: key 'imu.rate_hx': unknown key"),
            std::string::npos)
      << message;

  Config typed;
  typed.apply_override("imu.rate_hz=abc");
  message = error_of([&] { typed.get<TestOptions>("imu"); });
  EXPECT_NE(message.find("--set imu.rate_hz=abc"), std::string::npos) << message;
  EXPECT_NE(message.find("expected an integer"), std::string::npos) << message;

  Config config2;
  EXPECT_NE(error_of([&] { config2.apply_override("rate_hz=5"); }).find("section.key=value"),
            std::string::npos);
  EXPECT_NE(error_of([&] { config2.apply_override("imu.rate_hz"); }).find("section.key=value"),
            std::string::npos);
  EXPECT_NE(error_of([&] { config2.apply_override("imu..x=1"); }).find("empty name"),
            std::string::npos);
}

TEST(Config, WriterRoundTripsEffectiveValues) {
  Config config = Config::from_string(
      "imu:\n  rate_hz: 123\n  rejection: none\n  lever_arm: [1, 2, 3]\n  gate: {chi2_probability: 0.7}\n",
      "rig.yaml");
  auto o = config.get<TestOptions>("imu");
  ConfigWriter writer;
  writer.add("imu", o);
  const std::string yaml = writer.yaml();
  const Config again = Config::from_string(yaml, "dump.yaml");
  const auto o2 = again.get<TestOptions>("imu");
  EXPECT_EQ(o2.rate_hz, 123);
  EXPECT_EQ(o2.rejection, Rejection::none);
  EXPECT_TRUE(o2.lever_arm.isApprox(o.lever_arm));
  EXPECT_TRUE(o2.extrinsic.isApprox(o.extrinsic));
  EXPECT_DOUBLE_EQ(o2.gate.chi2_probability, 0.7);
  EXPECT_DOUBLE_EQ(o2.noise, o.noise);
  EXPECT_EQ(o2.weights, o.weights);
}

}  // namespace
}  // namespace livgo
