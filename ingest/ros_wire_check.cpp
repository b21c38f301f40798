#include "ingest/ros_wire_check.hpp"

#include <cstring>
#include <map>
#include <sstream>
#include <utility>
#include <vector>

namespace livgo::ingest {

namespace {

// Wire sizes of the fixed-size builtins; string is the one variable builtin.
const std::map<std::string, std::size_t>& builtin_sizes() {
  static const std::map<std::string, std::size_t> sizes = {
      {"bool", 1},    {"int8", 1},    {"uint8", 1},   {"byte", 1},    {"char", 1},
      {"int16", 2},   {"uint16", 2},  {"int32", 4},   {"uint32", 4},  {"float32", 4},
      {"int64", 8},   {"uint64", 8},  {"float64", 8}, {"time", 8},    {"duration", 8}};
  return sizes;
}

struct Field {
  std::string name;
  std::size_t builtin_size = 0;  // > 0: fixed-size builtin
  bool is_string = false;
  int message = -1;              // index into Impl::types otherwise
  enum class Array { none, fixed, variable } array = Array::none;
  std::uint64_t fixed_count = 0;
};

struct MessageType {
  std::string name;
  std::vector<Field> fields;
};

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r");
  if (b == std::string::npos) return "";
  const auto e = s.find_last_not_of(" \t\r");
  return s.substr(b, e - b + 1);
}

std::string package_of(const std::string& type) {
  const auto slash = type.find('/');
  return slash == std::string::npos ? "" : type.substr(0, slash);
}

}  // namespace

struct RosWireLayout::Impl {
  std::vector<MessageType> types;  // types[0] is the message itself
  // Wire size when every instance has the same size (no strings, no variable arrays).
  std::vector<std::optional<std::size_t>> fixed_size;
  std::vector<std::size_t> min_size;  // smallest possible wire size

  struct Cursor {
    const std::uint8_t* data;
    std::size_t size;
    std::size_t pos = 0;
    std::size_t left() const { return size - pos; }
  };

  // parse() refuses types that contain themselves, so the recursion ends.
  std::optional<std::string> walk(int type, Cursor& c) const;
  std::optional<std::string> walk_field(const Field& f, Cursor& c) const;
  std::optional<std::string> elements(const Field& f, std::uint64_t count, Cursor& c) const;
};

namespace {

// `each`: the elements' size, or their smallest size when `at_least`.
std::string too_short(const Field& f, std::uint64_t count, std::size_t each, bool at_least,
                      std::size_t at, std::size_t left) {
  std::ostringstream out;
  out << "field " << f.name << ": " << count << " element" << (count == 1 ? "" : "s") << " of "
      << (at_least ? "at least " : "") << each << (each == 1 ? " byte" : " bytes") << " at byte "
      << at << ", " << left << " bytes left";
  return out.str();
}

}  // namespace

std::optional<std::string> RosWireLayout::Impl::elements(const Field& f, std::uint64_t count,
                                                         Cursor& c) const {
  std::size_t each = f.builtin_size;
  if (f.is_string) {
    each = 0;
  } else if (f.message >= 0) {
    each = fixed_size[f.message].value_or(0);
  }
  if (each > 0) {  // fixed-size elements: one bounds check for the whole array
    if (count > c.left() / each) return too_short(f, count, each, false, c.pos, c.left());
    c.pos += static_cast<std::size_t>(count) * each;
    return std::nullopt;
  }
  // Variable-size elements: the count must fit before anything is sized from it.
  const std::size_t smallest = f.is_string ? 4 : std::max<std::size_t>(1, min_size[f.message]);
  if (count > c.left() / smallest) return too_short(f, count, smallest, true, c.pos, c.left());
  for (std::uint64_t i = 0; i < count; ++i) {
    if (f.is_string) {
      if (c.left() < 4) return "field " + f.name + ": string length cut off";
      std::uint32_t n = 0;
      std::memcpy(&n, c.data + c.pos, 4);
      c.pos += 4;
      if (n > c.left()) {
        return "field " + f.name + ": string of " + std::to_string(n) + " bytes at byte " +
               std::to_string(c.pos) + ", " + std::to_string(c.left()) + " bytes left";
      }
      c.pos += n;
    } else if (auto why = walk(f.message, c)) {
      return why;
    }
  }
  return std::nullopt;
}

std::optional<std::string> RosWireLayout::Impl::walk_field(const Field& f, Cursor& c) const {
  std::uint64_t count = 1;
  if (f.array == Field::Array::fixed) count = f.fixed_count;
  if (f.array == Field::Array::variable) {
    if (c.left() < 4) return "field " + f.name + ": array length cut off";
    std::uint32_t n = 0;
    std::memcpy(&n, c.data + c.pos, 4);
    c.pos += 4;
    count = n;
  }
  return elements(f, count, c);
}

std::optional<std::string> RosWireLayout::Impl::walk(int type, Cursor& c) const {
  for (const Field& f : types[type].fields) {
    if (auto why = walk_field(f, c)) return why;
  }
  return std::nullopt;
}

std::optional<RosWireLayout> RosWireLayout::parse(const std::string& type,
                                                  const std::string& definition,
                                                  std::string* error) {
  auto fail = [&](const std::string& what) -> std::optional<RosWireLayout> {
    if (error) *error = type + " definition: " + what;
    return std::nullopt;
  };
  // Sections: the message, then "=====...\nMSG: pkg/Name" per dependency.
  struct Section {
    std::string name;
    std::vector<std::string> lines;
  };
  std::vector<Section> sections = {{type, {}}};
  std::istringstream in(definition);
  std::string line;
  bool expect_name = false;
  while (std::getline(in, line)) {
    const std::string t = trim(line);
    if (t.size() >= 3 && t.find_first_not_of('=') == std::string::npos) {
      expect_name = true;
      continue;
    }
    if (expect_name && t.rfind("MSG:", 0) == 0) {
      sections.push_back({trim(t.substr(4)), {}});
      expect_name = false;
      continue;
    }
    sections.back().lines.push_back(t);
  }
  auto impl = std::make_unique<Impl>();
  std::map<std::string, int> index;
  for (const Section& s : sections) {
    if (index.count(s.name)) continue;  // repeated dependency: the first one counts
    index[s.name] = static_cast<int>(impl->types.size());
    impl->types.push_back({s.name, {}});
  }
  for (const Section& s : sections) {
    MessageType& mt = impl->types[index.at(s.name)];
    if (!mt.fields.empty()) continue;
    for (const std::string& raw : s.lines) {
      const std::string text = trim(raw.substr(0, raw.find('#')));
      if (text.empty()) continue;
      if (raw.find('=') != std::string::npos && raw.find('=') < raw.find('#')) continue;  // const
      std::istringstream words(text);
      std::string type_token, name;
      if (!(words >> type_token >> name)) return fail("cannot read the line '" + raw + "'");
      Field f;
      f.name = name;
      const auto bracket = type_token.find('[');
      std::string base = type_token.substr(0, bracket);
      if (bracket != std::string::npos) {
        const auto close = type_token.find(']', bracket);
        if (close == std::string::npos) return fail("unclosed '[' in '" + raw + "'");
        const std::string n = type_token.substr(bracket + 1, close - bracket - 1);
        if (n.empty()) {
          f.array = Field::Array::variable;
        } else {
          if (n.find_first_not_of("0123456789") != std::string::npos || n.size() > 9)
            return fail("bad array size in '" + raw + "'");
          f.array = Field::Array::fixed;
          f.fixed_count = std::stoull(n);
        }
      }
      if (const auto b = builtin_sizes().find(base); b != builtin_sizes().end()) {
        f.builtin_size = b->second;
      } else if (base == "string") {
        f.is_string = true;
      } else {
        if (base == "Header") {
          base = "std_msgs/Header";
        } else if (base.find('/') == std::string::npos) {
          base = package_of(s.name) + "/" + base;
        }
        const auto found = index.find(base);
        if (found == index.end()) return fail("uses " + base + ", which it does not define");
        f.message = found->second;
      }
      mt.fields.push_back(f);
    }
  }
  // Sizes, dependencies first: repeat until nothing changes (a handful of types).
  const std::size_t n = impl->types.size();
  impl->fixed_size.assign(n, std::nullopt);
  impl->min_size.assign(n, 0);
  std::vector<bool> known(n, false);
  for (std::size_t round = 0; round <= n; ++round) {
    bool changed = false;
    for (std::size_t i = 0; i < n; ++i) {
      if (known[i]) continue;
      bool ready = true, fixed = true;
      std::uint64_t min = 0, size = 0;
      for (const Field& f : impl->types[i].fields) {
        std::uint64_t each_min = 0, each_fixed = 0;
        bool each_is_fixed = true;
        if (f.builtin_size > 0) {
          each_min = each_fixed = f.builtin_size;
        } else if (f.is_string) {
          each_min = 4;
          each_is_fixed = false;
        } else if (!known[f.message]) {
          ready = false;
          break;
        } else {
          each_min = impl->min_size[f.message];
          each_is_fixed = impl->fixed_size[f.message].has_value();
          each_fixed = impl->fixed_size[f.message].value_or(0);
        }
        if (f.array == Field::Array::variable) {
          min += 4;
          fixed = false;
        } else {
          const std::uint64_t count = f.array == Field::Array::fixed ? f.fixed_count : 1;
          min += count * each_min;
          size += count * each_fixed;
          fixed = fixed && each_is_fixed;
        }
        if (min > (1ull << 40)) return fail("impossibly large fixed arrays");
      }
      if (!ready) continue;
      impl->min_size[i] = static_cast<std::size_t>(min);
      if (fixed) impl->fixed_size[i] = static_cast<std::size_t>(size);
      known[i] = changed = true;
    }
    if (!changed) break;
  }
  for (std::size_t i = 0; i < n; ++i) {
    if (!known[i]) return fail(impl->types[i].name + " contains itself");
  }
  return RosWireLayout(std::move(impl));
}

std::optional<std::string> RosWireLayout::check(const std::uint8_t* data,
                                                std::size_t size) const {
  Impl::Cursor c{data, size};
  if (auto why = impl_->walk(0, c)) return why;
  if (c.pos != size) {
    return std::to_string(size - c.pos) + " bytes after the end of the " + impl_->types[0].name +
           " message";
  }
  return std::nullopt;
}

RosWireLayout::RosWireLayout(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
RosWireLayout::~RosWireLayout() = default;
RosWireLayout::RosWireLayout(RosWireLayout&&) noexcept = default;
RosWireLayout& RosWireLayout::operator=(RosWireLayout&&) noexcept = default;

}  // namespace livgo::ingest
