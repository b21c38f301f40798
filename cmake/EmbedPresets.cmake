# Generates OUTPUT, a C++ file defining
#   const std::vector<std::pair<std::string, std::string>>& livgo::sim::builtin_presets()
# from every config/sim/*.yaml, so `livgo simulate --scenario NAME` works from any folder and
# in an installed or containerised binary, and livgo::sim::platform_presets() from every
# config/presets/*.yaml (the estimator presets the simulator writes into a log's livgo.yaml).
# Run as: cmake -DSOURCE_DIR=.. -DOUTPUT=.. -P this.
function(embed_folder folder out_var)
  file(GLOB presets "${SOURCE_DIR}/${folder}/*.yaml")
  list(SORT presets)
  set(body "")
  foreach(preset ${presets})
    get_filename_component(name "${preset}" NAME_WE)
    file(READ "${preset}" text)
    string(APPEND body "      {\"${name}\", R\"livgo_preset(${text})livgo_preset\"},\n")
  endforeach()
  set(${out_var} "${body}" PARENT_SCOPE)
endfunction()
embed_folder(config/sim body)
embed_folder(config/presets platform_body)
file(WRITE "${OUTPUT}.tmp" "// Generated from config/sim/*.yaml and config/presets/*.yaml by cmake/EmbedPresets.cmake.
// Do not edit.
#include <string>
#include <utility>
#include <vector>

namespace livgo::sim {

const std::vector<std::pair<std::string, std::string>>& builtin_presets() {
  static const std::vector<std::pair<std::string, std::string>> presets{
${body}  };
  return presets;
}

const std::vector<std::pair<std::string, std::string>>& platform_presets() {
  static const std::vector<std::pair<std::string, std::string>> presets{
${platform_body}  };
  return presets;
}

}  // namespace livgo::sim
")
file(COPY_FILE "${OUTPUT}.tmp" "${OUTPUT}" ONLY_IF_DIFFERENT)
