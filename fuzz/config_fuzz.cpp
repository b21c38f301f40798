// Config parsing must turn any bytes into either options or a livgo::Error, nothing else.
#include <cstdint>
#include <string>

#include "core/config.hpp"

namespace {

enum class Mode { a, b };

struct Nested {
  double x = 0;
  void bind(livgo::ConfigSection& s) { s.field("x", x); }
};

struct FuzzOptions {
  double d = 0;
  int i = 0;
  bool b = false;
  std::string s;
  std::vector<double> v;
  Eigen::Vector3d v3 = Eigen::Vector3d::Zero();
  Eigen::Matrix4d m4 = Eigen::Matrix4d::Identity();
  Mode mode = Mode::a;
  Nested nested;
  void bind(livgo::ConfigSection& c) {
    c.field("d", d);
    c.field("i", i);
    c.field("b", b);
    c.field("s", s);
    c.field("v", v);
    c.field("v3", v3);
    c.field("m4", m4);
    c.field("mode", mode, livgo::EnumNames<Mode>{{"a", Mode::a}, {"b", Mode::b}});
    c.section("nested", nested);
  }
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    livgo::Config config = livgo::Config::from_string(text, "fuzz.yaml");
    // The first line, if it looks like one, doubles as a --set override.
    const auto newline = text.find('\n');
    if (newline != std::string::npos && text.find('=') < newline)
      config.apply_override(text.substr(0, newline));
    FuzzOptions options = config.get<FuzzOptions>("a");
    config.get<FuzzOptions>("b");
    config.check_all_sections_read();
    livgo::ConfigWriter writer;
    writer.add("a", options);
    (void)writer.yaml();
  } catch (const livgo::Error&) {
  }
  return 0;
}
