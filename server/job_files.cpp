#include "server/job_files.hpp"

#include <yaml-cpp/yaml.h>
#include <zip.h>

#include <algorithm>
#include <filesystem>
#include <fstream>

#include "core/error.hpp"

namespace fs = std::filesystem;

namespace livgo::server {

JobPaths::JobPaths(const std::string& data_dir, const std::string& id)
    : data(data_dir),
      dir(data_dir + "/jobs/" + id),
      inputs(dir + "/inputs"),
      output(dir + "/output"),
      config(dir + "/config.yaml"),
      zip(dir + "/all.zip"),
      log(dir + "/job.log") {}

std::optional<std::string> sanitize_file_name(const std::string& name) {
  if (name.empty() || name.size() > 128 || name.front() == '.') return std::nullopt;
  for (char c : name) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                    c == '.' || c == '-' || c == '_' || c == '+';
    if (!ok) return std::nullopt;
  }
  if (name.find("..") != std::string::npos) return std::nullopt;
  return name;
}

const char* kind_name(InputKind k) {
  switch (k) {
    case InputKind::rosbag: return "rosbag1";
    case InputKind::rinex_obs: return "rinex_obs";
    case InputKind::rinex_nav: return "rinex_nav";
    case InputKind::ubx: return "ubx";
    case InputKind::unknown: return "unknown";
  }
  return "unknown";
}

InputKind detect_input_kind(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::string head(4096, '\0');
  in.read(head.data(), static_cast<std::streamsize>(head.size()));
  head.resize(static_cast<size_t>(in.gcount()));
  if (head.rfind("#ROSBAG V2.0\n", 0) == 0) return InputKind::rosbag;
  if (head.size() >= 2 && static_cast<unsigned char>(head[0]) == 0xB5 &&
      static_cast<unsigned char>(head[1]) == 0x62) {
    return InputKind::ubx;
  }
  // RINEX: the first line's label (columns 61-80) and file type (column 21).
  const auto eol = head.find('\n');
  const std::string first = head.substr(0, eol);
  if (first.size() >= 80 && first.compare(60, 20, "RINEX VERSION / TYPE") == 0) {
    const char type = first[20];
    if (type == 'O') return InputKind::rinex_obs;
    if (type == 'N' || type == 'G' || type == 'H' || type == 'L' || type == 'C' || type == 'E' ||
        type == 'J' || type == 'I') {
      return InputKind::rinex_nav;
    }
  }
  return InputKind::unknown;
}

std::string mime_type(const std::string& name) {
  const auto ext = fs::path(name).extension().string();
  if (ext == ".json") return "application/json";
  if (ext == ".geojson") return "application/geo+json";
  if (ext == ".kml") return "application/vnd.google-earth.kml+xml";
  if (ext == ".csv") return "text/csv";
  if (ext == ".tum" || ext == ".log" || ext == ".txt") return "text/plain";
  if (ext == ".yaml" || ext == ".yml") return "application/yaml";
  if (ext == ".zip") return "application/zip";
  if (ext == ".ply") return "application/ply";
  if (ext == ".las") return "application/vnd.las";
  return "application/octet-stream";
}

std::vector<Asset> list_assets(const JobPaths& paths) {
  std::vector<Asset> out;
  std::error_code ec;
  if (fs::is_directory(paths.output, ec)) {
    for (const auto& e : fs::directory_iterator(paths.output, ec)) {
      if (!e.is_regular_file(ec)) continue;
      const auto name = e.path().filename().string();
      out.push_back({name, static_cast<unsigned long long>(e.file_size(ec)), mime_type(name), e.path().string()});
    }
  }
  std::sort(out.begin(), out.end(), [](const Asset& a, const Asset& b) { return a.name < b.name; });
  for (const auto* extra : {&paths.zip, &paths.log}) {
    if (fs::is_regular_file(*extra, ec)) {
      const auto name = fs::path(*extra).filename().string();
      out.push_back({name, static_cast<unsigned long long>(fs::file_size(*extra, ec)), mime_type(name), *extra});
    }
  }
  return out;
}

void write_zip(const std::string& folder, const std::string& zip_path) {
  const std::string tmp = zip_path + ".part";
  fs::remove(tmp);
  int err = 0;
  zip_t* zip = zip_open(tmp.c_str(), ZIP_CREATE | ZIP_TRUNCATE, &err);
  if (!zip) throw Error(zip_path + ": cannot create the archive (libzip error " + std::to_string(err) + ")");
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(folder)) {
    if (e.is_regular_file()) files.push_back(e.path());
  }
  std::sort(files.begin(), files.end());
  for (const auto& f : files) {
    zip_source_t* src = zip_source_file(zip, f.c_str(), 0, -1);
    const zip_int64_t index =
        src ? zip_file_add(zip, f.filename().c_str(), src, ZIP_FL_ENC_UTF_8 | ZIP_FL_OVERWRITE) : -1;
    if (index < 0) {
      if (src) zip_source_free(src);
      const std::string msg = zip_strerror(zip);
      zip_discard(zip);
      fs::remove(tmp);
      throw Error(zip_path + ": cannot add " + f.filename().string() + ": " + msg);
    }
    // Binary point clouds barely compress; storing them keeps the archive step fast.
    const bool store = f.extension() == ".ply" || f.extension() == ".zip";
    zip_set_file_compression(zip, static_cast<zip_uint64_t>(index), store ? ZIP_CM_STORE : ZIP_CM_DEFLATE, 0);
  }
  if (zip_close(zip) != 0) {
    const std::string msg = zip_strerror(zip);
    zip_discard(zip);
    fs::remove(tmp);
    throw Error(zip_path + ": cannot write the archive: " + msg);
  }
  fs::rename(tmp, zip_path);
}

PresetCatalog::PresetCatalog(std::string config_dir) : dir_(std::move(config_dir)) {}

std::vector<std::string> PresetCatalog::names() const {
  std::vector<std::string> out;
  std::error_code ec;
  for (const auto& sub : {dir_, dir_ + "/presets"}) {
    if (!fs::is_directory(sub, ec)) continue;
    for (const auto& e : fs::directory_iterator(sub, ec)) {
      if (e.path().extension() == ".yaml") out.push_back(e.path().stem().string());
    }
  }
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

std::optional<PresetCatalog::Preset> PresetCatalog::find(const std::string& name) const {
  if (!sanitize_file_name(name)) return std::nullopt;
  std::error_code ec;
  if (fs::is_regular_file(dir_ + "/" + name + ".yaml", ec)) return Preset{dir_ + "/" + name + ".yaml", false};
  if (fs::is_regular_file(dir_ + "/presets/" + name + ".yaml", ec)) {
    return Preset{dir_ + "/presets/" + name + ".yaml", true};
  }
  return std::nullopt;
}

namespace {
void flatten(const YAML::Node& node, const std::string& prefix, std::vector<std::string>& out) {
  if (node.IsMap()) {
    for (const auto& kv : node) {
      const auto key = kv.first.as<std::string>();
      flatten(kv.second, prefix.empty() ? key : prefix + "." + key, out);
    }
  } else if (node.IsScalar()) {
    out.push_back(prefix + "=" + node.as<std::string>());
  } else if (node.IsSequence()) {
    YAML::Emitter e;
    e << YAML::Flow << node;
    out.push_back(prefix + "=" + e.c_str());
  }
}
}  // namespace

std::vector<std::string> flatten_yaml(const std::string& path) {
  try {
    std::vector<std::string> out;
    flatten(YAML::LoadFile(path), "", out);
    return out;
  } catch (const YAML::Exception& e) {
    throw Error(fs::path(path).filename().string() + ": " + e.what());
  }
}

}  // namespace livgo::server
