#pragma once
// YAML configuration mapped onto plain option structs, one struct per module stage.
//
// An options struct declares its keys once, in a bind() member:
//
//   struct ImuOptions {
//     double gyro_noise = 2.4e-4;
//     int rate_hz = 200;
//     void bind(ConfigSection& s) {
//       s.field("gyro_noise", gyro_noise, "gyro white noise, rad/s/sqrt(Hz)");
//       s.field("rate_hz", rate_hz, "nominal sample rate");
//     }
//   };
//   ImuOptions imu = config.get<ImuOptions>("imu");
//
// The same bind() reads a section (keys absent from the file keep their defaults), writes the
// effective values back for `livgo config show`, and lists what the section accepts. A key
// the struct does not declare, or a value of the wrong type, is a livgo::Error naming the file,
// the line and the key. yaml-cpp stays out of this header.
#include <Eigen/Core>
#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "core/error.hpp"

namespace livgo {

class ConfigSection;
namespace detail {
struct ConfigTree;
struct SectionState;
}  // namespace detail

class Config {
 public:
  Config();  // empty: every section takes its defaults
  ~Config();
  Config(Config&&) noexcept;
  Config& operator=(Config&&) noexcept;
  Config(const Config&) = delete;
  Config& operator=(const Config&) = delete;

  // Throws InputError (file unreadable, YAML syntax error with line, top level not a map).
  static Config load_file(const std::string& path);
  // `source_name` stands for the file in error messages.
  static Config from_string(const std::string& yaml_text, const std::string& source_name);

  // "section.sub.key=value": the value is parsed as YAML ("3", "true", "[1, 2, 3]", "text").
  // Errors in overridden keys name the override instead of a file line.
  void apply_override(const std::string& assignment);

  template <class Options>
  Options get(const std::string& section_name) const {
    Options options;
    read(section_name, options);
    return options;
  }
  template <class Options>
  void read(const std::string& section_name, Options& options) const;

  // Marks a top-level section as accepted without reading it (e.g. the truth and timeline
  // that an earlier run wrote next to its options).
  void ignore_section(const std::string& name) const;

  // After every module has read its sections: top-level sections nobody read are errors
  // (a misspelt section name would otherwise be ignored silently).
  void check_all_sections_read() const;

  const std::string& source() const;

 private:
  ConfigSection open_section(const std::string& name) const;
  std::unique_ptr<detail::ConfigTree> tree_;
};

// Writes the effective values of option structs as YAML (for `livgo config show`).
class ConfigWriter {
 public:
  ConfigWriter();
  ~ConfigWriter();
  template <class Options>
  void add(const std::string& section_name, Options& options);
  std::string yaml() const;

 private:
  ConfigSection open_section(const std::string& name);
  std::unique_ptr<detail::ConfigTree> tree_;
};

// A choice among named values, for enum fields: {{"dual", Rejection::dual}, ...}.
template <class Enum>
using EnumNames = std::vector<std::pair<const char*, Enum>>;

// One YAML mapping being read into (or written from) an options struct.
class ConfigSection {
 public:
  explicit ConfigSection(std::unique_ptr<detail::SectionState> state);
  ~ConfigSection();
  ConfigSection(ConfigSection&&) noexcept;
  ConfigSection(const ConfigSection&) = delete;
  ConfigSection& operator=(const ConfigSection&) = delete;

  void field(const char* key, double& value, const char* help = "");
  void field(const char* key, float& value, const char* help = "");
  void field(const char* key, int& value, const char* help = "");
  void field(const char* key, long long& value, const char* help = "");
  void field(const char* key, bool& value, const char* help = "");
  void field(const char* key, std::string& value, const char* help = "");
  void field(const char* key, std::vector<double>& value, const char* help = "");
  void field(const char* key, std::vector<std::string>& value, const char* help = "");
  void field(const char* key, Eigen::Vector3d& value, const char* help = "");
  // Matrices as a flat row-major list or as a list of rows.
  void field(const char* key, Eigen::Matrix3d& value, const char* help = "");
  void field(const char* key, Eigen::Matrix4d& value, const char* help = "");

  template <class Enum>
  void field(const char* key, Enum& value, const EnumNames<Enum>& names, const char* help = "") {
    std::vector<std::string> labels;
    std::string current;
    for (const auto& [label, v] : names) {
      labels.emplace_back(label);
      if (v == value) current = label;
    }
    const int chosen = choice(key, current, labels, help);
    if (chosen >= 0) value = names[static_cast<size_t>(chosen)].second;
  }

  // A nested mapping bound by the sub-struct's own bind().
  template <class Sub>
  void section(const char* key, Sub& sub) {
    ConfigSection child = child_section(key);
    sub.bind(child);
    child.finish();
  }

  // Unknown keys become errors here; called by Config::read / nested section().
  void finish();

  bool reading() const;

 private:
  int choice(const char* key, const std::string& current, const std::vector<std::string>& labels,
             const char* help);
  ConfigSection child_section(const char* key);
  std::unique_ptr<detail::SectionState> state_;
};

template <class Options>
void Config::read(const std::string& section_name, Options& options) const {
  ConfigSection section = open_section(section_name);
  options.bind(section);
  section.finish();
}

template <class Options>
void ConfigWriter::add(const std::string& section_name, Options& options) {
  ConfigSection section = open_section(section_name);
  options.bind(section);
}

}  // namespace livgo
