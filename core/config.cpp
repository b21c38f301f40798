#include "core/config.hpp"

#include <yaml-cpp/yaml.h>

#include <cstdio>
#include <fstream>
#include <set>
#include <sstream>

namespace livgo {
namespace detail {

struct ConfigTree {
  YAML::Node root = YAML::Node(YAML::NodeType::Map);
  std::string source = "<defaults>";
  // Dotted paths set by --set, with the text the user typed, to name them in errors.
  std::map<std::string, std::string> overrides;
  mutable std::set<std::string> read_sections;
};

struct SectionState {
  const ConfigTree* tree = nullptr;
  YAML::Node node;   // the mapping of this section (undefined when absent from the file)
  std::string path;  // dotted path from the root, e.g. "gnss.rejection"
  bool reading = true;
  std::set<std::string> declared;
};

}  // namespace detail

namespace {

using detail::SectionState;

std::string join(const std::string& path, const std::string& key) {
  return path.empty() ? key : path + "." + key;
}

// "FILE:LINE: key 'a.b'" or "--set a.b=v: key 'a.b'".
std::string where(const SectionState& s, const std::string& key_path, const YAML::Mark& mark) {
  const auto it = s.tree->overrides.find(key_path);
  if (it != s.tree->overrides.end()) return "--set " + it->second + ": key '" + key_path + "'";
  std::string out = s.tree->source;
  if (!mark.is_null()) out += ":" + std::to_string(mark.line + 1);
  return out + ": key '" + key_path + "'";
}

[[noreturn]] void fail(const SectionState& s, const std::string& key, const YAML::Node& node,
                       const std::string& what) {
  throw Error(where(s, join(s.path, key), node.Mark()) + ": " + what);
}

std::string describe(const YAML::Node& node) {
  if (node.IsNull()) return "no value";
  if (node.IsSequence()) return "a list";
  if (node.IsMap()) return "a mapping";
  return "'" + node.Scalar() + "'";
}

template <class T>
T scalar_as(const SectionState& s, const std::string& key, const YAML::Node& node,
            const char* expected) {
  if (!node.IsScalar()) fail(s, key, node, std::string("expected ") + expected + ", got " +
                                               describe(node));
  try {
    return node.as<T>();
  } catch (const YAML::Exception&) {
    fail(s, key, node, std::string("expected ") + expected + ", got " + describe(node));
  }
}

std::vector<double> number_list(const SectionState& s, const std::string& key,
                                const YAML::Node& node) {
  if (!node.IsSequence()) fail(s, key, node, "expected a list of numbers, got " + describe(node));
  std::vector<double> out;
  for (const auto& item : node) {
    if (item.IsSequence()) {  // matrices may be given as rows
      for (const auto& x : item) out.push_back(scalar_as<double>(s, key, x, "a number"));
    } else {
      out.push_back(scalar_as<double>(s, key, item, "a number"));
    }
  }
  return out;
}

// Looks `key` up in a reading section; records it as declared either way. Returns an
// undefined node when absent (the default stays).
YAML::Node lookup(SectionState& s, const char* key) {
  s.declared.insert(key);
  if (!s.node.IsDefined() || s.node.IsNull()) return YAML::Node(YAML::NodeType::Undefined);
  const YAML::Node& node = s.node;  // const lookup: never inserts the key
  return node[key];
}

template <class T, class Write>
void bind_value(SectionState& s, const char* key, T& value, const char* expected, Write write) {
  if (!s.reading) {
    s.declared.insert(key);
    s.node[key] = write(value);
    return;
  }
  const YAML::Node node = lookup(s, key);
  if (node.IsDefined()) value = scalar_as<T>(s, key, node, expected);
}

// 15 significant digits: exact for any value a person typed, without yaml-cpp's 17-digit
// noise (0.00024000000000000001).
YAML::Node number_node(double value) {
  char text[32];
  std::snprintf(text, sizeof(text), "%.15g", value);
  return YAML::Node(std::string(text));
}

template <int N>
YAML::Node flow_list(const double* data) {
  YAML::Node list(YAML::NodeType::Sequence);
  for (int i = 0; i < N; ++i) list.push_back(number_node(data[i]));
  list.SetStyle(YAML::EmitterStyle::Flow);
  return list;
}

template <class Matrix>
void bind_matrix(SectionState& s, const char* key, Matrix& value) {
  constexpr int rows = Matrix::RowsAtCompileTime;
  constexpr int cols = Matrix::ColsAtCompileTime;
  if (!s.reading) {
    s.declared.insert(key);
    if constexpr (cols == 1) {
      s.node[key] = flow_list<rows>(value.data());
    } else {
      YAML::Node list(YAML::NodeType::Sequence);
      for (int r = 0; r < rows; ++r) {
        const Eigen::Matrix<double, cols, 1> row = value.row(r).transpose();
        list.push_back(flow_list<cols>(row.data()));
      }
      s.node[key] = list;
    }
    return;
  }
  const YAML::Node node = lookup(s, key);
  if (!node.IsDefined()) return;
  const std::vector<double> numbers = number_list(s, key, node);
  if (numbers.size() != static_cast<size_t>(rows * cols)) {
    fail(s, key, node, "expected " + std::to_string(rows * cols) + " numbers, got " +
                           std::to_string(numbers.size()));
  }
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c) value(r, c) = numbers[static_cast<size_t>(r * cols + c)];
}

// yaml-cpp's Node::operator= writes through to the referenced node (and throws on a lookup of
// a missing key), so nodes are only ever copy-constructed or reset() here, never assigned.
YAML::Node defined_or_undefined(const YAML::Node& node) {
  return node.IsDefined() ? node : YAML::Node(YAML::NodeType::Undefined);
}

std::unique_ptr<SectionState> make_section(const detail::ConfigTree* tree, const YAML::Node& node,
                                           std::string path, bool reading) {
  auto state = std::make_unique<SectionState>();
  state->tree = tree;
  state->node.reset(defined_or_undefined(node));
  state->path = std::move(path);
  state->reading = reading;
  return state;
}

YAML::Node parse_yaml(const std::string& text, const std::string& source) {
  try {
    return YAML::Load(text);
  } catch (const YAML::ParserException& e) {
    throw InputError(source + ":" + std::to_string(e.mark.line + 1),
                     "YAML syntax error: " + e.msg);
  }
}

}  // namespace

// ---- Config ----

Config::Config() : tree_(std::make_unique<detail::ConfigTree>()) {}
Config::~Config() = default;
Config::Config(Config&&) noexcept = default;
Config& Config::operator=(Config&&) noexcept = default;

Config Config::from_string(const std::string& yaml_text, const std::string& source_name) {
  Config config;
  config.tree_->source = source_name;
  YAML::Node root = parse_yaml(yaml_text, source_name);
  if (root.IsNull() || !root.IsDefined()) return config;  // an empty file is all defaults
  if (!root.IsMap()) {
    throw InputError(source_name, "expected a mapping of sections at the top level, got " +
                                      describe(root));
  }
  config.tree_->root.reset(root);
  return config;
}

Config Config::load_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "cannot open config file");
  std::stringstream text;
  text << in.rdbuf();
  return from_string(text.str(), path);
}

void Config::apply_override(const std::string& assignment) {
  const size_t eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0) {
    throw Error("--set " + assignment + ": expected section.key=value");
  }
  const std::string path = assignment.substr(0, eq);
  const std::string value_text = assignment.substr(eq + 1);
  std::vector<std::string> parts;
  std::stringstream split(path);
  for (std::string part; std::getline(split, part, '.');) {
    if (part.empty()) throw Error("--set " + assignment + ": empty name in '" + path + "'");
    parts.push_back(part);
  }
  if (parts.size() < 2) throw Error("--set " + assignment + ": expected section.key=value");

  YAML::Node value;
  try {
    value = value_text.empty() ? YAML::Node(std::string()) : YAML::Load(value_text);
  } catch (const YAML::ParserException& e) {
    throw Error("--set " + assignment + ": cannot parse value: " + e.msg);
  }
  // Walk down from the root (nodes are references), creating mappings as needed.
  YAML::Node current = tree_->root;
  for (size_t i = 0; i + 1 < parts.size(); ++i) {
    YAML::Node child = current[parts[i]];
    if (child.IsDefined() && !child.IsNull() && !child.IsMap()) {
      throw Error("--set " + assignment + ": '" + parts[i] + "' is not a section");
    }
    if (!child.IsDefined() || child.IsNull()) child = YAML::Node(YAML::NodeType::Map);
    current.reset(child);
  }
  current[parts.back()] = value;
  tree_->overrides[path] = assignment;
}

ConfigSection Config::open_section(const std::string& name) const {
  tree_->read_sections.insert(name);
  const YAML::Node& root = tree_->root;
  YAML::Node node = root[name];
  if (node.IsDefined() && !node.IsNull() && !node.IsMap()) {
    throw Error(tree_->source + (node.Mark().is_null() ? "" : ":" + std::to_string(node.Mark().line + 1)) +
                ": section '" + name + "': expected a mapping, got " + describe(node));
  }
  return ConfigSection(make_section(tree_.get(), node, name, true));
}

void Config::ignore_section(const std::string& name) const { tree_->read_sections.insert(name); }

void Config::check_all_sections_read() const {
  for (const auto& entry : tree_->root) {
    const std::string name = entry.first.Scalar();
    if (tree_->read_sections.count(name)) continue;
    SectionState top;
    top.tree = tree_.get();
    throw Error(where(top, name, entry.first.Mark()) + ": unknown section");
  }
}

const std::string& Config::source() const { return tree_->source; }

// ---- ConfigWriter ----

ConfigWriter::ConfigWriter() : tree_(std::make_unique<detail::ConfigTree>()) {}
ConfigWriter::~ConfigWriter() = default;

ConfigSection ConfigWriter::open_section(const std::string& name) {
  tree_->root[name] = YAML::Node(YAML::NodeType::Map);
  return ConfigSection(make_section(tree_.get(), tree_->root[name], name, false));
}

std::string ConfigWriter::yaml() const {
  YAML::Emitter out;
  out << tree_->root;
  return std::string(out.c_str()) + "\n";
}

// ---- ConfigSection ----

ConfigSection::ConfigSection(std::unique_ptr<detail::SectionState> state)
    : state_(std::move(state)) {}
ConfigSection::~ConfigSection() = default;
ConfigSection::ConfigSection(ConfigSection&&) noexcept = default;

bool ConfigSection::reading() const { return state_->reading; }

void ConfigSection::field(const char* key, double& value, const char*) {
  bind_value(*state_, key, value, "a number", [](double v) { return number_node(v); });
}
void ConfigSection::field(const char* key, float& value, const char*) {
  bind_value(*state_, key, value, "a number", [](float v) { return number_node(v); });
}
void ConfigSection::field(const char* key, int& value, const char*) {
  bind_value(*state_, key, value, "an integer", [](int v) { return YAML::Node(v); });
}
void ConfigSection::field(const char* key, long long& value, const char*) {
  bind_value(*state_, key, value, "an integer", [](long long v) { return YAML::Node(v); });
}
void ConfigSection::field(const char* key, bool& value, const char*) {
  bind_value(*state_, key, value, "true or false", [](bool v) { return YAML::Node(v); });
}
void ConfigSection::field(const char* key, std::string& value, const char*) {
  bind_value(*state_, key, value, "a string", [](const std::string& v) { return YAML::Node(v); });
}

void ConfigSection::field(const char* key, std::vector<double>& value, const char*) {
  SectionState& s = *state_;
  if (!s.reading) {
    s.declared.insert(key);
    YAML::Node list(YAML::NodeType::Sequence);
    for (double v : value) list.push_back(number_node(v));
    list.SetStyle(YAML::EmitterStyle::Flow);
    s.node[key] = list;
    return;
  }
  const YAML::Node node = lookup(s, key);
  if (node.IsDefined()) value = number_list(s, key, node);
}

void ConfigSection::field(const char* key, std::vector<std::string>& value, const char*) {
  SectionState& s = *state_;
  if (!s.reading) {
    s.declared.insert(key);
    YAML::Node list(YAML::NodeType::Sequence);
    for (const auto& v : value) list.push_back(v);
    list.SetStyle(YAML::EmitterStyle::Flow);
    s.node[key] = list;
    return;
  }
  const YAML::Node node = lookup(s, key);
  if (!node.IsDefined()) return;
  if (!node.IsSequence()) fail(s, key, node, "expected a list of strings, got " + describe(node));
  std::vector<std::string> out;
  for (const auto& item : node) out.push_back(scalar_as<std::string>(s, key, item, "a string"));
  value = std::move(out);
}

void ConfigSection::field(const char* key, Eigen::Vector3d& value, const char*) {
  bind_matrix(*state_, key, value);
}
void ConfigSection::field(const char* key, Eigen::Matrix3d& value, const char*) {
  bind_matrix(*state_, key, value);
}
void ConfigSection::field(const char* key, Eigen::Matrix4d& value, const char*) {
  bind_matrix(*state_, key, value);
}

int ConfigSection::choice(const char* key, const std::string& current,
                          const std::vector<std::string>& labels, const char*) {
  SectionState& s = *state_;
  if (!s.reading) {
    s.declared.insert(key);
    s.node[key] = current;
    return -1;
  }
  const YAML::Node node = lookup(s, key);
  if (!node.IsDefined()) return -1;
  const auto text = scalar_as<std::string>(s, key, node, "a name");
  for (size_t i = 0; i < labels.size(); ++i)
    if (labels[i] == text) return static_cast<int>(i);
  std::string options;
  for (const auto& l : labels) options += (options.empty() ? "" : ", ") + l;
  fail(s, key, node, "unknown value '" + text + "' (expected one of: " + options + ")");
}

ConfigSection ConfigSection::child_section(const char* key) {
  SectionState& s = *state_;
  s.declared.insert(key);
  if (!s.reading) {
    s.node[key] = YAML::Node(YAML::NodeType::Map);
    return ConfigSection(make_section(s.tree, s.node[key], join(s.path, key), false));
  }
  YAML::Node node = lookup(s, key);
  if (node.IsDefined() && !node.IsNull() && !node.IsMap()) {
    fail(s, key, node, "expected a mapping, got " + describe(node));
  }
  return ConfigSection(make_section(s.tree, node, join(s.path, key), true));
}

void ConfigSection::finish() {
  const SectionState& s = *state_;
  if (!s.reading || !s.node.IsDefined() || !s.node.IsMap()) return;
  for (const auto& entry : s.node) {
    const std::string key = entry.first.Scalar();
    if (s.declared.count(key)) continue;
    std::string known;
    for (const auto& k : s.declared) known += (known.empty() ? "" : ", ") + k;
    throw Error(where(s, join(s.path, key), entry.first.Mark()) + ": unknown key" +
                (known.empty() ? std::string() : " (known keys: " + known + ")"));
  }
}

}  // namespace livgo
